// SPDX-License-Identifier: GPL-3.0-or-later
// The rasterizer against the ray caster on a procedural scene (a bumpy ground,
// boxes and a sphere, ~47k faces) seen from several views, one of them from
// inside the scene and some with lens distortion; plus determinism and
// thread safety.
#include <sml/visibility.h>

#include "visibility/test_meshes.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_backend_agreement_test {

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

sml::Mesh make_scene()
{
  std::vector<Eigen::Vector3d> p;
  std::vector<std::array<int, 3>> t;
  // Ground: 60 x 60 units, 140 x 140 quads, gentle bumps.
  add_grid(p, t, 140, 140, [](double u, double v) {
    const double x = -30 + 60 * u, y = -30 + 60 * v;
    return Eigen::Vector3d(x, y, 0.3 * std::sin(0.5 * x) * std::cos(0.4 * y) + 0.05 * std::sin(3 * x + 2 * y));
  });
  // Boxes, each side a 4 x 4 grid.
  const double boxes[][6] = {{-12, -8, 0, 4, 3, 6}, {5, -15, 0, 6, 5, 3}, {10, 8, 0, 3, 8, 9},
                             {-18, 12, 0, 5, 5, 4}, {-3, 14, 0, 2, 2, 12}, {15, -2, 0, 2, 3, 2}};
  for (const auto& b : boxes) {
    const Eigen::Vector3d o(b[0], b[1], b[2] - 0.5), s(b[3], b[4], b[5] + 0.5);
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side)
        add_grid(p, t, 4, 4, [&](double u, double v) {
          Eigen::Vector3d q;
          q[axis] = side;
          q[(axis + 1) % 3] = side ? u : v; // flip the winding on one side
          q[(axis + 2) % 3] = side ? v : u;
          return Eigen::Vector3d(o + q.cwiseProduct(s));
        });
  }
  // A sphere of radius 4 at (0, 0, 5), 80 x 40 quads between latitudes +-85.
  add_grid(p, t, 80, 40, [](double u, double v) {
    const double lon = 2 * M_PI * u, lat = (-85 + 170 * v) * M_PI / 180;
    return Eigen::Vector3d(4 * std::cos(lat) * std::cos(lon), 4 * std::cos(lat) * std::sin(lon), 5 + 4 * std::sin(lat));
  });
  return sml_test::make_mesh(p, t);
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
  Pose pose;
};

std::vector<Test_view> make_views()
{
  return {
    {"overview", make_camera(Camera_model::pinhole, {300, 300, 160, 120}, 320, 240),
     look_at({-35, -35, 25}, {0, 0, 0})},
    {"opencv distortion", make_camera(Camera_model::opencv, {260, 255, 200, 150, -0.2, 0.05, 0.001, -0.001}, 400, 300),
     look_at({30, -10, 8}, {0, 0, 2})},
    {"inside, radial", make_camera(Camera_model::radial, {150, 160, 120, -0.08, 0.01}, 320, 240),
     look_at({2, -6, 1.5}, {12, -2, 1})},
    {"sphere close, simple radial", make_camera(Camera_model::simple_radial, {400, 160, 120, 0.05}, 320, 240),
     look_at({0, -12, 6}, {0, 0, 5})},
    {"far, sub-pixel faces", make_camera(Camera_model::simple_pinhole, {120, 80, 60}, 160, 120),
     look_at({-60, 50, 40}, {0, 0, 0})},
  };
}

const sml::Mesh& scene()
{
  static const sml::Mesh mesh = make_scene();
  return mesh;
}

Face_id_buffer render(const Visibility_context& ctx, const Test_view& v, Visibility_backend backend,
                      bool cull = false)
{
  Visibility_options o;
  o.backend = backend;
  o.cull_back_faces = cull;
  return ctx.render(v.camera, v.pose, o);
}

void expect_agreement(const Face_id_buffer& r, const Face_id_buffer& c, const char* name, double depth_tolerance)
{
  ASSERT_EQ(r.face.size(), c.face.size());
  std::size_t both = 0, same = 0, either = 0, one = 0, depth_ok = 0;
  for (std::size_t i = 0; i < r.face.size(); ++i) {
    const bool a = r.face[i] >= 0, b = c.face[i] >= 0;
    either += a || b;
    one += a != b;
    if (!(a && b)) continue;
    ++both;
    if (r.face[i] != c.face[i]) continue;
    ++same;
    depth_ok += std::abs(r.depth[i] - c.depth[i]) <= depth_tolerance * c.depth[i];
  }
  std::printf("  %-28s covered %6zu  same face %.4f  coverage differs %.4f  depth within %.0e %.4f\n", name, both,
              double(same) / both, double(one) / either, depth_tolerance, double(depth_ok) / same);
  EXPECT_GT(both, r.face.size() / 8) << name << ": the view should see the scene";
  EXPECT_GE(double(same), 0.99 * double(both)) << name;
  EXPECT_LE(double(one), 0.01 * double(either)) << name;
  EXPECT_GE(double(depth_ok), 0.99 * double(same)) << name;
}

