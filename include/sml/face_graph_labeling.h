// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_FACE_GRAPH_LABELING_H
#define SML_FACE_GRAPH_LABELING_H

/// \file face_graph_labeling.h
/// The labeling as CGAL-style free functions over any model of `FaceListGraph`
/// that is a triangle mesh (`CGAL::Surface_mesh`, `CGAL::Polyhedron_3`, ...),
/// with CGAL named parameters. The mesh is read through its property maps
/// once, into flat arrays in face-index order, and the compiled stages run on
/// those; the labels are written into the user's face property map.
///
/// Named parameters (CGAL's, from `CGAL::parameters`):
/// - `face_index_map`: a face -> 0..F-1 map (default: the mesh's, initialised if needed);
///   it decides which entry of a cost table belongs to which face
/// - `vertex_point_map` (default `boost::get(CGAL::vertex_point, tm)`)
/// - `face_normal_map`: unit face normals (default: computed from the points)
/// - `geom_traits`: a model of `Kernel` matching the points (default: from the point type)
///
/// and sml's (named_parameters.h): `mu1`, `mu2`, `mu3`, `prior`, `method`,
/// `cell_size`, `azimuth_bins`, `inclination_bins`, `threads`, `labeling_options`.

#include <sml/data_term.h>
#include <sml/label_faces.h>
#include <sml/named_parameters.h>
#include <sml/visibility.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <tbb/task_arena.h>

#include <stdexcept>
#include <vector>

namespace sml {

namespace internal {
/// A `Surface_mesh` with the points and triangles of `triangles`, face i being
/// triangle i (the visibility stage renders a `Mesh`).
/// \throws std::invalid_argument if the triangles do not form a polygon mesh
Mesh mesh_from_triangle_arrays(const Triangle_arrays& triangles);
} // namespace internal

/// The vertices and triangles of `tm` as flat arrays; triangle i is the face
/// of index i in the face index map.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam NamedParameters a sequence of named parameters: `face_index_map`, `vertex_point_map`, `geom_traits`
/// \param tm the mesh
/// \param np optional named parameters
/// \returns the points (as doubles) and the triangles
/// \throws std::invalid_argument if a face is not a triangle
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Triangle_arrays face_graph_triangle_arrays(const TriangleMesh& tm, const NamedParameters& np = parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point), get_const_property_map(CGAL::vertex_point, tm));
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  Triangle_arrays out;
  out.points.resize(num_vertices(tm));
  for (const auto v : vertices(tm)) {
    const auto& p = get(vpm, v);
    out.points[get(vim, v)] = Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  out.triangles.resize(num_faces(tm));
  for (const auto f : faces(tm)) {
    const auto h = halfedge(f, tm);
    if (next(next(next(h, tm), tm), tm) != h)
      throw std::invalid_argument("sml: face " + std::to_string(get(fim, f)) + " is not a triangle");
    out.triangles[get(fim, f)] = {{std::uint32_t(get(vim, target(h, tm))), std::uint32_t(get(vim, target(next(h, tm), tm))),
                                   std::uint32_t(get(vim, source(h, tm)))}};
  }
  return out;
}

/// The geometry the MRF needs (normals, centroids, areas, face adjacency), read
/// through the property maps. The adjacency has one pair per interior edge.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam NamedParameters `face_index_map`, `vertex_point_map`, `face_normal_map`, `geom_traits`
/// \param tm the mesh
/// \param triangles `face_graph_triangle_arrays(tm, np)`
/// \param np optional named parameters
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Face_geometry face_graph_geometry(const TriangleMesh& tm, const Triangle_arrays& triangles,
                                  const NamedParameters& np = parameters::default_values())
{
  using CGAL::parameters::get_parameter;
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  Face_geometry g;
  const auto normal_map = get_parameter(np, CGAL::internal_np::face_normal);
  if constexpr (std::is_same_v<std::decay_t<decltype(normal_map)>, CGAL::internal_np::Param_not_found>) {
    g.normals = compute_face_normals(triangles);
  } else {
    g.normals.resize(triangles.num_faces());
    for (const auto f : faces(tm)) {
      const auto n = get(normal_map, f);
      g.normals[get(fim, f)] = Eigen::Vector3d(CGAL::to_double(n.x()), CGAL::to_double(n.y()), CGAL::to_double(n.z()));
    }
  }
  g.centroids = compute_face_centroids(triangles);
  g.areas = compute_face_areas(triangles);
  g.adjacency.reserve(num_edges(tm));
  for (const auto e : edges(tm)) {
    const auto h = halfedge(e, tm);
    if (is_border_edge(h, tm)) continue;
    g.adjacency.push_back({{std::uint32_t(get(fim, face(h, tm))), std::uint32_t(get(fim, face(opposite(h, tm), tm)))}});
  }
  return g;
}

