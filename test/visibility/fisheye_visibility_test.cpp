// SPDX-License-Identifier: GPL-3.0-or-later
// Visibility through the fisheye, FOV and full OpenCV cameras: the rasterizer
// against the exact ray caster from inside a room, including a lens whose
// image reaches beyond 90 degrees (the frustum is then only the near plane:
// nothing behind the camera plane may appear, everything in front must), and
// the time of a fisheye view against a pinhole one.
#include "visibility/test_meshes.h"

#include <sml/visibility.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_fisheye_visibility_test {

namespace {

using sml::Camera;
using sml::Camera_model;
using sml::Face_id_buffer;
using sml::Pose;
using sml::Visibility_backend;
using sml::Visibility_context;
using sml::Visibility_options;
using sml_test::add_grid;
using sml_test::look_at;

// A closed room of 20 units, each wall an n x n grid, a sphere and a pillar in it.
sml::Mesh make_room(int n)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      add_grid(p, t, n, n, [&](double u, double v) {
        Eigen::Vector3d q;
        q[axis] = side ? 10.0 : -10.0;
        q[(axis + 1) % 3] = -10.0 + 20.0 * (side ? u : v);
        q[(axis + 2) % 3] = -10.0 + 20.0 * (side ? v : u);
        return q;
      });
  add_grid(p, t, 60, 30, [](double u, double v) {
    const double lon = 2 * M_PI * u, lat = (-80 + 160 * v) * M_PI / 180;
    return Eigen::Vector3d(3 + 2 * std::cos(lat) * std::cos(lon), 5 + 2 * std::cos(lat) * std::sin(lon),
                           1 + 2 * std::sin(lat));
  });
  add_grid(p, t, 24, 40, [](double u, double v) {
    const double a = 2 * M_PI * u;
    return Eigen::Vector3d(-4 + 0.8 * std::cos(a), 2 + 0.8 * std::sin(a), -10 + 20 * v);
  });
  return sml_test::make_mesh(p, t);
}

const sml::Mesh& room()
{
  static const sml::Mesh mesh = make_room(80);
  return mesh;
}

Camera make_camera(Camera_model model, std::vector<double> params, int width, int height)
{
  Camera c;
  c.model = model;
  c.width = width;
  c.height = height;
  c.params = std::move(params);
  return c;
}

struct Test_view
{
  const char* name;
  Camera camera;
};

std::vector<Test_view> narrow_views()
{
  // 400 x 300: the corners are 250 px from the centre, within 90 degrees.
  return {
    {"opencv fisheye", make_camera(Camera_model::opencv_fisheye, {180, 182, 200, 150, 0.03, -0.005, 0.001, -0.0002}, 400, 300)},
    {"fov", make_camera(Camera_model::fov, {180, 181, 201, 149, 1.0}, 400, 300)},
    {"thin prism fisheye", make_camera(Camera_model::thin_prism_fisheye,
                                        {200, 200, 200, 150, 0.02, -0.003, 0.0005, -0.0004, 0.0002, 0, 0.0003, -0.0002},
                                        400, 300)},
    {"simple radial fisheye", make_camera(Camera_model::simple_radial_fisheye, {190, 200, 150, 0.02}, 400, 300)},
    {"radial fisheye", make_camera(Camera_model::radial_fisheye, {190, 200, 150, 0.02, -0.002}, 400, 300)},
    {"full opencv", make_camera(Camera_model::full_opencv,
                                {260, 255, 200, 150, -0.2, 0.05, 0.001, -0.001, 0.002, 0.05, -0.01, 0.002}, 400, 300)},
  };
}

const Pose view_pose() { return look_at({0.5, -1.0, 0.3}, {3, 8, 1}); }

Face_id_buffer render(const Visibility_context& ctx, const Camera& camera, Visibility_backend backend)
{
  Visibility_options o;
  o.backend = backend;
  return ctx.render(camera, view_pose(), o);
}

struct Agreement
{
  std::size_t covered = 0, same = 0, either = 0, one = 0, depth_ok = 0;
};

Agreement compare(const Face_id_buffer& r, const Face_id_buffer& c, double depth_tolerance)
{
  Agreement a;
  for (std::size_t i = 0; i < r.face.size(); ++i) {
    const bool x = r.face[i] >= 0, y = c.face[i] >= 0;
    a.either += x || y;
    a.one += x != y;
    if (!(x && y)) continue;
    ++a.covered;
    if (r.face[i] != c.face[i]) continue;
    ++a.same;
    a.depth_ok += std::abs(r.depth[i] - c.depth[i]) <= depth_tolerance * c.depth[i];
  }
  return a;
}

