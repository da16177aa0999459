// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_LOCAL_NORMAL_PRIOR_H
#define SML_PRIORS_LOCAL_NORMAL_PRIOR_H

/// \file local_normal_prior.h
/// The paper's normal likelihood E_norm (Romanoni & Matteucci 2018, section
/// "Normal Likelihood"): per cell of a cubic lattice and per class, histograms
/// of the azimuth and of the inclination of the normals of the coarsely
/// labelled facets whose centroid lies in the cell; the cost of class l for a
/// facet f of cell k is
///
///     E_norm(f, l) = -log(max(eps, h_az[k,l](az(n_f)) * h_inc[k,l](inc(n_f)))).
///
/// Angles are spherical coordinates with respect to the lattice axes (see
/// prior_common.h): the file's axes, or those of `Local_prior_options::frame`
/// (the pipeline's, scene_frame.h); bins are uniform in angle: azimuth bin
/// `floor((az + pi) / (2 pi) * A)`, inclination bin `floor(inc / pi * I)`
/// (computed by comparisons with the bin boundaries, without trigonometry; a
/// direction exactly on a boundary may fall on either side, consistently).

#include <sml/priors/prior_common.h>
#include <sml/priors/scene_frame.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

namespace sml {

/// How the counts of a (cell, class) pair become the probability of the
/// formula above. With n_kl the count of class l in cell k and n_k the count of
/// all the labelled facets of the cell:
enum class Histogram_normalization {
  /// Each histogram sums to 1: h_az * h_inc = (c_az / n_kl) (c_inc / n_kl)
  /// models the class-conditional p(n | l, cell). The orientation alone speaks;
  /// the local class frequency is left to the data term.
  per_class,
  /// Counts are divided by n_k, giving the joint marginals p(az, l | cell) and
  /// p(inc, l | cell). Their plain product would count p(l | cell) twice, so
  /// the probability used is h_az_joint * h_inc_joint / p(l | cell)
  /// = p(l | cell) p(az | l, cell) p(inc | l, cell) = c_az c_inc / (n_k n_kl):
  /// the joint p(n, l | cell) under the factorisation of the paper, which
  /// also carries the local class frequency (a minority class of the cell
  /// pays log(n_k / n_kl) more than with per_class).
  per_cell
};

/// Which faces one process counts into the histograms, and how the processes'
/// counts are added, when several processes label one scene (the pipeline
/// sets it from its process group, doc/scale_out.md). Counts are integers, so
/// the summed histograms are the same bytes as one process's, however the
/// faces are split. The defaults count every face, alone.
struct Histogram_counting
{
  /// This process counts the faces [faces_begin, min(faces_end, F)).
  std::size_t faces_begin = 0;
  std::size_t faces_end = std::numeric_limits<std::size_t>::max();
  /// Null: one process. Otherwise called, by every process in the same order,
  /// with this process's counts followed by its number of counted faces; it
  /// replaces every element by its sum over the processes.
  std::function<void(std::vector<std::uint64_t>&)> sum_over_processes;
};

/// Options of the local prior. The defaults are starting points to be
/// confirmed by the cell-size sweep and the ablation of doc/results.md.
struct Local_prior_options
{
  /// Absolute edge length d of the lattice cells, in mesh units. When > 0 it
  /// wins over `cell_fraction`.
  double cell_size = 0.0;
  /// Edge length as a fraction of the largest extent of the bounding box of
  /// the face centroids, used when `cell_size` is 0. Default 0.15: the paper
  /// chose cells of about 10-20% of the scene (1 m on the 11 m fountain-P11,
  /// 7 m on castle-P30) and found the result robust in that range.
  double cell_fraction = 0.15;
  /// Azimuth bins over [-pi, pi). Default 16 (22.5 degrees): fine enough to
  /// separate the four walls of a street block and the slopes of a roof.
  int azimuth_bins = 16;
  /// Inclination bins over [0, pi]. Default 8 (22.5 degrees, the same angular
  /// width as the azimuth bins).
  int inclination_bins = 8;
  /// Default per_cell, by measurement (doc/results.md): on every synthesizer
  /// preset it gives a higher mean IoU than per_class (3 seeds each), because a
  /// per_class histogram of a class with a handful of coarse facets in a cell
  /// (mostly the classifier's isolated errors) is as peaked as that of the
  /// cell's main class, so the prior alone names such a minority class for a
  /// fifth to a third of the faces, and almost always wrongly.
  Histogram_normalization normalization = Histogram_normalization::per_cell;
  /// With per_cell, the cost is the sum of a class-frequency part
  /// -log p(l | cell) = log(n_k / n_kl) and an orientation part
  /// -log p(az | l, cell) - log p(inc | l, cell); each is multiplied by its
  /// weight before the sum (and the floor -log(eps) on the sum). 1 and 1 (the
  /// defaults) are the paper's joint p(n, l | cell). per_class has no
  /// frequency part, whatever frequency_weight says. Finite and >= 0.
  double frequency_weight = 1.0;
  /// See frequency_weight; 0 leaves the frequency part alone.
  double orientation_weight = 1.0;
  /// Floor of the probability: a class absent from the cell, or a bin never
  /// seen, costs -log(eps) (6.9 for the default 1e-3). It bounds what one
  /// unseen orientation can cost against the data term, whose own floor is of
  /// the same order.
  double epsilon = 1e-3;
  /// The orientation frame. Unset (the default of this function): the file's
  /// axes, the lattice from the minimum corner of the centroids' box, as the
  /// paper. Set (the pipeline sets scene_frame()): normals and centroids are
  /// taken in the frame (azimuth around its up from e1, inclination from up,
  /// lattice axes e1, e2, up), and three things make the labels independent
  /// of the file's frame: a lattice cell is centred on the per-axis median of
  /// the centroids in the frame (so the lattice maps onto itself when e1 is
  /// any of the four Manhattan candidates or changes sign, and a few far faces
  /// do not move it); e1 lies in the middle of an azimuth bin (walls along it,
  /// and along e2 when the bin count is divisible by 4, are not cut by a bin
  /// boundary); and frame components of a normal below 1e-9 of its largest
  /// are taken as 0 (a flat ground facet or a vertical wall stays in one bin
  /// instead of scattering on the rounding of the rotation).
  std::optional<Scene_frame> frame;
  /// The faces this process counts, and how processes add their counts
  /// (default: every face, one process). Not an option of the method: the
  /// histograms are the same whatever it says, as long as the processes'
  /// ranges cover every face once.
  Histogram_counting counting;
};

/// What `local_normal_prior` did, for the report.
struct Local_prior_stats
{
  double cell_size = 0.0;                 ///< the edge length used
  std::array<std::int64_t, 3> grid_dims{{0, 0, 0}}; ///< cells along x, y, z
  std::size_t non_empty_cells = 0;        ///< cells holding at least one centroid
  std::size_t counted_faces = 0;          ///< labelled faces with a normal (those counted)
  std::size_t histogram_bytes = 0;        ///< memory of the counts
  double histogram_seconds = 0.0;         ///< wall time of the lattice and the counts
  double cost_seconds = 0.0;              ///< wall time of the cost table
};

/// The histograms of the lattice, stored for the non-empty cells only: cell
/// `c` (0 <= c < num_cells(), in increasing order of key) has a block of
/// `num_classes x (azimuth_bins + inclination_bins)` counts, the azimuth bins
/// of a class first: 8 L (A + I) bytes per non-empty cell (768 with the
/// defaults and 4 classes), so memory follows the surface, not the lattice;
/// lattices finer than about one cell per few faces cost that per face.
/// Counts are integers (weights are fixed-point, see
/// `build_local_normal_histograms`), so they do not depend on the order of
/// summation or on the number of threads.
struct Local_normal_histograms
{
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(); ///< minimum corner of the lattice (in the frame's coordinates when there is one)
  double cell_size = 0.0;
  std::array<std::int64_t, 3> grid_dims{{0, 0, 0}};
  int num_classes = 0;
  int azimuth_bins = 0;
  int inclination_bins = 0;
  /// Key `(iz * ny + iy) * nx + ix` of every non-empty cell, increasing.
  std::vector<std::uint64_t> cell_keys;
  /// Index into `cell_keys` of the cell of every face.
  std::vector<std::uint32_t> face_cell;
  /// Bins of every face's normal, azimuth bin in the low 16 bits and
  /// inclination bin in the high 16 bits; `no_normal` for a face without one.
  std::vector<std::uint32_t> face_bins;
  /// `num_cells() x num_classes x bins_per_class()` counts.
  std::vector<std::uint64_t> counts;

