// SPDX-License-Identifier: GPL-3.0-or-later
// A Surface_mesh from flat triangle arrays (for the face-graph API, whose
// input is another mesh type).
#include <sml/face_graph_labeling.h>

#include <sml/io/internal/triangle_soup_check.h>

#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

namespace sml::internal {

Mesh mesh_from_triangle_arrays(const Triangle_arrays& triangles)
{
  std::vector<Point_3> points;
  points.reserve(triangles.points.size());
  for (const Eigen::Vector3d& p : triangles.points) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> polygons(triangles.num_faces());
  for (std::size_t f = 0; f < polygons.size(); ++f)
    for (int k = 0; k < 3; ++k) polygons[f][k] = triangles.triangles[f][k];
  // The triangles come from a halfedge graph, so they form a polygon mesh;
  // the soup builder (not add_face one by one) accepts them in any order. The
  // flat-array check is read_mesh's (measured 3x faster than CGAL's).
  if (!is_triangle_soup_a_polygon_mesh(polygons, points.size()))
    throw std::invalid_argument("sml: the faces do not form an oriented polygon mesh");
  Mesh mesh;
  // Face i of the Surface_mesh is polygon i: the builder adds them in order.
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  if (mesh.number_of_faces() != polygons.size())
    throw std::invalid_argument("sml: the faces do not form a polygon mesh");
  return mesh;
}

} // namespace sml::internal