TEST(Wide_angle_visibility, RasterizerAgreesWithTheRayCaster)
{
  const Visibility_context ctx(room());
  for (const Test_view& v : narrow_views()) {
    const Face_id_buffer r = render(ctx, v.camera, Visibility_backend::rasterize);
    const Face_id_buffer c = render(ctx, v.camera, Visibility_backend::ray_cast);
    const Agreement a = compare(r, c, 1e-2);
    std::printf("  %-22s covered %6zu  same face %.4f  coverage differs %.4f  depth within 1%% %.4f\n", v.name,
                a.covered, double(a.same) / a.covered, double(a.one) / a.either, double(a.depth_ok) / a.same);
    // Inside a closed room every pixel sees a wall.
    EXPECT_EQ(a.covered, r.face.size()) << v.name;
    EXPECT_GE(double(a.same), 0.99 * double(a.covered)) << v.name;
    EXPECT_GE(double(a.depth_ok), 0.99 * double(a.same)) << v.name;
    for (std::size_t i = 0; i < r.face.size(); ++i) ASSERT_GT(r.depth[i], 0.0f) << v.name;
  }
}

TEST(Wide_angle_visibility, BeyondNinetyDegreesNothingIsSeenAndInFrontEverything)
{
  // f = 100 px on 400 x 300: 90 degrees is 157 px from the centre, the
  // corners (250 px) look 143 degrees away from the axis. The undistorted
  // image is unbounded; the frustum is the half-space in front of the camera.
  const Visibility_context ctx(room());
  for (const Camera& camera :
       {make_camera(Camera_model::opencv_fisheye, {100, 100, 200, 150, 0, 0, 0, 0}, 400, 300),
        make_camera(Camera_model::simple_radial_fisheye, {100, 200, 150, 0}, 400, 300)}) {
    const std::string name = sml::camera_model_name(camera.model);
    const Face_id_buffer r = render(ctx, camera, Visibility_backend::rasterize);
    const Face_id_buffer c = render(ctx, camera, Visibility_backend::ray_cast);
    std::size_t inside = 0, inside_seen = 0, beyond = 0, beyond_seen = 0;
    for (int row = 0; row < 300; ++row)
      for (int col = 0; col < 400; ++col) {
        const double radius = std::hypot(col + 0.5 - 200, row + 0.5 - 150);
        const std::size_t i = std::size_t(row) * 400 + col;
        if (radius < 100 * M_PI / 2 - 2) { // clear of the 90-degree circle
          ++inside;
          inside_seen += r.face[i] >= 0 && c.face[i] >= 0;
        } else if (radius > 100 * M_PI / 2 + 2) {
          ++beyond;
          beyond_seen += r.face[i] >= 0 || c.face[i] >= 0;
        }
      }
    std::printf("  %-22s within 90 degrees %zu px, seen %zu; beyond %zu px, seen %zu\n", name.c_str(), inside,
                inside_seen, beyond, beyond_seen);
    EXPECT_GT(beyond, 40000u);
    EXPECT_EQ(beyond_seen, 0u) << name << ": a pixel beyond 90 degrees shows a face";
    EXPECT_EQ(inside_seen, inside) << name << ": a pixel within 90 degrees shows no wall";
    const Agreement a = compare(r, c, 5e-2);
    std::printf("  %-22s same face %.4f  coverage differs %.4f\n", name.c_str(), double(a.same) / a.covered,
                double(a.one) / a.either);
    EXPECT_GE(double(a.same), 0.98 * double(a.covered)) << name;
    EXPECT_LE(double(a.one), 0.01 * double(a.either)) << name;
  }
}

TEST(Wide_angle_visibility, RasterizationTimeFisheyeAgainstPinhole)
{
  // About 350k faces, 1600 x 1200, the same pose; best of three. The fisheye sees
  // more of the room than the pinhole of the same focal length.
  const sml::Mesh big = make_room(170);
  const Visibility_context ctx(big);
  const struct
  {
    const char* name;
    Camera camera;
  } cameras[] = {
    {"PINHOLE", make_camera(Camera_model::pinhole, {720, 720, 800, 600}, 1600, 1200)},
    {"OPENCV", make_camera(Camera_model::opencv, {720, 720, 800, 600, -0.05, 0.01, 0.0005, -0.0005}, 1600, 1200)},
    {"OPENCV_FISHEYE", make_camera(Camera_model::opencv_fisheye, {720, 720, 800, 600, 0.03, -0.005, 0.001, -0.0002},
                                   1600, 1200)},
    {"FOV", make_camera(Camera_model::fov, {720, 720, 800, 600, 1.0}, 1600, 1200)},
  };
  for (const auto& c : cameras) {
    double best = 1e30;
    std::size_t covered = 0;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const Face_id_buffer b = render(ctx, c.camera, Visibility_backend::rasterize);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      covered = 0;
      for (const std::int32_t f : b.face) covered += f >= 0;
    }
    std::printf("  rasterize %-15s %zu faces, 1600x1200: %.3f s (covered %zu px)\n", c.name, ctx.triangles().num_faces(),
                best, covered);
    EXPECT_EQ(covered, 1600u * 1200u) << c.name;
  }
}

} // namespace

} // namespace sml_fisheye_visibility_test
