// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_FACE_GRAPH_DATA_TERM_H
#define SML_FACE_GRAPH_DATA_TERM_H

/// \file face_graph_data_term.h
/// Any triangle `FaceListGraph` as the flat arrays the stages read, and its
/// data term alone, for users with an MRF of their own (the whole labeling is
/// face_graph_labeling.h).

#include <sml/data_term.h>
#include <sml/named_parameters.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace sml {

/// The vertices and triangles of `tm` as flat arrays; triangle i is the face
/// of index i in the face index map.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \tparam NamedParameters a sequence of \ref bgl_namedparameters "Named Parameters"
/// \param tm the mesh
/// \param np an optional sequence of named parameters among the ones listed below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{a property map associating points to the vertices of `tm`}
///     \cgalParamDefault{`boost::get(CGAL::vertex_point, tm)`}
///   \cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map}
///     \cgalParamDescription{a property map associating to each vertex of `tm` a unique index in `[0, num_vertices(tm))`}
///     \cgalParamDefault{an automatically indexed internal map}
///   \cgalParamNEnd
///   \cgalParamNBegin{face_index_map}
///     \cgalParamDescription{a property map associating to each face of `tm` a unique index in `[0, num_faces(tm))`;
///       it decides which row of a cost table, which label, belongs to which face}
///     \cgalParamDefault{an automatically indexed internal map}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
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

/// The data term alone from views: \f$S_f(l)\f$ for every face of `tm` (rows
/// in face-index order), for users with an MRF of their own.
/// \tparam TriangleMesh a model of `FaceListGraph` whose faces are triangles
/// \param tm the mesh, in the coordinates of the views' poses
/// \param views calibrated views with their likelihood sources
/// \param classes the classes (their colours decode palette PNGs)
/// \param options visibility, likelihood source and progress
/// \param np `face_index_map`, `vertex_point_map`, `vertex_index_map` as in face_graph_triangle_arrays()
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Class_evidence face_graph_class_evidence(const TriangleMesh& tm, const std::vector<View>& views,
                                         const std::vector<Class_info>& classes,
                                         const Data_term_options& options = Data_term_options(),
                                         const NamedParameters& np = parameters::default_values())
{
  return class_evidence_of_triangles(face_graph_triangle_arrays(tm, np), views, classes, options);
}

} // namespace sml

#endif // SML_FACE_GRAPH_DATA_TERM_H
