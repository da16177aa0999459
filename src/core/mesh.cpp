// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/mesh.h>

#include <stdexcept>

namespace sml {

Triangle_arrays make_triangle_arrays(const Mesh& mesh)
{
  if (mesh.has_garbage())
    throw std::invalid_argument("make_triangle_arrays: the mesh has removed elements; call collect_garbage() first");
  Triangle_arrays out;
  out.points.reserve(mesh.number_of_vertices());
  for (vertex_descriptor v : mesh.vertices()) {
    const Point_3& p = mesh.point(v);
    out.points.emplace_back(p.x(), p.y(), p.z());
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (face_descriptor f : mesh.faces()) {
    std::array<std::uint32_t, 3> tri{};
    int k = 0;
    for (vertex_descriptor v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k == 3) throw std::invalid_argument("make_triangle_arrays: the mesh has a face with more than 3 vertices");
      tri[k++] = static_cast<std::uint32_t>(v.idx());
    }
    if (k != 3) throw std::invalid_argument("make_triangle_arrays: the mesh has a face with fewer than 3 vertices");
    out.triangles.push_back(tri);
  }
  return out;
}

std::vector<Eigen::Vector3d> compute_face_normals(const Triangle_arrays& tris)
{
  std::vector<Eigen::Vector3d> normals(tris.num_faces());
  for (std::size_t f = 0; f < tris.num_faces(); ++f) {
    const auto& t = tris.triangles[f];
    const Eigen::Vector3d n = (tris.points[t[1]] - tris.points[t[0]]).cross(tris.points[t[2]] - tris.points[t[0]]);
    const double len = n.norm();
    normals[f] = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  }
  return normals;
}

std::vector<Eigen::Vector3d> compute_face_centroids(const Triangle_arrays& tris)
{
  std::vector<Eigen::Vector3d> c(tris.num_faces());
  for (std::size_t f = 0; f < tris.num_faces(); ++f) {
    const auto& t = tris.triangles[f];
    c[f] = (tris.points[t[0]] + tris.points[t[1]] + tris.points[t[2]]) / 3.0;
  }
  return c;
}

std::vector<double> compute_face_areas(const Triangle_arrays& tris)
{
  std::vector<double> a(tris.num_faces());
  for (std::size_t f = 0; f < tris.num_faces(); ++f) {
    const auto& t = tris.triangles[f];
    a[f] = 0.5 * (tris.points[t[1]] - tris.points[t[0]]).cross(tris.points[t[2]] - tris.points[t[0]]).norm();
  }
  return a;
}

} // namespace sml
