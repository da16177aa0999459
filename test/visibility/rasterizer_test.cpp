// SPDX-License-Identifier: GPL-3.0-or-later
// The rasterizer on tiny hand-made scenes whose answer is known pixel by pixel.
#include <sml/visibility.h>

#include "visibility/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_rasterizer_test {

namespace {

using sml::Face_id_buffer;
using sml::Visibility_context;
using sml::Visibility_options;
using sml_test::add_quad;
using sml_test::make_mesh;
using sml_test::make_pinhole;

std::size_t count_pixels(const Face_id_buffer& b, std::int32_t face)
{
  std::size_t n = 0;
  for (std::int32_t f : b.face) n += f == face;
  return n;
}

// Two quads facing the camera: A = [-1,1]^2 at z = 5, B = [-4,4]^2 at z = 10.
// f = 32, c = (32, 32) on a 64 x 64 image: A spans 32 -+ 32/5 = [25.6, 38.4]
// pixels, whose centres c + 0.5 fall in it for c = 26..37 (12 x 12 = 144);
// B spans 32 -+ 32*4/10 = [19.2, 44.8], c = 19..44 (26 x 26 = 676, 532 not
// behind A). A third face, a small triangle at z = 8 inside A's silhouette,
// is hidden.
TEST(Rasterizer, NearQuadWinsAndHiddenFaceGetsNothing)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  add_quad(p, t, -1, -1, 1, 1, 5);   // faces 0, 1
  add_quad(p, t, -4, -4, 4, 4, 10);  // faces 2, 3
  const int b = int(p.size());
  p.insert(p.end(), {{-0.5, -0.5, 8}, {-0.5, 0.5, 8}, {0.5, 0.5, 8}});
  t.push_back({b, b + 1, b + 2}); // face 4
  const sml::Mesh mesh = make_mesh(p, t);
  const Visibility_context ctx(mesh);
  const Face_id_buffer buf = ctx.render(make_pinhole(64, 64, 32, 32, 32), sml::Pose());

  ASSERT_EQ(buf.width, 64);
  ASSERT_EQ(buf.height, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const std::size_t i = std::size_t(y) * 64 + x;
      const bool in_a = x >= 26 && x <= 37 && y >= 26 && y <= 37;
      const bool in_b = x >= 19 && x <= 44 && y >= 19 && y <= 44;
      const std::int32_t f = buf.face[i];
      if (in_a) {
        EXPECT_TRUE(f == 0 || f == 1) << x << "," << y;
        EXPECT_FLOAT_EQ(buf.depth[i], 5.0f);
      } else if (in_b) {
        EXPECT_TRUE(f == 2 || f == 3) << x << "," << y;
        EXPECT_FLOAT_EQ(buf.depth[i], 10.0f);
      } else {
        EXPECT_EQ(f, -1) << x << "," << y;
        EXPECT_EQ(buf.depth[i], std::numeric_limits<float>::infinity());
      }
    }
  EXPECT_EQ(count_pixels(buf, 0) + count_pixels(buf, 1), 144u);
  EXPECT_EQ(count_pixels(buf, 2) + count_pixels(buf, 3), 532u);
  EXPECT_EQ(count_pixels(buf, 4), 0u);
  for (const auto& s : buf.subpixel_faces) EXPECT_NE(s.face, 4u) << "a hidden face is not sub-pixel visible";

  // The hidden face alone is seen: 0.5 * 32/8 = 2 pixels from the centre.
  const sml::Mesh alone = make_mesh({{-0.5, -0.5, 8}, {-0.5, 0.5, 8}, {0.5, 0.5, 8}}, {{0, 1, 2}});
  EXPECT_GT(count_pixels(Visibility_context(alone).render(make_pinhole(64, 64, 32, 32, 32), sml::Pose()), 0), 0u);
}

