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

/// Appends a grid of `nu` x `nv` quads (two triangles each) whose vertex
/// (i, j) is `at(i / nu, j / nv)`.
template <typename Surface>
void add_grid(std::vector<Eigen::Vector3d>& points, std::vector<std::array<int, 3>>& triangles, int nu, int nv,
              const Surface& at)
{
  const int b = int(points.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) points.push_back(at(double(i) / nu, double(j) / nv));
  const auto id = [&](int i, int j) { return b + j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

/// The pose of a camera at `eye` looking at `target`, world z up (image y down).
inline sml::Pose look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target)
{
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  sml::Pose pose;
  pose.R.row(0) = right.transpose();
  pose.R.row(1) = down.transpose();
  pose.R.row(2) = forward.transpose();
  pose.t = -pose.R * eye;
  return pose;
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