TEST(Visibility_backends, AgreeOnTheFaceAndTheCoverage)
{
  const Visibility_context ctx(scene());
  ASSERT_GT(ctx.triangles().num_faces(), 45000u);
  for (const Test_view& v : make_views()) {
    // The rasterizer's depth is that of the straight-edged projected triangle:
    // exact without distortion, approximate with it.
    const double tol = v.camera.has_distortion() ? 1e-2 : 1e-4;
    expect_agreement(render(ctx, v, Visibility_backend::rasterize), render(ctx, v, Visibility_backend::ray_cast),
                     v.name, tol);
    const std::string culled = std::string(v.name) + ", culled";
    expect_agreement(render(ctx, v, Visibility_backend::rasterize, true),
                     render(ctx, v, Visibility_backend::ray_cast, true), culled.c_str(), tol);
  }
}

TEST(Visibility_backends, AgreeOnSubpixelFaces)
{
  // From far away most faces are smaller than a pixel. A face is "seen" if it
  // owns a pixel or is recorded as sub-pixel; the two backends see nearly the
  // same faces (they differ on faces whose pixel centres are near edges).
  const Visibility_context ctx(scene());
  const Test_view v = make_views().back();
  const auto seen = [](const Face_id_buffer& b, std::size_t& subpixel) {
    std::set<std::int32_t> s(b.face.begin(), b.face.end());
    s.erase(-1);
    const std::size_t owning = s.size();
    for (const auto& f : b.subpixel_faces) {
      EXPECT_EQ(s.count(std::int32_t(f.face)), 0u) << "a face owning a pixel is also recorded sub-pixel";
      s.insert(std::int32_t(f.face));
      EXPECT_GE(f.area, 0.0f);
    }
    subpixel = s.size() - owning;
    return s;
  };
  std::size_t sub_r = 0, sub_c = 0;
  const std::set<std::int32_t> r = seen(render(ctx, v, Visibility_backend::rasterize), sub_r);
  const std::set<std::int32_t> c = seen(render(ctx, v, Visibility_backend::ray_cast), sub_c);
  std::size_t common = 0;
  for (std::int32_t f : r) common += c.count(f);
  std::printf("  seen faces: rasterizer %zu (%zu sub-pixel), ray caster %zu (%zu sub-pixel), common %zu\n", r.size(),
              sub_r, c.size(), sub_c, common);
  EXPECT_GT(sub_r, r.size() / 3) << "the far view should have many sub-pixel faces";
  EXPECT_GE(double(common), 0.97 * double(std::max(r.size(), c.size())));
}

TEST(Visibility_backends, SameResultWhateverTheThreadCount)
{
  const Visibility_context ctx(scene());
  const std::vector<Test_view> views = make_views();
  for (const Visibility_backend backend : {Visibility_backend::rasterize, Visibility_backend::ray_cast}) {
    std::vector<Face_id_buffer> reference;
    tbb::task_arena(1).execute([&] {
      for (const Test_view& v : views) reference.push_back(render(ctx, v, backend));
    });
    // The rasterizer cuts the image into one row band per thread of the arena,
    // so these change how the work is split even where the machine has fewer
    // cores (TBB then warns that it cannot add workers).
    for (int threads : {2, 3, 7}) {
      tbb::task_arena(threads).execute([&] {
        // Several views at once, each render possibly parallel inside (and
        // the first ray cast building the AABB tree under the once_flag).
        std::vector<Face_id_buffer> out(views.size());
        tbb::parallel_for(std::size_t(0), views.size(), [&](std::size_t i) { out[i] = render(ctx, views[i], backend); });
        for (std::size_t i = 0; i < views.size(); ++i) {
          EXPECT_EQ(out[i].face, reference[i].face) << views[i].name << ", " << threads << " threads";
          EXPECT_EQ(out[i].depth, reference[i].depth) << views[i].name;
          ASSERT_EQ(out[i].subpixel_faces.size(), reference[i].subpixel_faces.size()) << views[i].name;
          for (std::size_t k = 0; k < out[i].subpixel_faces.size(); ++k) {
            EXPECT_EQ(out[i].subpixel_faces[k].face, reference[i].subpixel_faces[k].face);
            EXPECT_EQ(out[i].subpixel_faces[k].area, reference[i].subpixel_faces[k].area);
          }
        }
      });
    }
  }
}

TEST(Visibility_backends, PrintsRenderTimes)
{
  // Informative only (no assertion): seconds per render at 1600 x 1200.
  const Visibility_context ctx(scene());
  const Test_view v = make_views().front();
  const Camera big = v.camera.scaled_to(1600, 1200);
  for (const Visibility_backend backend : {Visibility_backend::rasterize, Visibility_backend::ray_cast}) {
    Visibility_options o;
    o.backend = backend;
    ctx.render(big.scaled_to(160, 120), v.pose, o); // builds the AABB tree, outside the timing
    const auto t0 = std::chrono::steady_clock::now();
    const Face_id_buffer b = ctx.render(big, v.pose, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  %s, %zu faces, 1600x1200: %.3f s\n",
                backend == Visibility_backend::rasterize ? "rasterize" : "ray cast ", ctx.triangles().num_faces(), s);
    EXPECT_EQ(b.face.size(), 1600u * 1200u);
  }
}

} // namespace

} // namespace sml_backend_agreement_test
