// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_INPUT_MESH_ORDER_H
#define SML_IO_INPUT_MESH_ORDER_H

// The mesh as its file had it, for the writers: a mesh that read_mesh
// repaired (vertices duplicated at non-manifold edges and vertices, faces
// reversed, copies for repeated-index faces) carries the property maps
// "v:sml_input_vertex" and "f:sml_input_reversed" (scene_io.h,
// Mesh_read_report); the writers write the file's vertices and faces through them.
// A scene whose recentring does not give every coordinate back bit for bit
// (X - origin + origin != X, scene.h) also carries "v:sml_input_point", the
// file's coordinates, which the writers write instead.

#include <sml/mesh.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace sml::internal {

/// Names of the property maps that read_mesh adds to a repaired mesh.
inline constexpr const char* input_vertex_map_name = "v:sml_input_vertex";
inline constexpr const char* input_reversed_map_name = "f:sml_input_reversed";
inline constexpr const char* input_point_map_name = "v:sml_input_point";

/// Keeps the file's coordinates on a mesh built from a soup whose points were
/// `file_points` before recentring: vertex v gets the point of the file vertex
/// it is or copies (the "v:sml_input_vertex" map, or its own index).
inline void attach_input_points(Mesh& mesh, const std::vector<Point_3>& file_points)
{
  const auto [source, has_source] = mesh.property_map<vertex_descriptor, std::uint32_t>(input_vertex_map_name);
  auto points = mesh.add_property_map<vertex_descriptor, Point_3>(input_point_map_name).first;
  for (vertex_descriptor v : mesh.vertices()) {
    const std::size_t i = has_source ? std::size_t(source[v]) : std::size_t(v.idx());
    if (i < file_points.size()) points[v] = file_points[i];
  }
}

/// How to write a mesh as its input file had it.
class Input_mesh_order
{
public:
  explicit Input_mesh_order(const Mesh& mesh) : m_mesh(mesh)
  {
    const auto [source, has_source] = mesh.property_map<vertex_descriptor, std::uint32_t>(input_vertex_map_name);
    if (has_source) {
      // The vertices that are their own source are the file's, written in
      // mesh order; a copy is written as the vertex it copies.
      constexpr std::uint32_t unset = std::numeric_limits<std::uint32_t>::max();
      m_index.assign(mesh.number_of_vertices(), unset);
      std::uint32_t next = 0;
      for (vertex_descriptor v : mesh.vertices())
        if (source[v] == v.idx() || source[v] >= mesh.number_of_vertices()) {
          m_index[v.idx()] = next++;
          m_written.push_back(v);
        }
      for (vertex_descriptor v : mesh.vertices())
        if (m_index[v.idx()] == unset) {
          const std::uint32_t s = source[v];
          m_index[v.idx()] = m_index[s] != unset ? m_index[s] : 0;
        }
    }
    const auto [reversed, has_reversed] = mesh.property_map<face_descriptor, std::uint8_t>(input_reversed_map_name);
    if (has_reversed) m_reversed = reversed;
    const auto [points, has_points] = mesh.property_map<vertex_descriptor, Point_3>(input_point_map_name);
    if (has_points) m_input_points = points;
  }

  /// The vertices to write, in order (all of the mesh's when it was not repaired).
  std::size_t num_vertices() const { return m_index.empty() ? m_mesh.number_of_vertices() : m_written.size(); }
  vertex_descriptor vertex(std::size_t i) const
  {
    return m_index.empty() ? vertex_descriptor(Mesh::size_type(i)) : m_written[i];
  }

  /// The file's coordinates of written vertex i: the kept ones, or the mesh's plus the recentring origin.
  Point_3 point(std::size_t i, const Eigen::Vector3d& origin) const
  {
    const vertex_descriptor v = vertex(i);
    if (m_input_points) return (*m_input_points)[v];
    const Point_3& p = m_mesh.point(v);
    return Point_3(p.x() + origin.x(), p.y() + origin.y(), p.z() + origin.z());
  }

  /// The written vertex indices of triangle `f`, in the file's order.
  std::array<std::uint32_t, 3> face(face_descriptor f) const
  {
    const halfedge_descriptor h0 = m_mesh.halfedge(f);
    // The order of vertices_around_face(halfedge(f)), as make_triangle_arrays: the file's v0, v1, v2.
    std::array<std::uint32_t, 3> t{{std::uint32_t(m_mesh.target(h0).idx()),
                                    std::uint32_t(m_mesh.target(m_mesh.next(h0)).idx()),
                                    std::uint32_t(m_mesh.source(h0).idx())}};
    if (m_reversed && (*m_reversed)[f]) std::swap(t[0], t[2]);  // the repair's (c, b, a) of the file's (a, b, c)
    if (!m_index.empty())
      for (std::uint32_t& v : t) v = m_index[v];
    return t;
  }

private:
  const Mesh& m_mesh;
  std::vector<std::uint32_t> m_index;       // mesh vertex -> written index; empty: identity
  std::vector<vertex_descriptor> m_written; // the written vertices, when m_index is not empty
  std::optional<Mesh::Property_map<face_descriptor, std::uint8_t>> m_reversed;
  std::optional<Mesh::Property_map<vertex_descriptor, Point_3>> m_input_points;
};

} // namespace sml::internal

#endif // SML_IO_INPUT_MESH_ORDER_H
