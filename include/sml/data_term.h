// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DATA_TERM_H
#define SML_DATA_TERM_H

/// \file data_term.h
/// The data term of the paper: for every facet f and class l, the class
/// likelihoods of every view integrated over the facet's visible projected area,
/// \f[ S_f(l) = \sum_i \int_{\Omega_i(f)} I_i(l, x)\,dx, \qquad
///     E_{data}(f, l) = -\log \max\Big(\varepsilon, \frac{S_f(l)}{\sum_{l'} S_f(l')}\Big). \f]
/// Normalising per facet only adds a per-facet constant to the paper's
/// \f$-\log S_f(l)\f$ (it does not change the minimiser) and keeps the
/// costs bounded; \f$\varepsilon\f$ floors classes that no pixel supports.
///
/// The sums are in double, per view and over views: any finite float32 score
/// (up to 3.4e38, down to subnormals) times any pixel count and sub-pixel area
/// sums without overflow or underflow, so multiplying every score of every
/// view by a power of two \f$2^k\f$ (between about 1e-30 and 1e38, as long as
/// the scaled scores are finite normal floats) multiplies every
/// \f$S_f(l)\f$ by exactly \f$2^k\f$ and leaves the costs, posteriors and labels
/// bit for bit the same; another factor changes the stored scores by the
/// rounding of float32 (a relative 6e-8), and the results by no more. No scale
/// is refused. Scores are not normalised per pixel (they need not sum to one):
/// a view whose scores are all scaled by s weighs s times more against the
/// other views in \f$S_f\f$, as the formula says.

#include <sml/io/likelihood_io.h>
#include <sml/likelihood_source.h>
#include <sml/scene.h>
#include <sml/visibility.h>
#include <sml/visibility_cache.h>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sml {

struct View_evidence;

struct Data_term_options
{
  Visibility_options visibility;
  /// Where the views' scores come from; null: their files
  /// (File_likelihood_source with `palette`).
  std::shared_ptr<const Likelihood_source> likelihoods;
  /// Confidence given to the labelled class of a hard-label PNG.
  float hard_confidence = 0.9f;
  /// Class colours, for likelihood PNGs that are colour-palette segmentations
  /// (see read_likelihood_image); empty: colour PNGs are rejected. label_views
  /// fills it from the classes when empty.
  Class_palette palette;
  /// Called after each view with (views done, views total); may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
  /// Count, per face, the views with evidence that see it (Class_evidence::view_count).
  bool count_views = false;
  /// Where each view's face-ID buffer is kept between runs (visibility_cache.h);
  /// null: rendered every time. Data costs and labels are the same bit for bit.
  std::shared_ptr<const Visibility_cache> visibility_cache;
  /// One entry per view: read it (1) or not (0: it adds nothing, and its
  /// View_coverage has only its name). Empty: every view. (The tile jobs'.)
  std::vector<std::uint8_t> views_read;
  /// When set, each view's part of the data term (View_evidence) is handed
  /// to it in scene order instead of being added: the result's sums stay zero,
  /// its coverage is filled. Adding the parts with add_view_evidence() in
  /// scene order gives the data term bit for bit (the tile jobs write them to
  /// files, the merge adds them). One process only.
  std::function<void(View_evidence&&)> view_sink;
};

/// Per-view facts of the accumulation, for the report.
struct View_coverage
{
  std::string name;
  int width = 0, height = 0;          ///< resolution of the likelihood image (= rendered buffer)
  std::size_t covered_pixels = 0;     ///< pixels that see a facet
  std::size_t visible_faces = 0;      ///< facets with at least one pixel or a sub-pixel record
  std::size_t subpixel_faces = 0;
  bool used = false;                  ///< false when the view has no likelihood file
  /// Some pixel gave a class a score above zero. A used view without evidence
  /// (all-zero scores, all "unknown" labels) counts as seeing no face.
  bool evidence = false;
  /// Whether the view's visibility came from Data_term_options::visibility_cache.
  Visibility_cache_outcome visibility_cache = Visibility_cache_outcome::not_used;
  /// Why its entry was not used (corrupt) or could not be written; empty otherwise.
  std::string visibility_cache_problem;
};

/// What one view adds to the data term: the facets it sees, each with its
/// summed class likelihoods and its visible area, in the order of first
/// appearance in its buffer.
struct View_evidence
{
  std::size_t view = 0;
  View_coverage coverage;
  std::vector<std::uint32_t> faces;
  std::vector<double> mass;  ///< faces.size() x classes
  std::vector<float> area;   ///< faces.size()
  /// Some pixel of the view gave a class a score above zero. A view without
  /// any (all-zero scores, all "unknown" labels) sees no face: its areas are
  /// not added, so a face seen only by such views counts as unseen.
  bool has_evidence = false;
};

