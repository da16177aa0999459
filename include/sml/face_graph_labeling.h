// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_FACE_GRAPH_LABELING_H
#define SML_FACE_GRAPH_LABELING_H

/// \file face_graph_labeling.h
/// The labeling as CGAL-style free functions over any model of `FaceListGraph`
/// that is a triangle mesh (`CGAL::Surface_mesh`, `CGAL::Polyhedron_3`, ...),
/// with CGAL named parameters. The mesh is read through its property maps
/// once, into flat arrays in face-index order; the stages run on those
/// (internal::run_labeling, the pipeline every entry point shares), and the
/// labels are written into the user's face property map.

#include <sml/face_graph_data_term.h>
#include <sml/internal/run_labeling.h>
#include <sml/io/vertex_labels.h>
#include <sml/label_faces.h>
#include <sml/named_parameters.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <tbb/task_arena.h>

#include <optional>
#include <stdexcept>
#include <vector>

namespace sml {

namespace internal {

/// The face pairs of `tm` that share an interior edge, in edge order.
template <typename TriangleMesh, typename NamedParameters>
Face_adjacency face_graph_adjacency(const TriangleMesh& tm, const NamedParameters& np)
{
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  Face_adjacency adjacency;
  adjacency.reserve(num_edges(tm));
  for (const auto e : edges(tm)) {
    const auto h = halfedge(e, tm);
    if (is_border_edge(h, tm)) continue;
    adjacency.push_back({{std::uint32_t(get(fim, face(h, tm))), std::uint32_t(get(fim, face(opposite(h, tm), tm)))}});
  }
  return adjacency;
}

/// The normals of the `face_normal` named parameter, in face-index order; nothing when it is not given.
template <typename TriangleMesh, typename NamedParameters>
std::optional<std::vector<Eigen::Vector3d>> face_graph_normals(const TriangleMesh& tm, const NamedParameters& np)
{
  const auto normal_map = CGAL::parameters::get_parameter(np, CGAL::internal_np::face_normal);
  if constexpr (!is_given<decltype(normal_map)>) {
    return std::nullopt;
  } else {
    const auto fim = CGAL::get_initialized_face_index_map(tm, np);
    std::vector<Eigen::Vector3d> normals(num_faces(tm));
    for (const auto f : faces(tm)) {
      const auto n = get(normal_map, f);
      normals[get(fim, f)] = Eigen::Vector3d(CGAL::to_double(n.x()), CGAL::to_double(n.y()), CGAL::to_double(n.z()));
    }
    return normals;
  }
}

template <typename NamedParameters, typename Function>
auto run_with_threads(const NamedParameters& np, Function&& function)
{
  const int threads = CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, internal_np::threads), 0);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  return arena.execute(std::forward<Function>(function));
}

/// The one body of label_faces and label_faces_from_costs: the face graph
/// as flat inputs to run_labeling, the labels into the user's map.
template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters>
Labeling_report label_face_graph(const TriangleMesh& tm, const std::vector<View>* views,
                                 const std::vector<float>* data_costs, const std::vector<Class_info>& classes,
                                 FaceLabelMap face_label_map, const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  return run_with_threads(np, [&] {
    Labeling_options options = labeling_options_from(np);
    const auto view_count_map = get_parameter(np, internal_np::face_view_count_map);
    const auto visible_area_map = get_parameter(np, internal_np::face_visible_area_map);
    if constexpr (is_given<decltype(view_count_map)> || is_given<decltype(visible_area_map)>)
      options.face_visibility = true;
    const Triangle_arrays triangles = face_graph_triangle_arrays(tm, np);
    const std::optional<std::vector<Eigen::Vector3d>> normals = face_graph_normals(tm, np);
    const std::vector<int> ground_truth =
      choose_parameter(get_parameter(np, internal_np::ground_truth_labels), std::vector<int>());
    const std::vector<int> fixed_labels =
      choose_parameter(get_parameter(np, internal_np::fixed_labels), std::vector<int>());
    Labeling_input in;
    in.triangles = &triangles;
    in.adjacency = [&] { return face_graph_adjacency(tm, np); };
    in.normals = normals ? &*normals : nullptr;
    in.views = views;
    in.data_costs = data_costs;
    in.classes = &classes;
    in.ground_truth = &ground_truth;
    in.fixed_labels = &fixed_labels;
    Scene_labeling result = run_labeling(in, options);
    using Label = typename boost::property_traits<FaceLabelMap>::value_type;
    const auto fim = CGAL::get_initialized_face_index_map(tm, np);
    for (const auto f : faces(tm)) put(face_label_map, f, static_cast<Label>(result.labels[get(fim, f)]));
    std::vector<float>* posteriors = choose_parameter(get_parameter(np, internal_np::face_posteriors),
                                                      static_cast<std::vector<float>*>(nullptr));
    if (posteriors) *posteriors = std::move(result.posteriors);
    // The per-face visibility figures (none when the data costs were given: the maps are left as they are).
    if constexpr (is_given<decltype(view_count_map)>)
      if (!result.view_count.empty())
        for (const auto f : faces(tm)) put(view_count_map, f, result.view_count[get(fim, f)]);
    if constexpr (is_given<decltype(visible_area_map)>)
      if (!result.visible_area.empty())
        for (const auto f : faces(tm)) put(visible_area_map, f, result.visible_area[get(fim, f)]);
    const auto vertex_map = get_parameter(np, internal_np::vertex_label_map);
    if constexpr (is_given<decltype(vertex_map)>) {
      const std::vector<int> vl = vertex_labels(triangles, result.labels);
      const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
      using Vertex_label = typename boost::property_traits<std::decay_t<decltype(vertex_map)>>::value_type;
      for (const auto v : vertices(tm)) put(vertex_map, v, static_cast<Vertex_label>(vl[get(vim, v)]));
    }
    return result.report;
  });
}

} // namespace internal

