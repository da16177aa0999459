// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_NAMED_PARAMETERS_H
#define SML_NAMED_PARAMETERS_H

/// \file named_parameters.h
/// sml's own CGAL named parameters, for the free functions of
/// face_graph_labeling.h: one per option of `sml::Labeling_options`. They are
/// `CGAL::Named_function_parameters` like CGAL's, so they mix with CGAL's in
/// one chain: CGAL's member functions chain after ours, and ours take an
/// optional chain to extend:
/// \code
/// auto np = sml::parameters::mu1(0.3, sml::parameters::prior(sml::Prior("local")))
///             .face_index_map(fim).vertex_point_map(vpm);
/// \endcode
/// A parameter not given takes its value in the options passed with
/// `labeling_options`, or else the default of `sml::Labeling_options`.
///
/// The table below (SML_LABELING_NAMED_PARAMETERS) is the single list: it
/// makes the tags, the functions and the translation into Labeling_options.

#include <sml/labeling_options.h>

#include <CGAL/Named_function_parameters.h>

#include <functional>
#include <type_traits>

namespace sml {

/// X(name, type, field of Labeling_options it sets, documentation)
#define SML_LABELING_NAMED_PARAMETERS(X)                                                                          \
  X(method, Labeling_method, method, "mrf (default) or argmax")                                                  \
  X(prior, Prior, prior, "the orientation prior: a registered name or custom_prior() (default \"local\")")        \
  X(mu1, double, mu1, "weight of the prior (default: the prior's, default_energy_weights)")                      \
  X(mu2, double, mu2, "weight of the discontinuity term (default: the prior's)")                                 \
  X(mu3, double, mu3, "weight of the Potts smoothness term (default: the prior's)")                              \
  X(coarse_smoothness, double, coarse_smoothness, "weight of E_smooth in the coarse labeling (default 1)")        \
  X(data_epsilon, float, data_epsilon, "floor of the normalised likelihood in E_data (default 1e-4)")             \
  X(cell_size, double, local.cell_size, "lattice cell edge in mesh units (default 0: cell_fraction)")             \
  X(cell_fraction, double, local.cell_fraction, "cell edge as a fraction of the largest extent (default 0.15)")   \
  X(azimuth_bins, int, local.azimuth_bins, "azimuth bins of the local histograms (default 16)")                  \
  X(inclination_bins, int, local.inclination_bins, "inclination bins of the local histograms (default 8)")       \
  X(histogram_normalization, Histogram_normalization, local.normalization, "per_cell (default) or per_class")    \
  X(local_epsilon, double, local.epsilon, "floor of the local prior's probability (default 1e-3)")                \
  X(frequency_weight, double, local.frequency_weight, "local prior: weight of -log p(l|cell) (default 1)")      \
  X(orientation_weight, double, local.orientation_weight, "local prior: weight of the orientation part (1)")   \
  X(prior_rounds, int, prior_rounds, "fine solves at most, the prior again from each one's labels (default 1)")  \
  X(prior_rounds_settle, double, prior_rounds_settle, "stop when a round changes fewer faces (default 0.001)")  \
  X(robust_confidence_exponent, double, robust.confidence_exponent, "robust prior: margin exponent (default 2)") \
  X(robust_require_agreement, bool, robust.require_agreement, "robust prior: coarse = data argmin only (false)")  \
  X(robust_pseudo_count, double, robust.pseudo_count, "robust prior: shrinkage in facets (default 20)")           \
  X(robust_multiscale, bool, robust.multiscale, "robust prior: blend through 2d, 4d, ... cells (default false)") \
  X(global_max_angular_deviation, double, global.max_angular_deviation, "global prior (default 1.0 rad)")        \
  X(global_min_angular_deviation, double, global.min_angular_deviation, "global prior (default 0.1 rad)")        \
  X(global_epsilon, double, global.epsilon, "global prior: floor of the posterior (default 1e-3)")               \
  X(up, Eigen::Vector3d, up, "the up direction (default zero: estimated from the cameras)")                      \
  X(histograms_from, Histogram_source, histograms_from, "coarse (default) or ground_truth (oracle)")              \
  X(unseen, Unseen_faces, unseen, "unseen faces: neighbours (default) or void_label (-1)")                        \
  X(face_visibility, bool, face_visibility, "count each face's views and keep its visible area (default false)")  \
  X(max_sweeps, int, solver.max_sweeps, "alpha-expansion sweeps at most (default 20)")                           \
  X(relative_tolerance, double, solver.relative_tolerance, "stop below this relative gain (default 1e-6)")       \
  X(capacity_precision, Capacity_precision, solver.capacity_precision, "max-flow capacities (default double)")  \
  X(sweep_done, std::function<void(int, int, double)>, solver.sweep_done, "called after each sweep")              \
  X(solver_backend, Potts_solver, solver_backend, "the MRF solver (default sml's; potts_solver(tag))")          \
  X(visibility_backend, Visibility_backend, data.visibility.backend, "rasterize (default) or ray_cast")          \
  X(cull_back_faces, bool, data.visibility.cull_back_faces, "facets facing away are unseen (default false)")     \
  X(record_subpixel_faces, bool, data.visibility.record_subpixel_faces, "keep sub-pixel facets (default true)")  \
  X(subpixel_depth_tolerance, double, data.visibility.subpixel_depth_tolerance, "default 1e-3")                   \
  X(hard_confidence, float, data.hard_confidence, "likelihood of a hard label's class (default 0.9)")            \
  X(class_palette, Class_palette, data.palette, "class colours of palette PNGs (default: the classes')")          \
  X(likelihood_source, std::shared_ptr<const Likelihood_source>, data.likelihoods,                               \
    "where the views' scores come from (default: their files)")                                                   \
  X(visibility_cache, std::shared_ptr<const Visibility_cache>, data.visibility_cache,                          \
    "a folder of the views' visibility, reused when the mesh, cameras and options match (default: none)")         \
  X(data_progress, std::function<void(std::size_t, std::size_t)>, data.progress, "called after each view")       \
  X(stage_done, std::function<void(const char*)>, stage_done, "called after each stage with its name")

/// The tags of sml's named parameters (as CGAL's `internal_np` tags).
namespace internal_np {
#define SML_NAMED_PARAMETER_TAG(NAME, TYPE, FIELD, DOC) enum NAME##_t { NAME };
SML_LABELING_NAMED_PARAMETERS(SML_NAMED_PARAMETER_TAG)
#undef SML_NAMED_PARAMETER_TAG
enum threads_t { threads };
enum labeling_options_t { labeling_options };
enum ground_truth_labels_t { ground_truth_labels };
enum fixed_labels_t { fixed_labels };
enum face_posteriors_t { face_posteriors };
enum face_view_count_map_t { face_view_count_map };
enum face_visible_area_map_t { face_visible_area_map };
enum vertex_label_map_t { vertex_label_map };
} // namespace internal_np

namespace parameters {

using CGAL::parameters::default_values;
using Default_named_parameters = CGAL::parameters::Default_named_parameters;

// Each function makes the parameter `value`, prepended to the chain `base`.
#define SML_NAMED_PARAMETER(NAME, TYPE, FIELD, DOC)                                                           \
  template <typename Base = Default_named_parameters>                                                        \
  CGAL::Named_function_parameters<TYPE, internal_np::NAME##_t, Base> NAME(const TYPE& value,                 \
                                                                           const Base& base = Base())        \
  {                                                                                                          \
    return CGAL::Named_function_parameters<TYPE, internal_np::NAME##_t, Base>(value, base);                  \
  }
SML_LABELING_NAMED_PARAMETERS(SML_NAMED_PARAMETER)
/// Worker threads (default 0: all cores); the result does not depend on it.
SML_NAMED_PARAMETER(threads, int, , )
/// Every labeling option at once; the named parameters above override it.
SML_NAMED_PARAMETER(labeling_options, Labeling_options, , )
/// Ground-truth face labels (-1 = void) in face-index order, for histograms_from(ground_truth).
SML_NAMED_PARAMETER(ground_truth_labels, std::vector<int>, , )
/// Corrections by hand in face-index order: -1 = free, else the class the face keeps (label_views in label_faces.h).
SML_NAMED_PARAMETER(fixed_labels, std::vector<int>, , )
/// Where the normalised data-term posteriors go, faces x classes in face-index order.
using Posteriors_output = std::vector<float>*;
/// Receives the normalised data-term posteriors.
SML_NAMED_PARAMETER(face_posteriors, Posteriors_output, , )
#undef SML_NAMED_PARAMETER

// Output property maps: any type of map, so templates of their own.
#define SML_OUTPUT_MAP_PARAMETER(NAME)                                                                       \
  template <typename PropertyMap, typename Base = Default_named_parameters>                                 \
  CGAL::Named_function_parameters<PropertyMap, internal_np::NAME##_t, Base> NAME(const PropertyMap& map,    \
                                                                                 const Base& base = Base()) \
  {                                                                                                         \
    return CGAL::Named_function_parameters<PropertyMap, internal_np::NAME##_t, Base>(map, base);            \
  }