// The pixel sets covered by each triangle of a fan, rendered one at a time,
// must partition the pixels covered by the whole fan: nothing lost, nothing
// counted twice, even where edges and the hub pass exactly through centres.
void check_fan_partition(const std::vector<Eigen::Vector3d>& ring, const Eigen::Vector3d& hub,
                         const sml::Camera& camera, std::size_t expected_total)
{
  std::vector<Eigen::Vector3d> points{hub};
  points.insert(points.end(), ring.begin(), ring.end());
  std::vector<std::array<int, 3>> tris;
  const int n = int(ring.size());
  for (int i = 0; i < n; ++i) tris.push_back({0, 1 + i, 1 + (i + 1) % n});
  const sml::Mesh fan = make_mesh(points, tris);
  const Face_id_buffer all = Visibility_context(fan).render(camera, sml::Pose());
  std::size_t total = 0;
  for (std::int32_t f : all.face) total += f >= 0;
  EXPECT_EQ(total, expected_total);

  std::vector<int> times(all.face.size(), 0);
  for (int i = 0; i < n; ++i) {
    const sml::Mesh one = make_mesh({points[0], points[1 + i], points[1 + (i + 1) % n]}, {{0, 1, 2}});
    const Face_id_buffer b = Visibility_context(one).render(camera, sml::Pose());
    for (std::size_t k = 0; k < b.face.size(); ++k) {
      if (b.face[k] < 0) continue;
      ++times[k];
      EXPECT_EQ(all.face[k], i) << "pixel " << k << " belongs to triangle " << i << " alone, not in the fan";
    }
  }
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_EQ(times[k], all.face[k] >= 0 ? 1 : 0) << "pixel " << k;
}

// fx = fy = 100 and z = 10: 10 pixels per unit; the world point
// ((c + 0.5 - 32) / 10, (r + 0.5 - 32) / 10, 10) is the centre of pixel (c, r).
Eigen::Vector3d at_pixel_centre(int c, int r) { return {(c + 0.5 - 32) / 10.0, (r + 0.5 - 32) / 10.0, 10.0}; }

TEST(Rasterizer, SharedEdgesOfASquareFanCoveredOnce)
{
  // A square from pixel centre 22 to 42 in x and y cut into 8 triangles around
  // the centre of pixel (32, 32): its axes and diagonals run through pixel
  // centres. The top-left rule keeps the left and top sides and drops the
  // right and bottom ones: 20 x 20 pixels.
  const std::vector<Eigen::Vector3d> ring{at_pixel_centre(22, 22), at_pixel_centre(32, 22), at_pixel_centre(42, 22),
                                          at_pixel_centre(42, 32), at_pixel_centre(42, 42), at_pixel_centre(32, 42),
                                          at_pixel_centre(22, 42), at_pixel_centre(22, 32)};
  check_fan_partition(ring, at_pixel_centre(32, 32), make_pinhole(64, 64, 100, 32, 32), 400);
}

TEST(Rasterizer, SharedEdgesOfAnIrregularFanCoveredOnce)
{
  // Seven triangles with lattice vertices (edges hit many pixel centres). The
  // expected count is that of pixel centres inside the heptagon, with those
  // on its boundary kept on top and left edges only, counted in the test
  // with exact integer arithmetic.
  const int hub_c = 30, hub_r = 33;
  const std::vector<std::array<int, 2>> offsets{{9, 0}, {6, 7}, {-2, 9}, {-8, 4}, {-7, -5}, {0, -9}, {6, -6}};
  std::vector<Eigen::Vector3d> ring;
  for (const auto& o : offsets) ring.push_back(at_pixel_centre(hub_c + o[0], hub_r + o[1]));
  // Offsets go clockwise on screen (y down); edge (a -> b) keeps p if
  // cross(b - a, p - a) > 0, or == 0 on a top (dy == 0, dx > 0) or left (dy < 0) edge.
  std::size_t expected = 0;
  for (int r = -12; r <= 12; ++r)
    for (int c = -12; c <= 12; ++c) {
      bool inside = true;
      for (std::size_t i = 0; i < offsets.size() && inside; ++i) {
        const auto& a = offsets[i];
        const auto& b = offsets[(i + 1) % offsets.size()];
        const int ex = b[0] - a[0], ey = b[1] - a[1];
        const int e = ex * (r - a[1]) - ey * (c - a[0]);
        const bool top_left = ey < 0 || (ey == 0 && ex > 0);
        inside = e > 0 || (e == 0 && top_left);
      }
      expected += inside;
    }
  EXPECT_GT(expected, 150u);
  check_fan_partition(ring, at_pixel_centre(hub_c, hub_r), make_pinhole(64, 64, 100, 32, 32), expected);
}