/// The geometry the MRF needs (normals, centroids, areas, face adjacency), read
/// through the property maps. The adjacency has one pair per interior edge.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam NamedParameters a sequence of \ref bgl_namedparameters "Named Parameters"
/// \param tm the mesh
/// \param triangles `face_graph_triangle_arrays(tm, np)`
/// \param np `face_index_map`, `vertex_point_map`, `vertex_index_map` as in
///        face_graph_triangle_arrays(), and `face_normal_map` (unit face normals;
///        default: computed from the points)
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Face_geometry face_graph_geometry(const TriangleMesh& tm, const Triangle_arrays& triangles,
                                  const NamedParameters& np = parameters::default_values())
{
  std::optional<std::vector<Eigen::Vector3d>> normals = internal::face_graph_normals(tm, np);
  return compute_face_geometry(triangles, internal::face_graph_adjacency(tm, np), normals ? &*normals : nullptr);
}

/// Labels the faces from data costs of your own (row-major faces x classes,
/// rows in face-index order): the coarse labeling, the orientation prior and
/// the fine labeling of the paper.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with the face descriptor as key and an integer value type
/// \tparam NamedParameters a sequence of CGAL and sml named parameters
/// \param tm the mesh
/// \param data_costs \f$E_{data}\f$, `num_faces(tm) * classes.size()` values
/// \param classes the classes (their orientation column serves the gravity prior)
/// \param face_label_map receives the label of every face
/// \param np the named parameters of label_faces(), but for those of the data
///        term (visibility, likelihoods), which are not used
/// \returns the report; `total_energy` is the energy of the labeling
template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters = parameters::Default_named_parameters>
Labeling_report label_faces_from_costs(const TriangleMesh& tm, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, FaceLabelMap face_label_map,
                                       const NamedParameters& np = parameters::default_values())
{
  return internal::label_face_graph(tm, nullptr, &data_costs, classes, face_label_map, np);
}