  static constexpr std::uint32_t no_normal = 0xFFFFFFFFu;

  std::size_t num_cells() const { return cell_keys.size(); }
  int bins_per_class() const { return azimuth_bins + inclination_bins; }
  /// The azimuth counts of `label` in `cell`, followed by its inclination counts.
  const std::uint64_t* block(std::size_t cell, int label) const
  {
    return counts.data() + (cell * std::size_t(num_classes) + std::size_t(label)) * std::size_t(bins_per_class());
  }
  /// Total count of `label` in `cell` (the sum of its azimuth bins).
  std::uint64_t class_total(std::size_t cell, int label) const;
  /// Azimuth bin of a direction, with the bin count of these histograms.
  int azimuth_bin(const Eigen::Vector3d& n) const;
  /// Inclination bin of a direction.
  int inclination_bin(const Eigen::Vector3d& n) const;
};

/// Builds the lattice and the histograms.
/// \param normals face normals (need not be unit; zero = undefined: excluded)
/// \param centroids face centroids; the lattice covers their bounding box
/// \param labels coarse label of every face, in [-1, num_classes); -1 = unlabeled, excluded
/// \param num_classes number of classes L >= 1
/// \param options cell size and bins (`normalization` and `epsilon` are checked, used later)
/// \param face_weights empty (every face counts 1, as in the paper) or one
///        finite weight >= 0 per face, e.g. the face areas. Weights are
///        rounded to fixed point, 2^-31 of the largest weight, so that sums are
///        exact; a face below that resolution counts 0.
/// \param stats if not null, receives the lattice figures and the time
/// \returns the histograms
/// \throws std::invalid_argument on sizes that differ, a label out of range, a
///         centroid or weight that is not finite, or options out of range
Local_normal_histograms build_local_normal_histograms(const std::vector<Eigen::Vector3d>& normals,
                                                      const std::vector<Eigen::Vector3d>& centroids,
                                                      const std::vector<int>& labels, int num_classes,
                                                      const Local_prior_options& options,
                                                      const std::vector<double>& face_weights = {},
                                                      Local_prior_stats* stats = nullptr);

/// The cost table of E_norm for the faces the histograms were built from.
/// \param histograms the output of `build_local_normal_histograms`
/// \param options `normalization` and `epsilon`
/// \returns row-major `num_faces x num_classes` costs in [0, -log(eps)]; 0 for
///          faces without a normal
std::vector<float> local_normal_costs(const Local_normal_histograms& histograms,
                                      const Local_prior_options& options);

/// The paper's E_norm in one call: `build_local_normal_histograms` followed by
/// `local_normal_costs`. Called with ground-truth labels, it gives the oracle
/// diagnostic of how much the orientation model itself could give.
/// \returns row-major `num_faces x num_classes` costs
std::vector<float> local_normal_prior(const std::vector<Eigen::Vector3d>& normals,
                                      const std::vector<Eigen::Vector3d>& centroids,
                                      const std::vector<int>& labels, int num_classes,
                                      const Local_prior_options& options = Local_prior_options(),
                                      Local_prior_stats* stats = nullptr,
                                      const std::vector<double>& face_weights = {});

} // namespace sml

#endif // SML_PRIORS_LOCAL_NORMAL_PRIOR_H