// A floor triangle in the plane y = 1 under the camera, with a vertex behind
// it (z = -5): it must be clipped at the near plane, not dropped or folded.
// The ray through the centre of pixel (c, r) has direction
// ((c + 0.5 - cx)/f, (r + 0.5 - cy)/f, 1) and meets the floor at depth
// z = f / (r + 0.5 - cy).
TEST(Rasterizer, TriangleCrossingTheNearPlaneIsClipped)
{
  const sml::Mesh floor = make_mesh({{-10, 1, -5}, {10, 1, -5}, {0, 1, 20}}, {{0, 1, 2}});
  const double f = 40, cx = 40, cy = 30;
  const sml::Camera camera = make_pinhole(80, 60, f, cx, cy);
  const Face_id_buffer buf = Visibility_context(floor).render(camera, sml::Pose());
  std::size_t covered = 0, checked = 0;
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 80; ++c) {
      const std::size_t i = std::size_t(r) * 80 + c;
      const double dy = (r + 0.5 - cy) / f, dx = (c + 0.5 - cx) / f;
      bool expected = false, near_edge = false;
      if (dy > 0) {
        const double z = 1.0 / dy, x = dx * z; // the hit on the floor
        // Inside the triangle (x, z): z >= -5, and left/right of the two slanted edges.
        const double e1 = (x + 10) * 25 - (z + 5) * 10;  // edge (-10,-5) -> (0,20)
        const double e2 = (10 - x) * 25 - (z + 5) * 10;  // edge (10,-5) -> (0,20)
        expected = e1 > 0 && e2 > 0;
        near_edge = std::abs(e1) < 1e-6 || std::abs(e2) < 1e-6;
        if (expected && !near_edge) {
          EXPECT_EQ(buf.face[i], 0) << c << "," << r;
          EXPECT_NEAR(buf.depth[i], z, 1e-5 * z) << c << "," << r;
          ++checked;
        }
      }
      if (!expected && !near_edge) EXPECT_EQ(buf.face[i], -1) << c << "," << r;
      covered += buf.face[i] == 0;
    }
  // Rows below the centre see the floor; everything up to 20 units away is covered.
  EXPECT_GT(checked, 1000u);
  EXPECT_GE(covered, checked);
}

TEST(Rasterizer, FacesOutsideTheViewAreCulled)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  add_quad(p, t, -1, -1, 1, 1, -5);   // behind the camera
  add_quad(p, t, 30, -1, 32, 1, 5);   // far right of the view
  add_quad(p, t, 0, 0, 20, 20, 5);    // partly in view: from the centre to the corner
  const Face_id_buffer buf = Visibility_context(make_mesh(p, t)).render(make_pinhole(64, 64, 32, 32, 32), sml::Pose());
  EXPECT_EQ(count_pixels(buf, 0) + count_pixels(buf, 1) + count_pixels(buf, 2) + count_pixels(buf, 3), 0u);
  // The third quad starts at pixel coordinate 32: columns and rows 32..63.
  EXPECT_EQ(count_pixels(buf, 4) + count_pixels(buf, 5), 32u * 32u);
  for (const auto& s : buf.subpixel_faces) EXPECT_GE(s.face, 4u);
}

TEST(Rasterizer, BackFacesKeptByDefaultDroppedOnRequest)
{
  // A quad facing away from the camera (its vertex order reversed).
  const sml::Mesh mesh = make_mesh({{-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}}, {{0, 3, 2}, {0, 2, 1}});
  const sml::Mesh away = make_mesh({{-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}}, {{0, 2, 3}, {0, 1, 2}});
  const sml::Camera camera = make_pinhole(64, 64, 32, 32, 32);
  Visibility_options cull;
  cull.cull_back_faces = true;
  const auto covered = [](const Face_id_buffer& b) { return b.face.size() - count_pixels(b, -1); };
  EXPECT_EQ(covered(Visibility_context(mesh).render(camera, sml::Pose())), 144u);
  EXPECT_EQ(covered(Visibility_context(mesh).render(camera, sml::Pose(), cull)), 144u);
  EXPECT_EQ(covered(Visibility_context(away).render(camera, sml::Pose())), 144u);
  const Face_id_buffer culled = Visibility_context(away).render(camera, sml::Pose(), cull);
  EXPECT_EQ(covered(culled), 0u);
  EXPECT_TRUE(culled.subpixel_faces.empty());
}