/// The data term from views: \f$S_f(l)\f$ for every face of `tm` (rows in face-index order).
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \param tm the mesh, in the coordinates of the views' poses
/// \param views calibrated views with their likelihood files
/// \param classes the classes (their colours decode palette PNGs)
/// \param options visibility and likelihood options
/// \param np `face_index_map`, `vertex_point_map`, `geom_traits`
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Class_evidence face_graph_class_evidence(const TriangleMesh& tm, const std::vector<View>& views,
                                         const std::vector<Class_info>& classes,
                                         const Data_term_options& options = Data_term_options(),
                                         const NamedParameters& np = parameters::default_values())
{
  const Triangle_arrays triangles = face_graph_triangle_arrays(tm, np);
  const Mesh mesh = internal::mesh_from_triangle_arrays(triangles);
  const Visibility_context visibility(mesh);
  Data_term_options data = options;
  if (data.palette.empty())
    for (const Class_info& c : classes) data.palette.push_back(c.rgb);
  return accumulate_class_evidence(views, static_cast<int>(classes.size()), visibility, data);
}

namespace internal {

template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters>
void put_face_labels(const TriangleMesh& tm, const std::vector<int>& labels, FaceLabelMap face_label_map,
                     const NamedParameters& np)
{
  using Label = typename boost::property_traits<FaceLabelMap>::value_type;
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  for (const auto f : faces(tm)) put(face_label_map, f, static_cast<Label>(labels[get(fim, f)]));
}

template <typename NamedParameters, typename Function>
auto run_with_threads(const NamedParameters& np, Function&& function)
{
  const int threads = CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, internal_np::threads), 0);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  return arena.execute(std::forward<Function>(function));
}

} // namespace internal

/// Labels the faces from data costs of your own (row-major faces x classes,
/// rows in face-index order): the coarse labeling, the orientation prior and
/// the fine labeling of the paper.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with the face descriptor as key and an integer value type
/// \param tm the mesh
/// \param data_costs \f$E_{data}\f$, `num_faces(tm) * classes.size()` values
/// \param classes the classes (their orientation column serves the gravity prior)
/// \param face_label_map receives the label of every face
/// \param np named parameters (see the file's documentation)
/// \returns the report; `total_energy` is the energy of the labeling
template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters = parameters::Default_named_parameters>
Labeling_report label_faces_from_costs(const TriangleMesh& tm, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, FaceLabelMap face_label_map,
                                       const NamedParameters& np = parameters::default_values())
{
  return internal::run_with_threads(np, [&] {
    const Labeling_options options = internal::labeling_options_from(np);
    const Face_geometry geometry = face_graph_geometry(tm, face_graph_triangle_arrays(tm, np), np);
    Labeling_report report;
    const std::vector<int> labels = label_from_data_costs(geometry, data_costs, classes, options, report);
    internal::put_face_labels(tm, labels, face_label_map, np);
    return report;
  });
}

/// The whole method on any triangle face graph: data term from `views`, then
/// label_faces_from_costs (or the argmax labeling with `method(Labeling_method::argmax)`).
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with the face descriptor as key and an integer value type
/// \tparam NamedParameters a sequence of CGAL and sml named parameters
/// \param tm the mesh, in the coordinates of the views' poses
/// \param views calibrated views with their likelihood files
/// \param classes the classes, index order
/// \param face_label_map receives the label of every face
/// \param np named parameters (see the file's documentation)
/// \returns the report; `total_energy` is the energy of the labeling (0 for argmax)
/// \throws Input_error for a missing or malformed likelihood file
template <typename TriangleMesh, typename FaceLabelMap, typename NamedParameters>
Labeling_report label_faces(const TriangleMesh& tm, const std::vector<View>& views,
                            const std::vector<Class_info>& classes, FaceLabelMap face_label_map,
                            const NamedParameters& np)
{
  return internal::run_with_threads(np, [&] {
    const Labeling_options options = internal::labeling_options_from(np);
    const Triangle_arrays triangles = face_graph_triangle_arrays(tm, np);
    Labeling_report report;
    Class_evidence evidence;
    {
      const Mesh mesh = internal::mesh_from_triangle_arrays(triangles);
      const Visibility_context visibility(mesh);
      Data_term_options data = options.data;
      if (data.palette.empty())
        for (const Class_info& c : classes) data.palette.push_back(c.rgb);
      evidence = accumulate_class_evidence(views, static_cast<int>(classes.size()), visibility, data);
    }
    report.views = evidence.views;
    report.unseen_faces = evidence.num_unseen();
    const Face_geometry geometry = face_graph_geometry(tm, triangles, np);
    std::vector<int> labels;
    if (options.method == Labeling_method::argmax) {
      labels = argmax_labels(evidence, geometry.adjacency);
      report.faces = triangles.num_faces();
      report.edges = geometry.adjacency.size();
    } else {
      labels = label_from_data_costs(geometry, data_costs(evidence, options.data_epsilon), classes, options, report);
    }
    internal::put_face_labels(tm, labels, face_label_map, np);
    return report;
  });
}

} // namespace sml

#endif // SML_FACE_GRAPH_LABELING_H
