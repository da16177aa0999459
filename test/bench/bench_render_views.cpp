// SPDX-License-Identifier: GPL-3.0-or-later
// Rendering benchmark: every view of a scene rendered by the rasterizer
// looking at every face, and skipping the blocks of faces wholly outside the
// view's frustum (Visibility_options::cull_by_blocks, src/visibility/face_blocks.h).
//
//   bench_render_views --scene SCENE [--size WxH] [--zoom Z] [--repeat N] [--threads T]
//
// The two ways are run view by view, alternately first, in the same process,
// so that a noisy machine slows both alike; the buffers of the two must be the
// same bit for bit (the program exits 1 otherwise). Prints the seconds of
// each way (medians over the repeats of the per-pass sums), their ratio, and
// the time to build the blocks (with one tiny render). Views render at --size (default: each
// camera's own size). A benchmark that prints figures, not a test.

#include <sml/io/scene_io.h>
#include <sml/visibility.h>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool same(const sml::Face_id_buffer& a, const sml::Face_id_buffer& b)
{
  if (a.face != b.face || a.depth != b.depth || a.subpixel_faces.size() != b.subpixel_faces.size()) return false;
  for (std::size_t k = 0; k < a.subpixel_faces.size(); ++k) {
    const sml::Subpixel_face &p = a.subpixel_faces[k], &q = b.subpixel_faces[k];
    if (p.face != q.face || p.x != q.x || p.y != q.y || p.area != q.area) return false;
  }
  return true;
}

double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv)
{
  CLI::App app{"Renders every view of a scene with and without skipping blocks of faces outside the frustum"};
  std::string scene_dir, size;
  int repeat = 3;
  int threads = 0;
  double zoom = 1.0;
  app.add_option("--scene", scene_dir, "Scene folder")->required();
  app.add_option("--size", size, "Render size WxH (default: each camera's own)");
  app.add_option("--zoom", zoom, "Focal lengths times this")->check(CLI::Range(0.01, 1000.0));
  app.add_option("--repeat", repeat, "Passes over the views")->check(CLI::Range(1, 100));
  app.add_option("--threads", threads, "Threads (default: all)")->check(CLI::Range(0, 1024));
  CLI11_PARSE(app, argc, argv);
  try {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    int width = 0, height = 0;
    if (!size.empty() && std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2) {
      std::fprintf(stderr, "bench_render_views: --size: expected WxH, got %s\n", size.c_str());
      return 2;
    }
    const sml::Scene scene = sml::read_scene(scene_dir);
    const sml::Visibility_context ctx(scene.mesh);
    std::printf("scene %s: %zu faces, %zu views\n", scene_dir.c_str(), ctx.triangles().num_faces(),
                scene.views.size());
    sml::Visibility_options every, blocks;
    every.cull_by_blocks = false;
    blocks.cull_by_blocks = true;
    if (scene.views.empty()) return 0;
    const auto camera_of = [&](const sml::View& v) {
      sml::Camera c = width > 0 ? v.camera.scaled_to(width, height) : v.camera;
      if (zoom != 1.0) {  // fx, fy (or f) are the first parameters of every model but the simple ones' single f
        const int focal_params = (c.model == sml::Camera_model::simple_pinhole || c.model == sml::Camera_model::simple_radial ||
                                  c.model == sml::Camera_model::radial || c.model == sml::Camera_model::simple_radial_fisheye ||
                                  c.model == sml::Camera_model::radial_fisheye)
                                   ? 1
                                   : 2;
        for (int k = 0; k < focal_params; ++k) c.params[std::size_t(k)] *= zoom;
      }
      return c;
    };
    // The context builds the blocks at the 9th render that asks for them:
    // that one is timed apart, after renders that size the rasterizer's
    // working memory and pass the first 8.
    const sml::Camera tiny = scene.views.front().camera.scaled_to(16, 12);
    for (int k = 0; k < 8; ++k) ctx.render(tiny, scene.views.front().pose, blocks);
    auto t0 = std::chrono::steady_clock::now();
    ctx.render(tiny, scene.views.front().pose, blocks);
    const double build = seconds_since(t0);
    std::vector<double> every_s, blocks_s;
    for (int pass = 0; pass < repeat; ++pass) {
      double a = 0.0, b = 0.0;
      for (std::size_t i = 0; i < scene.views.size(); ++i) {
        const sml::View& v = scene.views[i];
        const sml::Camera camera = camera_of(v);
        sml::Face_id_buffer x, y;
        for (int k = 0; k < 2; ++k) {
          const bool blocks_first = (i + std::size_t(pass)) % 2 == 0;
          const bool use_blocks = (k == 0) == blocks_first;
          t0 = std::chrono::steady_clock::now();
          (use_blocks ? y : x) = ctx.render(camera, v.pose, use_blocks ? blocks : every);
          (use_blocks ? b : a) += seconds_since(t0);
        }
        if (!same(x, y)) {
          std::fprintf(stderr, "bench_render_views: view %s: the two ways gave different buffers\n", v.name.c_str());
          return 1;
        }
      }
      every_s.push_back(a);
      blocks_s.push_back(b);
      std::printf("pass %d: every face %.3f s, blocks skipped %.3f s\n", pass + 1, a, b);
    }
    const double a = median(every_s), b = median(blocks_s);
    if (zoom != 1.0) std::printf("focal lengths times %g\n", zoom);
    std::printf("median of %d passes: every face %.3f s, blocks skipped %.3f s, ratio %.3f; blocks built in %.3f s\n",
                repeat, a, b, b / a, build);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render_views: %s\n", e.what());
    return 1;
  }
}