/// Receives each face's count of views with evidence that see it (implies face_visibility).
SML_OUTPUT_MAP_PARAMETER(face_view_count_map)
/// Receives each face's visible projected area, in pixels (implies face_visibility).
SML_OUTPUT_MAP_PARAMETER(face_visible_area_map)
/// Receives each vertex's label: the area-weighted majority of its faces' (io/vertex_labels.h).
SML_OUTPUT_MAP_PARAMETER(vertex_label_map)
#undef SML_OUTPUT_MAP_PARAMETER

/// The solver chosen by its tag, as `CGAL::alpha_expansion_graphcut` takes one.
template <typename Base = Default_named_parameters>
auto solver_backend(Sml_alpha_expansion_tag tag, const Base& base = Base())
{
  return solver_backend(potts_solver(tag), base);
}
template <typename Base = Default_named_parameters>
auto solver_backend(Cgal_alpha_expansion_tag tag, const Base& base = Base())
{
  return solver_backend(potts_solver(tag), base);
}

} // namespace parameters

namespace internal {

template <typename Parameter>
constexpr bool is_given = !std::is_same_v<std::decay_t<Parameter>, CGAL::internal_np::Param_not_found>;

/// Labeling_options from a chain of named parameters.
template <typename NamedParameters>
Labeling_options labeling_options_from(const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  Labeling_options o = choose_parameter(get_parameter(np, internal_np::labeling_options), Labeling_options());
#define SML_SET_OPTION(NAME, TYPE, FIELD, DOC)                                                                 \
  if constexpr (is_given<decltype(get_parameter(np, internal_np::NAME))>) o.FIELD = get_parameter(np, internal_np::NAME);
  SML_LABELING_NAMED_PARAMETERS(SML_SET_OPTION)
#undef SML_SET_OPTION
  return o;
}

} // namespace internal
} // namespace sml

#endif // SML_NAMED_PARAMETERS_H