/// The whole method on any triangle face graph: the data term from `views`,
/// the coarse labeling, the orientation prior, the fine labeling (or the argmax
/// labeling with `method(Labeling_method::argmax)`), minimising
/// \f[
///   E(\mathbf{l}) = \sum_f E_{data}(l_f) + \mu_1 \sum_f E_{prior}(l_f)
///     + \mu_2 \sum_{(f,h)} E_{disc}(l_f, l_h) + \mu_3 \sum_{(f,h)} E_{smooth}(l_f, l_h)
/// \f]
/// (label_faces.h states every term).
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with the face descriptor as key and an integer value type
/// \tparam NamedParameters a sequence of CGAL and sml named parameters
/// \param tm the mesh, in the coordinates of the views' poses
/// \param views calibrated views
/// \param classes the classes, index order
/// \param face_label_map receives the label of every face
/// \param np an optional sequence of named parameters among the ones listed below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map, vertex_index_map, face_index_map}
///     \cgalParamDescription{as in face_graph_triangle_arrays()}
///   \cgalParamNEnd
///   \cgalParamNBegin{face_normal_map}
///     \cgalParamDescription{unit face normals, for the prior and the discontinuity term}
///     \cgalParamDefault{computed from the points}
///   \cgalParamNEnd
///   \cgalParamNBegin{method}
///     \cgalParamType{`sml::Labeling_method`} \cgalParamDefault{`mrf`; `argmax` takes the largest summed likelihood}
///   \cgalParamNEnd
///   \cgalParamNBegin{prior}
///     \cgalParamType{`sml::Prior`: a name of priors/prior_registry.h, a `Prior_kind`, or `custom_prior()`}
///     \cgalParamDescription{the built-in names: `"local"`, `"none"`, `"gravity"`, `"global"`, `"robust"`,
///       `"local_gravity"` (local plus twice gravity's cost, by name only: `Prior("local_gravity")`); doc/manual.md}
///     \cgalParamDefault{`"local"`, the paper's}
///   \cgalParamNEnd
///   \cgalParamNBegin{mu1, mu2, mu3}
///     \cgalParamType{`double`} \cgalParamDescription{\f$\mu_1, \mu_2, \mu_3\f$}
///     \cgalParamDefault{the prior's `default_weights` (local: 0.2, 0.2, 1.0)}
///   \cgalParamNEnd
///   \cgalParamNBegin{coarse_smoothness}
///     \cgalParamType{`double`} \cgalParamDescription{weight of \f$E_{smooth}\f$ in the coarse labeling} \cgalParamDefault{1}
///   \cgalParamNEnd
///   \cgalParamNBegin{data_epsilon}
///     \cgalParamType{`float`} \cgalParamDescription{floor \f$\varepsilon\f$ of \f$E_{data}\f$} \cgalParamDefault{1e-4}
///   \cgalParamNEnd
///   \cgalParamNBegin{cell_size, cell_fraction}
///     \cgalParamType{`double`} \cgalParamDescription{the local prior's lattice edge: absolute, or a fraction of the largest extent}
///     \cgalParamDefault{0 (unset), 0.15}
///   \cgalParamNEnd
///   \cgalParamNBegin{azimuth_bins, inclination_bins}
///     \cgalParamType{`int`} \cgalParamDefault{16, 8}
///   \cgalParamNEnd
///   \cgalParamNBegin{histogram_normalization}
///     \cgalParamType{`sml::Histogram_normalization`} \cgalParamDefault{`per_cell`}
///   \cgalParamNEnd
///   \cgalParamNBegin{local_epsilon}
///     \cgalParamType{`double`} \cgalParamDescription{floor of the local prior's probability} \cgalParamDefault{1e-3}
///   \cgalParamNEnd
///   \cgalParamNBegin{frequency_weight, orientation_weight}
///     \cgalParamType{`double`, finite and >= 0}
///     \cgalParamDescription{the local prior's per-cell cost as \f$W_f(-\log p(l \mid cell)) + W_o(-\log p(az \mid l,
///       cell) - \log p(inc \mid l, cell))\f$ (`Local_prior_options::frequency_weight`, `orientation_weight`;
///       per-class has no frequency part); `sml label --frequency-weight`, `--orientation-weight`}
///     \cgalParamDefault{1, 1: the paper's joint \f$p(n, l \mid cell)\f$}
///   \cgalParamNEnd
///   \cgalParamNBegin{prior_rounds, prior_rounds_settle}
///     \cgalParamType{`int` in [1, 1000], `double` in [0, 1]}
///     \cgalParamDescription{re-estimation: after the fine solve, the prior again from its labels and the fine
///       solve again, at most `prior_rounds` solves, stopping after a round that changes fewer than
///       `prior_rounds_settle` of the faces; only for priors that read the coarse labeling (the others solve
///       once); the report's `rounds` gives each round (`Labeling_options::prior_rounds`); `sml label
///       --prior-rounds`, `--prior-rounds-settle`}
///     \cgalParamDefault{1 (the paper's single fine solve), 0.001}
///   \cgalParamNEnd
///   \cgalParamNBegin{robust_confidence_exponent, robust_require_agreement, robust_pseudo_count, robust_multiscale}
///     \cgalParamDescription{the robust prior's knobs (robust_normal_prior.h)} \cgalParamDefault{2, false, 20, false}
///   \cgalParamNEnd
///   \cgalParamNBegin{global_max_angular_deviation, global_min_angular_deviation, global_epsilon}
///     \cgalParamDescription{the global prior's knobs (global_normal_prior.h)} \cgalParamDefault{1.0, 0.1, 1e-3}
///   \cgalParamNEnd
///   \cgalParamNBegin{up}
///     \cgalParamType{`Eigen::Vector3d`} \cgalParamDescription{the up vector of the gravity prior and the scene frame} \cgalParamDefault{zero: estimated from the cameras (`sml label --up`)}
///   \cgalParamNEnd
///   \cgalParamNBegin{histograms_from}
///     \cgalParamType{`sml::Histogram_source`} \cgalParamDefault{`coarse`; `ground_truth` needs `ground_truth_labels`}
///   \cgalParamNEnd
///   \cgalParamNBegin{ground_truth_labels}
///     \cgalParamType{`std::vector<int>`} \cgalParamDescription{face labels in face-index order, -1 = void} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{fixed_labels}
///     \cgalParamType{`std::vector<int>`} \cgalParamDescription{corrections by hand in face-index order: -1 = free,
///       else the class the face keeps (hard unaries; label_views in label_faces.h)} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{max_sweeps, relative_tolerance, capacity_precision, sweep_done}
///     \cgalParamDescription{alpha-expansion's options (mrf/alpha_expansion.h)} \cgalParamDefault{20, 1e-6, double, none}
///   \cgalParamNEnd
///   \cgalParamNBegin{solver_backend}
///     \cgalParamType{`sml::Potts_solver`, or a tag: `sml::Sml_alpha_expansion_tag`, `sml::Cgal_alpha_expansion_tag`}
///     \cgalParamDefault{sml's alpha-expansion}
///   \cgalParamNEnd
///   \cgalParamNBegin{visibility_backend, cull_back_faces, record_subpixel_faces, subpixel_depth_tolerance}
///     \cgalParamDescription{visibility (visibility.h)} \cgalParamDefault{`rasterize`, false, true, 1e-3}
///   \cgalParamNEnd
///   \cgalParamNBegin{likelihood_source}
///     \cgalParamType{`std::shared_ptr<const sml::Likelihood_source>`} \cgalParamDefault{the views' files}
///   \cgalParamNEnd
///   \cgalParamNBegin{visibility_cache}
///     \cgalParamType{`std::shared_ptr<const sml::Visibility_cache>`} \cgalParamDescription{a folder of each
///     view's face-ID buffer, read when the mesh, camera and visibility options match, else rendered and
///     written (visibility_cache.h); the same costs and labels} \cgalParamDefault{none: rendered every time}
///   \cgalParamNEnd
///   \cgalParamNBegin{hard_confidence, class_palette}
///     \cgalParamDescription{reading label and palette PNGs} \cgalParamDefault{0.9, the classes' colours}
///   \cgalParamNEnd
///   \cgalParamNBegin{data_progress, stage_done}
///     \cgalParamDescription{called after each view, after each stage} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{face_posteriors}
///     \cgalParamType{`std::vector<float>*`} \cgalParamDescription{receives the data-term posteriors, faces x classes} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{unseen}
///     \cgalParamType{`sml::Unseen_faces`} \cgalParamDescription{the faces no view with evidence sees: labeled from
///       their neighbours, or -1 (`void_label`; they still take part in the solve)} \cgalParamDefault{`neighbours`}
///   \cgalParamNEnd
///   \cgalParamNBegin{face_visibility}
///     \cgalParamType{`bool`} \cgalParamDescription{count each face's views (Scene_labeling::view_count)} \cgalParamDefault{false}
///   \cgalParamNEnd
///   \cgalParamNBegin{face_view_count_map, face_visible_area_map}
///     \cgalParamType{writable face property maps, integer and floating-point values}
///     \cgalParamDescription{receive each face's number of views with evidence that see it and its visible area in
///       pixels (implies `face_visibility`)} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{vertex_label_map}
///     \cgalParamType{a writable vertex property map, integer values}
///     \cgalParamDescription{receives each vertex's label: the area-weighted majority of its faces' classes, void
///       faces ignored unless all are (vertex_labels_from_faces())} \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{threads}
///     \cgalParamType{`int`} \cgalParamDescription{worker threads; the result does not depend on it} \cgalParamDefault{0: all cores}
///   \cgalParamNEnd
///   \cgalParamNBegin{labeling_options}
///     \cgalParamType{`sml::Labeling_options`} \cgalParamDescription{every option at once; the parameters above override it}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \returns the report; `total_energy` is the energy of the labeling (0 for argmax)
/// \throws Input_error for a missing or malformed likelihood file
template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters>
Labeling_report label_faces(const TriangleMesh& tm, const std::vector<View>& views,
                            const std::vector<Class_info>& classes, FaceLabelMap face_label_map,
                            const NamedParameters& np)
{
  return internal::label_face_graph(tm, &views, nullptr, classes, face_label_map, np);
}

} // namespace sml

#endif // SML_FACE_GRAPH_LABELING_H
