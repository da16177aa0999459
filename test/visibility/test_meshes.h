// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_VISIBILITY_TEST_MESHES_H
#define SML_TEST_VISIBILITY_TEST_MESHES_H

// Small meshes and cameras built in code for the visibility tests.

#include <sml/camera.h>
#include <sml/mesh.h>

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace sml_test {

inline sml::Mesh make_mesh(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<std::array<int, 3>>& triangles)
{
  sml::Mesh mesh;
  std::vector<sml::vertex_descriptor> v;
  for (const auto& p : points) v.push_back(mesh.add_vertex(sml::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : triangles) {
    const sml::face_descriptor f = mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
    EXPECT_NE(f, sml::Mesh::null_face()) << "test mesh is not a valid surface";
  }
  return mesh;
}

/// Appends an axis-aligned rectangle in the plane z = `z`, two triangles
/// facing -z (towards a camera at the origin looking along +z).
inline void add_quad(std::vector<Eigen::Vector3d>& points, std::vector<std::array<int, 3>>& triangles,
                     double x0, double y0, double x1, double y1, double z)
{
  const int b = int(points.size());
  points.insert(points.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
  // Seen from -z with y down, (x0,y0) -> (x0,y1) -> (x1,y1) is counterclockwise.
  triangles.push_back({b, b + 3, b + 2});
  triangles.push_back({b, b + 2, b + 1});
}

inline sml::Camera make_pinhole(int width, int height, double f, double cx, double cy)
{
  sml::Camera c;
  c.model = sml::Camera_model::pinhole;
  c.width = width;
  c.height = height;
  c.params = {f, f, cx, cy};
  return c;
}

} // namespace sml_test

#endif // SML_TEST_VISIBILITY_TEST_MESHES_H