/// \f$S_f(l)\f$ for every facet, row-major `num_faces x num_classes`, and the
/// projected area (pixels) through which each facet was seen by the views
/// with evidence (View_coverage::evidence; a view whose every score is zero
/// or unknown adds no area, so a facet seen only by such views is unseen).
struct Class_evidence
{
  int num_classes = 0;
  std::vector<double> mass;
  std::vector<float> seen_area;
  /// Per face, the views with evidence through which it was seen (a positive
  /// area), when Data_term_options::count_views; else empty. An integer count
  /// made in the views' order: the same for any number of threads.
  std::vector<std::uint32_t> view_count;
  std::vector<View_coverage> views;

  std::size_t num_faces() const { return seen_area.size(); }
  bool seen(std::size_t f) const { return seen_area[f] > 0.f; }
  std::size_t num_unseen() const;
};

/// Adds one view's part to `evidence` (its sums, areas, view counts when
/// `evidence.view_count` is not empty, and its coverage), as the data term
/// adds each view: parts added in scene order give its result bit for bit.
/// \throws std::invalid_argument for a part that does not fit (view, face or size out of range)
void add_view_evidence(Class_evidence& evidence, const View_evidence& part);

/// Streams the `views` (at most a few likelihood images in memory at
/// once, one per TBB worker in flight; each asked of `options.likelihoods`),
/// renders each view's face-ID buffer at
/// the resolution of its likelihood image (intrinsics scaled when it differs
/// from the camera's by a uniform factor), and sums the likelihoods per facet.
/// The views are reduced in their order in the scene, so the result is the
/// same whatever the number of threads.
/// \throws Input_error for a missing or malformed likelihood file (or what the
/// source refuses), or scores whose size is not a uniform scaling of the camera's.
Class_evidence accumulate_class_evidence(const std::vector<View>& views, int num_classes,
                                         const Visibility_context& visibility,
                                         const Data_term_options& options = Data_term_options());

/// accumulate_class_evidence over the views and classes of `scene`.
inline Class_evidence accumulate_class_evidence(const Scene& scene, const Visibility_context& visibility,
                                                const Data_term_options& options = Data_term_options())
{
  return accumulate_class_evidence(scene.views, scene.num_classes(), visibility, options);
}

/// The data term of a mesh given as flat arrays (in the coordinates of the
/// views' poses): a Visibility_context over them, the class colours of
/// `classes` as the palette when `options` has none, then
/// accumulate_class_evidence.
Class_evidence class_evidence_of_triangles(const Triangle_arrays& triangles, const std::vector<View>& views,
                                           const std::vector<Class_info>& classes,
                                           const Data_term_options& options = Data_term_options());

/// \f$E_{data}\f$ as a row-major cost table; an unseen facet gets the uniform
/// cost \f$\log C\f$ for every class (its label then comes from its neighbours).
std::vector<float> data_costs(const Class_evidence& evidence, float epsilon = 1e-4f);

/// data_costs() from the posteriors that class_posteriors() returned (no second pass over the evidence).
std::vector<float> data_costs_from_posteriors(std::vector<float> posteriors, float epsilon = 1e-4f);

/// Normalised per-facet posteriors \f$S_f(l) / \sum_{l'} S_f(l')\f$ (uniform for unseen facets).
std::vector<float> class_posteriors(const Class_evidence& evidence);

/// The `argmax` labeling: each facet takes the class of largest \f$S_f(l)\f$.
/// An unseen facet takes the label of the nearest seen facet across the mesh's
/// edge adjacency (breadth-first, smallest label on ties at equal distance); a
/// connected component that no view sees takes the most frequent label of the
/// seen facets.
/// \param adjacency face pairs sharing an edge (see mrf/mesh_graph.h)
std::vector<int> argmax_labels(const Class_evidence& evidence,
                               const std::vector<std::array<std::uint32_t, 2>>& adjacency);

/// Fills label -1 entries from the nearest labelled facet (the rule of argmax_labels).
void fill_unlabeled_from_neighbors(std::vector<int>& labels,
                                   const std::vector<std::array<std::uint32_t, 2>>& adjacency);

} // namespace sml

#endif // SML_DATA_TERM_H
