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
#include <string>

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

// The scene with its faces in a shuffled order: the blocks of nearby faces
// (face_blocks.h) are then anything but runs of the face index.
sml::Mesh make_shuffled_scene()
{
  const sml::Triangle_arrays arrays = sml::make_triangle_arrays(scene());
  std::vector<Eigen::Vector3d> p = arrays.points;
  std::vector<std::array<int, 3>> t;
  for (const auto& f : arrays.triangles) t.push_back({int(f[0]), int(f[1]), int(f[2])});
  std::uint64_t state = 12345;
  for (std::size_t i = t.size(); i > 1; --i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(t[i - 1], t[std::size_t(state >> 33) % i]);
  }
  return sml_test::make_mesh(p, t);
}

void expect_same_buffers(const Face_id_buffer& a, const Face_id_buffer& b, const std::string& name)
{
  EXPECT_EQ(a.face, b.face) << name;
  EXPECT_EQ(a.depth, b.depth) << name;
  ASSERT_EQ(a.subpixel_faces.size(), b.subpixel_faces.size()) << name;
  for (std::size_t k = 0; k < a.subpixel_faces.size(); ++k) {
    EXPECT_EQ(a.subpixel_faces[k].face, b.subpixel_faces[k].face) << name;
    EXPECT_EQ(a.subpixel_faces[k].x, b.subpixel_faces[k].x) << name;
    EXPECT_EQ(a.subpixel_faces[k].y, b.subpixel_faces[k].y) << name;
    EXPECT_EQ(a.subpixel_faces[k].area, b.subpixel_faces[k].area) << name;
  }
}

TEST(Visibility_backends, SkippingBlocksOutsideTheFrustumChangesNoBit)
{
  // Views that see all, part or none of the scene, from outside and from
  // inside, through distortion and a fisheye that reaches past 90 degrees
  // (sides at infinity: only the near plane culls), with and without back-face
  // culling; each rendered by looking at every face and by skipping blocks.
  std::vector<Test_view> views = make_views();
  views.push_back({"street level, narrow", make_camera(Camera_model::pinhole, {900, 900, 160, 120}, 320, 240),
                   look_at({-25, -25, 1.5}, {-20, -25, 1.2})});
  views.push_back({"looking away", make_camera(Camera_model::pinhole, {300, 300, 160, 120}, 320, 240),
                   look_at({-35, -35, 25}, {-70, -70, 40})});
  views.push_back({"corner, grazing", make_camera(Camera_model::opencv, {200, 200, 160, 120, -0.1, 0.01, 0, 0}, 320, 240),
                   look_at({29, 29, 0.4}, {20, 25, 0.2})});
  views.push_back({"fisheye past 90 degrees", make_camera(Camera_model::opencv_fisheye, {60, 60, 160, 120, 0, 0, 0, 0}, 320, 240),
                   look_at({3, 3, 2}, {10, 3, 2})});
  views.push_back({"above, looking down", make_camera(Camera_model::pinhole, {500, 500, 100, 100}, 200, 200),
                   look_at({8, 8, 30}, {8, 8.001, 0})});
  for (const bool shuffled : {false, true}) {
    const sml::Mesh mesh = shuffled ? make_shuffled_scene() : scene();
    const Visibility_context ctx(mesh);
    // The context builds its blocks at the 9th render that asks for them.
    Visibility_options warm_up;
    for (int k = 0; k < 8; ++k) ctx.render(sml_test::make_pinhole(4, 4, 2, 2, 2), Pose(), warm_up);
    for (const bool cull_back : {false, true})
      for (const Test_view& v : views) {
        Visibility_options all, blocks;
        all.cull_back_faces = blocks.cull_back_faces = cull_back;
        all.cull_by_blocks = false;
        blocks.cull_by_blocks = true;
        const std::string name = std::string(v.name) + (shuffled ? ", shuffled faces" : "") +
                                 (cull_back ? ", back faces culled" : "");
        const Face_id_buffer a = ctx.render(v.camera, v.pose, all);
        const Face_id_buffer b = ctx.render(v.camera, v.pose, blocks);
        expect_same_buffers(a, b, name);
        // At a quarter of the resolution: more faces below a pixel.
        const Camera small = v.camera.scaled_to(v.camera.width / 4, v.camera.height / 4);
        expect_same_buffers(ctx.render(small, v.pose, all), ctx.render(small, v.pose, blocks), name + ", 1/4 size");
      }
  }
}

TEST(Visibility_backends, NearPlaneIsTheSameOnceTheBlocksAreBuilt)
{
  // near_plane_of_view scans every used vertex until the blocks are built,
  // then only the blocks whose box may hold a nearer one: the same value,
  // for cameras outside, inside, level with and behind parts of the scene.
  for (const bool shuffled : {false, true}) {
    const sml::Mesh mesh = shuffled ? make_shuffled_scene() : scene();
    const Visibility_context fresh(mesh), built(mesh);
    for (int k = 0; k < 9; ++k) built.render(sml_test::make_pinhole(4, 4, 2, 2, 2), Pose());
    std::vector<Pose> poses;
    for (const Test_view& v : make_views()) poses.push_back(v.pose);
    std::uint64_t state = 99;
    const auto uniform = [&](double lo, double hi) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return lo + (hi - lo) * double(state >> 11) / double(std::uint64_t(1) << 53);
    };
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector3d eye(uniform(-40, 40), uniform(-40, 40), uniform(-1, 30));
      const Eigen::Vector3d target(uniform(-30, 30), uniform(-30, 30), uniform(-2, 10));
      if ((target - eye).norm() > 1e-3) poses.push_back(look_at(eye, target));
    }
    poses.push_back(look_at({0, 0, 5}, {1, 0, 5}));         // inside the sphere
    poses.push_back(look_at({-12, -8, 1}, {-11, -8, 1}));   // inside a box
    poses.push_back(look_at({0, -30, 0.001}, {0, 0, 0}));  // on the ground's edge
    for (const Pose& pose : poses)
      EXPECT_EQ(fresh.near_plane_of_view(pose), built.near_plane_of_view(pose))
        << (shuffled ? "shuffled, " : "") << "eye " << pose.center().transpose();
    EXPECT_GT(built.near_plane_of_view(poses.front()), 0.0);
  }
}

TEST(Visibility_backends, PrintsRenderTimesWithAndWithoutBlocks)
{
  // Informative only (no assertion on time): a narrow view of a corner of
  // the scene, which sees a few percent of its faces.
  const Visibility_context ctx(scene());
  const Camera camera = make_camera(Camera_model::pinhole, {1800, 1800, 800, 600}, 1600, 1200);
  const Pose pose = look_at({-25, -25, 1.5}, {-20, -25, 1.2});
  for (int k = 0; k < 9; ++k) ctx.render(camera.scaled_to(16, 12), pose);  // the blocks are built at the 9th
  for (const bool blocks : {false, true, false, true}) {
    Visibility_options o;
    o.cull_by_blocks = blocks;
    const auto t0 = std::chrono::steady_clock::now();
    const Face_id_buffer b = ctx.render(camera, pose, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  rasterize, %zu faces, narrow view 1600x1200, %s: %.4f s\n", ctx.triangles().num_faces(),
                blocks ? "blocks skipped" : "every face looked at", s);
    EXPECT_EQ(b.face.size(), 1600u * 1200u);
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