// Tiny triangles: one alone, one in front of quad A, one behind it. Only the
// two whose centroid is visible are recorded, at the pixel of their centroid,
// with their projected area; faces that own pixels are never recorded.
TEST(Rasterizer, SubpixelFacesRecordedWhenTheirCentroidIsVisible)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  add_quad(p, t, -1, -1, 1, 1, 5); // faces 0, 1: pixels 26..37
  const auto tiny = [&](double x, double y, double z) {
    // Legs of 0.02 units at depth z: 0.02 * 32 / z pixels each.
    const int b = int(p.size());
    p.insert(p.end(), {{x, y, z}, {x, y + 0.02, z}, {x + 0.02, y, z}});
    t.push_back({b, b + 1, b + 2});
  };
  // Face 2 alone at (2, 2, 8): centroid x = (2 + 0.02/3) * 32/8 + 32 = 40.0267,
  // pixel (40, 40); area = 0.5 * (0.02 * 4)^2 = 0.0032 px^2. The triangle
  // spans [40, 40.08]: no pixel centre.
  tiny(2.0, 2.0, 8.0);
  tiny(0.1, 0.1, 4.0); // face 3, in front of A: pixel (32 + 0.1067*8 = 32.85) -> 32
  tiny(0.1, 0.1, 6.0); // face 4, behind A
  const Face_id_buffer buf = Visibility_context(make_mesh(p, t)).render(make_pinhole(64, 64, 32, 32, 32), sml::Pose());
  ASSERT_EQ(buf.subpixel_faces.size(), 2u);
  EXPECT_EQ(buf.subpixel_faces[0].face, 2u);
  EXPECT_EQ(buf.subpixel_faces[0].x, 40);
  EXPECT_EQ(buf.subpixel_faces[0].y, 40);
  EXPECT_NEAR(buf.subpixel_faces[0].area, 0.0032, 1e-6);
  EXPECT_EQ(buf.subpixel_faces[1].face, 3u);
  EXPECT_EQ(buf.subpixel_faces[1].x, 32);
  EXPECT_EQ(buf.subpixel_faces[1].y, 32);
  EXPECT_NEAR(buf.subpixel_faces[1].area, 0.5 * 0.16 * 0.16, 1e-6);
  EXPECT_EQ(count_pixels(buf, 2) + count_pixels(buf, 3) + count_pixels(buf, 4), 0u);

  Visibility_options off;
  off.record_subpixel_faces = false;
  EXPECT_TRUE(Visibility_context(make_mesh(p, t)).render(make_pinhole(64, 64, 32, 32, 32), sml::Pose(), off)
                .subpixel_faces.empty());
}

TEST(Rasterizer, PoseAndScaledCameraMoveTheImage)
{
  // The camera at (0, 0, -5) looking along +z: quad A at z = 0 is 5 away,
  // like the first test. x_cam = X + t with t = (0, 0, 5).
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  add_quad(p, t, -1, -1, 1, 1, 0);
  const sml::Mesh mesh = make_mesh(p, t);
  sml::Pose pose;
  pose.t = Eigen::Vector3d(0, 0, 5);
  const Visibility_context ctx(mesh);
  const Face_id_buffer b = ctx.render(make_pinhole(64, 64, 32, 32, 32), pose);
  EXPECT_EQ(b.face.size() - count_pixels(b, -1), 144u);
  EXPECT_FLOAT_EQ(b.depth[32 * 64 + 32], 5.0f);
  // At half the resolution: f = 16, c = 16, A spans [12.8, 19.2]: c = 13..18.
  const Face_id_buffer h = ctx.render(make_pinhole(64, 64, 32, 32, 32).scaled_to(32, 32), pose);
  EXPECT_EQ(h.width, 32);
  EXPECT_EQ(h.face.size() - count_pixels(h, -1), 36u);
}

TEST(Rasterizer, RejectsAMalformedCamera)
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  add_quad(p, t, -1, -1, 1, 1, 5);
  const sml::Mesh mesh = make_mesh(p, t);
  sml::Camera c = make_pinhole(64, 64, 32, 32, 32);
  c.params.pop_back();
  EXPECT_THROW(Visibility_context(mesh).render(c, sml::Pose()), std::invalid_argument);
  const Face_id_buffer empty = Visibility_context(mesh).render(make_pinhole(0, 0, 32, 32, 32), sml::Pose());
  EXPECT_TRUE(empty.face.empty());
}

} // namespace

} // namespace sml_rasterizer_test
