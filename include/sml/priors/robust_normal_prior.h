// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_ROBUST_NORMAL_PRIOR_H
#define SML_PRIORS_ROBUST_NORMAL_PRIOR_H

/// \file robust_normal_prior.h
/// A variant of the paper's local normal prior (local_normal_prior.h) that is
/// meant not to learn the clustered mistakes of the coarse labeling (issue 7).
/// The statistics are still the per-cell azimuth and inclination histograms of
/// the coarsely labelled facets, learned from the scene itself, but
///
/// - each facet counts with a confidence weight, the margin
///   `p_1 - p_2` between the two largest normalised data-term probabilities
///   `p_l = exp(-E_data(l)) / sum exp(-E_data)`, raised to `confidence_exponent`
///   (a facet no view sees has margin 0 and does not count);
/// - a facet whose coarse label is not the argmin of its data cost (smoothing
///   flipped it) can be left out (`require_agreement`);
/// - the histograms of a cell are shrunk towards those of larger cells, up to
///   the whole scene: with lattices of edge d, 2d, 4d, ... and a last one of a
///   single cell, each probability of level j is
///   `(count_j + tau * p_{j+1}) / (n_j + tau)`, tau = `pseudo_count` mean facet
///   weights, so a cell with little support follows its surroundings and a class
///   the cell holds no (confident) facet of gets its scene-wide orientations
///   instead of the floor. `multiscale = false` uses the cell and the scene only.
///
/// The cost is that of the local prior with these smoothed probabilities (per
/// `Local_prior_options::normalization`), clamped to -log(epsilon).

#include <sml/priors/local_normal_prior.h>

#include <Eigen/Core>

#include <vector>

namespace sml {

/// The robust estimation knobs; the lattice, bins, normalization and epsilon
/// are those of `Local_prior_options`.
struct Robust_prior_options
{
  /// Exponent of the posterior margin in the facet weight; 0 counts every
  /// facet 1 (the paper's counts, unseen facets included). Default 2: against
  /// 1 it gains 0.003-0.007 mean IoU on three presets of four and loses 0.002
  /// on street (doc/results.md, "Beyond the paper").
  double confidence_exponent = 2.0;
  /// Leave out the facets whose coarse label differs from their data argmin.
  bool require_agreement = false;
  /// Shrinkage strength tau, in facets of mean weight; 0 = no blending (the
  /// local prior on weighted counts).
  double pseudo_count = 20.0;
  /// Blend through the lattices of edge 2d, 4d, ... before the whole scene.
  /// Default off since issue 13: the intermediate cells made the prior of the
  /// facets no view sees move with the scene's extent (a dirty soup's far
  /// fragments: 74% clean-vs-dirty agreement, 97.8% without them) and changed
  /// the presets' mean IoU by at most 0.0005 (doc/results.md, "Beyond the paper").
  bool multiscale = false;
};

/// The weight of every facet: `margin^confidence_exponent`, 0 where the coarse
/// label is -1 or, with `require_agreement`, differs from the data argmin.
/// \param data_costs row-major `num_faces x num_classes` data costs (-log of the normalised likelihood)
/// \param coarse_labels coarse label of every face, in [-1, num_classes)
/// \param num_classes L >= 1
/// \param options the robust knobs
/// \returns one weight in [0, 1] per face
/// \throws std::invalid_argument on sizes that differ or options out of range
std::vector<double> robust_face_weights(const std::vector<float>& data_costs, const std::vector<int>& coarse_labels,
                                        int num_classes, const Robust_prior_options& options);

/// The robust orientation prior.
/// \param normals face normals (zero = undefined: cost 0, not counted)
/// \param centroids face centroids
/// \param coarse_labels coarse label of every face, in [-1, num_classes)
/// \param data_costs row-major `num_faces x num_classes` data costs
/// \param num_classes L >= 1
/// \param local lattice (cell size of the finest level), bins, normalization, epsilon
/// \param robust the robust knobs
/// \param stats if not null, the figures of the finest lattice (counted faces = faces of weight > 0)
/// \returns row-major `num_faces x num_classes` costs in [0, -log(epsilon)]
/// \throws std::invalid_argument on inputs or options out of range
std::vector<float> robust_normal_prior(const std::vector<Eigen::Vector3d>& normals,
                                       const std::vector<Eigen::Vector3d>& centroids,
                                       const std::vector<int>& coarse_labels, const std::vector<float>& data_costs,
                                       int num_classes, const Local_prior_options& local = Local_prior_options(),
                                       const Robust_prior_options& robust = Robust_prior_options(),
                                       Local_prior_stats* stats = nullptr);

} // namespace sml

#endif // SML_PRIORS_ROBUST_NORMAL_PRIOR_H
