// SPDX-License-Identifier: GPL-3.0-or-later
// The file-based tiled mode (internal/tile_jobs.h, `sml tiles`): the view test
// is conservative, a tile's data term is the whole one's bit for bit, and
// plan + every tile's job + merge write what `sml label` writes; missing,
// stale and broken results are refused with the tile to rerun.
#include "sml_program_runner.h"

#include <sml/data_term.h>
#include <sml/internal/tile_jobs.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/synth/synthesize.h>
#include <sml/visibility.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <algorithm>
#include <fstream>
#include <set>

namespace tile_jobs_test {

namespace fs = std::filesystem;

class Tile_jobs : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    root = new fs::path(fs::temp_directory_path() / ("sml_tile_jobs_" + std::to_string(::getpid())));
    fs::remove_all(*root);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.faces = 8000;
    o.views = 6;
    o.width = 320;
    o.height = 240;
    o.seed = 3;
    sml::synth::synthesize_scene(o, *root / "scene");
  }
  static void TearDownTestSuite()
  {
    fs::remove_all(*root);
    delete root;
  }
  static fs::path* root;
};
fs::path* Tile_jobs::root = nullptr;

/// The tile layout of a scene as `sml label --tile-size N` makes it.
struct Scene_tiles
{
  sml::Scene scene;
  sml::Triangle_arrays triangles;
  sml::Face_geometry geometry;
  sml::Labeling_options options;
  sml::internal::Tile_job_layout layout;

  Scene_tiles(const fs::path& dir, int tile_size)
  {
    scene = sml::read_scene(dir);
    triangles = sml::make_triangle_arrays(scene.mesh);
    geometry = sml::compute_face_geometry(scene.mesh, triangles);
    options.tiling.tile_size = tile_size;
    sml::Labeling_report report;
    report.up = sml::labeling_up(options.up, &scene.views);
    layout = sml::internal::tile_job_layout(triangles, geometry, scene.views, options, report);
  }
};

TEST_F(Tile_jobs, ViewTestIsConservativeAndSkips)
{
  const Scene_tiles s(*root / "scene", 1);
  ASSERT_GE(s.layout.num_tiles(), 8u);
  const sml::Visibility_context visibility(s.triangles);
  sml::Visibility_options vo;
  vo.record_subpixel_faces = true;
  std::size_t skipped = 0;
  for (std::size_t v = 0; v < s.scene.views.size(); ++v) {
    for (std::size_t t = 0; t < s.layout.num_tiles(); ++t) skipped += s.layout.view_sees(v, t) ? 0 : 1;
    // At the camera's resolution and at a quarter of it: every face a pixel or
    // a sub-pixel record shows is in a tile the view may see.
    for (const int divisor : {1, 4}) {
      const sml::Camera& full = s.scene.views[v].camera;
      const sml::Camera cam = divisor == 1 ? full : full.scaled_to(full.width / divisor, full.height / divisor);
      const sml::Face_id_buffer buffer = visibility.render(cam, s.scene.views[v].pose, vo);
      std::set<std::int64_t> seen(buffer.face.begin(), buffer.face.end());
      for (const auto& r : buffer.subpixel_faces) seen.insert(r.face);
      for (const std::int64_t f : seen) {
        if (f < 0 || std::size_t(f) >= s.triangles.num_faces()) continue;  // background
        EXPECT_TRUE(s.layout.view_sees(v, s.layout.plan.node_tile[f]))
          << "view " << v << " (1/" << divisor << ") shows face " << f << " of tile " << s.layout.plan.node_tile[f]
          << ", which the test says it cannot see";
      }
    }
  }
  // The test is not "every view sees every tile": the street's views skip some.
  EXPECT_GT(skipped, 0u);
  // A box behind a camera, and one far to its side, are not seen.
  const sml::View& view = s.scene.views.front();
  const Eigen::Vector3d centre = view.pose.center();
  const Eigen::Vector3d back = view.pose.R.transpose() * Eigen::Vector3d(0, 0, -10);  // 10 units behind
  EXPECT_FALSE(sml::box_may_be_visible(view.camera, view.pose,
                                       Eigen::AlignedBox3d(centre + back - Eigen::Vector3d::Ones(),
                                                           centre + back + Eigen::Vector3d::Ones())));
  const Eigen::Vector3d side = view.pose.R.transpose() * Eigen::Vector3d(1000, 0, 1);
  EXPECT_FALSE(sml::box_may_be_visible(view.camera, view.pose,
                                       Eigen::AlignedBox3d(centre + side - Eigen::Vector3d::Ones(),
                                                           centre + side + Eigen::Vector3d::Ones())));
  const Eigen::Vector3d ahead = view.pose.R.transpose() * Eigen::Vector3d(0, 0, 10);
  EXPECT_TRUE(sml::box_may_be_visible(view.camera, view.pose,
                                      Eigen::AlignedBox3d(centre + ahead - Eigen::Vector3d::Ones(),
                                                          centre + ahead + Eigen::Vector3d::Ones())));
}

TEST_F(Tile_jobs, ViewPartsAddUpToTheWholeDataTermBitForBit)
{
  const Scene_tiles s(*root / "scene", 1);
  sml::Data_term_options data;
  data.count_views = true;
  const sml::Class_evidence whole = sml::class_evidence_of_triangles(s.triangles, s.scene.views, s.scene.classes, data);
  const std::size_t C = std::size_t(whole.num_classes), F = s.triangles.num_faces(), V = s.scene.views.size();
  // The plan gives every view to one job, a job of a tile the view may see; the jobs share them evenly.
  std::vector<std::size_t> given(s.layout.num_tiles(), 0);
  for (std::size_t v = 0; v < V; ++v) {
    ASSERT_LT(s.layout.job_of_view[v], s.layout.num_tiles());
    EXPECT_TRUE(s.layout.view_sees(v, s.layout.job_of_view[v])) << "view " << v;
    ++given[s.layout.job_of_view[v]];
  }
  EXPECT_LE(*std::max_element(given.begin(), given.end()), 1u) << "6 views, at least 8 tiles: one view per job";
  // Every job's parts (its views only), then added in view order.
  std::vector<sml::View_evidence> parts(V);
  for (std::size_t t = 0; t < s.layout.num_tiles(); ++t) {
    sml::Data_term_options part = data;
    part.views_read.assign(V, 0);
    for (std::size_t v = 0; v < V; ++v) part.views_read[v] = s.layout.job_of_view[v] == t ? 1 : 0;
    part.view_sink = [&](sml::View_evidence&& e) {
      if (part.views_read[e.view]) parts[e.view] = std::move(e);
    };
    const sml::Class_evidence ev = sml::class_evidence_of_triangles(s.triangles, s.scene.views, s.scene.classes, part);
    EXPECT_TRUE(ev.mass.empty()) << "a sink takes the parts: nothing is added";
  }
  sml::Class_evidence sum;
  sum.num_classes = int(C);
  sum.mass.assign(F * C, 0.0);
  sum.seen_area.assign(F, 0.f);
  sum.view_count.assign(F, 0);
  sum.views.resize(V);
  for (const sml::View_evidence& p : parts) sml::add_view_evidence(sum, p);
  ASSERT_EQ(0, std::memcmp(sum.mass.data(), whole.mass.data(), F * C * sizeof(double)));
  ASSERT_EQ(0, std::memcmp(sum.seen_area.data(), whole.seen_area.data(), F * sizeof(float)));
  EXPECT_EQ(sum.view_count, whole.view_count);
  for (std::size_t v = 0; v < V; ++v) {
    EXPECT_EQ(sum.views[v].visible_faces, whole.views[v].visible_faces) << "view " << v;
    EXPECT_EQ(sum.views[v].covered_pixels, whole.views[v].covered_pixels) << "view " << v;
  }
  EXPECT_GT(F - whole.num_unseen(), F / 10);
  // A part that does not fit is refused.
  sml::View_evidence bad = parts.front();
  bad.faces.push_back(std::uint32_t(F));
  bad.area.push_back(1.f);
  bad.mass.resize(bad.mass.size() + C, 1.0);
  EXPECT_THROW(sml::add_view_evidence(sum, bad), std::invalid_argument);
}

/// The bytes of a file.
std::string bytes_of(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// report.json's result and parameters without the seconds.
nlohmann::json comparable(const fs::path& report)
{
  std::ifstream in(report);
  nlohmann::json j = nlohmann::json::parse(in);
  nlohmann::json out = {{"result", j["result"]}, {"parameters", j["parameters"]}};
  nlohmann::json flat = out.flatten();
  for (auto it = flat.begin(); it != flat.end();)
    it = it.key().find("seconds") != std::string::npos ? flat.erase(it) : std::next(it);
  return flat.unflatten();
}

/// The tiles of a plan in `work`.
std::size_t plan_tiles(const fs::path& work)
{
  std::ifstream in(work / "plan.json");
  return nlohmann::json::parse(in)["tiles"].get<std::size_t>();
}

TEST_F(Tile_jobs, PlanRunMergeWritesWhatLabelWrites)
{
  ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built";
  const fs::path dir = *root / "same";
  fs::create_directories(dir / "elsewhere");
  for (const std::string options : {std::string("--tile-size 1 --face-visibility"), std::string("--tile-size 0"),
                                    std::string("--tile-size 2 --halo 0 --prior gravity")}) {
    SCOPED_TRACE(options);
    fs::remove_all(dir / "label");
    fs::remove_all(dir / "merged");
    fs::remove_all(dir / "work");
    const fs::path scene = *root / "scene";
    const sml_test::Run_result label = sml_test::run_sml(
      "--quiet label --scene " + sml_test::quoted(scene) + " --out " + sml_test::quoted(dir / "label") + " " + options,
      dir);
    ASSERT_EQ(label.exit_code, 0) << label.output;
    // Planned with relative paths from `dir`; the jobs start in another folder, with 1 or 2 threads.
    const sml_test::Run_result plan = sml_test::run_sml(
      "tiles plan --work work --scene " + sml_test::quoted(scene) + " --out merged " + options, dir, dir);
    ASSERT_EQ(plan.exit_code, 0) << plan.output;
    ASSERT_NE(plan.output.find("sml tiles run"), std::string::npos) << plan.output;
    ASSERT_TRUE(fs::exists(dir / "work" / "plan.json")) << plan.output;
    const std::size_t tiles = plan_tiles(dir / "work");
    if (options.find("--tile-size 0") != std::string::npos) EXPECT_EQ(tiles, 1u);
    else EXPECT_GE(tiles, 4u);
    for (std::size_t k = 0; k < tiles; ++k) {
      const sml_test::Run_result run = sml_test::run_sml(
        "--quiet --threads " + std::to_string(1 + k % 2) + " tiles run --work " + sml_test::quoted(dir / "work") +
          " --tile " + std::to_string(k),
        dir / "elsewhere");
      ASSERT_EQ(run.exit_code, 0) << run.output;
    }
    EXPECT_FALSE(fs::exists(dir / "merged" / "labels.txt")) << "a tile job wrote the outputs";
    const sml_test::Run_result merge =
      sml_test::run_sml("--quiet tiles merge --work " + sml_test::quoted(dir / "work"), dir / "elsewhere");
    ASSERT_EQ(merge.exit_code, 0) << merge.output;
    for (const char* file : {"labels.txt", "labeled.ply", "labeled.obj"})
      EXPECT_TRUE(bytes_of(dir / "label" / file) == bytes_of(dir / "merged" / file)) << file << " differs";
    EXPECT_EQ(comparable(dir / "label" / "report.json"), comparable(dir / "merged" / "report.json"));
    EXPECT_TRUE(sml_test::temporary_files(dir / "work").empty());
  }
}

TEST_F(Tile_jobs, StepsThatSolveNothingAreBoundWithoutTheSolve)
{
  // `tiles plan` and `tiles run` hold no solve: under a bound between their
  // estimate and the labeling's, they run and the merge, which solves, exits 5.
  const fs::path dir = *root / "bound";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene = " --scene " + sml_test::quoted(*root / "scene") + " --out " + sml_test::quoted(dir / "out");
  const auto estimate = [](const sml_test::Run_result& r) {
    const std::size_t at = r.output.find("needs about ");
    return at == std::string::npos ? -1.0 : std::stod(r.output.substr(at + 12));
  };
  const sml_test::Run_result label = sml_test::run_sml("--threads 2 label --max-memory 1 --tile-size 1" + scene, dir);
  ASSERT_EQ(label.exit_code, 5) << label.output;
  const fs::path work = dir / "work";
  const std::string plan = "--threads 2 tiles plan --work " + sml_test::quoted(work) + " --tile-size 1" + scene;
  const sml_test::Run_result job = sml_test::run_sml(plan + " --max-memory 1", dir);
  ASSERT_EQ(job.exit_code, 5) << job.output;
  const double label_mib = estimate(label), job_mib = estimate(job);
  ASSERT_GT(job_mib, 0.0) << job.output;
  ASSERT_LT(job_mib + 2.0, label_mib) << job.output << label.output;
  const std::string bound = " --max-memory " + std::to_string(int((job_mib + label_mib) / 2)) + "M";
  ASSERT_EQ(sml_test::run_sml(plan + bound, dir).exit_code, 0);
  const std::size_t tiles = plan_tiles(work);
  for (std::size_t k = 0; k < tiles; ++k) {
    const sml_test::Run_result run = sml_test::run_sml(
      "--quiet --threads 2 tiles run --work " + sml_test::quoted(work) + " --tile " + std::to_string(k), dir);
    ASSERT_EQ(run.exit_code, 0) << "tile " << k << ": " << run.output;
  }
  const sml_test::Run_result merge = sml_test::run_sml("--threads 2 tiles merge --work " + sml_test::quoted(work), dir);
  EXPECT_EQ(merge.exit_code, 5) << merge.output;
  EXPECT_NE(merge.output.find("more than --max-memory"), std::string::npos) << merge.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "labels.txt"));
}

TEST_F(Tile_jobs, MissingStaleAndBrokenResultsAreRefusedWithTheTileToRerun)
{
  const fs::path dir = *root / "refused";
  fs::create_directories(dir);
  const fs::path work = dir / "work", out = dir / "out";
  const std::string plan_args = "--quiet tiles plan --work " + sml_test::quoted(work) + " --scene " +
                                sml_test::quoted(*root / "scene") + " --out " + sml_test::quoted(out);
  ASSERT_EQ(sml_test::run_sml(plan_args + " --tile-size 1", dir).exit_code, 0);
  const std::size_t tiles = plan_tiles(work);
  ASSERT_GE(tiles, 4u);
  const auto run_tile = [&](std::size_t k) {
    return sml_test::run_sml("--quiet tiles run --work " + sml_test::quoted(work) + " --tile " + std::to_string(k), dir);
  };
  const auto merge = [&]() { return sml_test::run_sml("--quiet tiles merge --work " + sml_test::quoted(work), dir); };
  for (std::size_t k = 0; k < tiles; ++k)
    if (k != 1 && k != 3) ASSERT_EQ(run_tile(k).exit_code, 0);

  // Missing: both named, with the command that reruns one; no output.
  sml_test::Run_result r = merge();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no result for tiles 1, 3 of the plan's " + std::to_string(tiles)), std::string::npos)
    << r.output;
  EXPECT_NE(r.output.find("sml tiles run --work " + work.string() + " --tile 1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "labels.txt"));
  // A tile that is not the plan's: a usage error.
  r = run_tile(tiles);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--tile: expected a tile of the plan, 0 to " + std::to_string(tiles - 1)), std::string::npos)
    << r.output;
  // Rerun alone, then the merge goes through.
  ASSERT_EQ(run_tile(1).exit_code, 0);
  ASSERT_EQ(run_tile(3).exit_code, 0);
  r = merge();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "labels.txt"));

  // Cut short (the largest result, in the middle of a view's part): the file is named, with the tile to rerun.
  std::size_t largest = 0;
  for (std::size_t k = 1; k < tiles; ++k)
    if (fs::file_size(work / "tiles" / (std::to_string(k) + ".tile")) >
        fs::file_size(work / "tiles" / (std::to_string(largest) + ".tile")))
      largest = k;
  const fs::path result = work / "tiles" / (std::to_string(largest) + ".tile");
  const std::string good = bytes_of(result);
  ASSERT_GT(good.size(), 10000u) << "the largest job holds a view";
  std::ofstream(result, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 2 + 3);
  r = merge();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(result.string() + ": truncated"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sml tiles run --work " + work.string() + " --tile " + std::to_string(largest)),
            std::string::npos)
    << r.output;
  // A byte too many: refused too.
  std::ofstream(result, std::ios::binary | std::ios::trunc) << good << 'x';
  r = merge();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(result.string() + ": "), std::string::npos) << r.output;
  std::ofstream(result, std::ios::binary | std::ios::trunc) << good;
  ASSERT_EQ(merge().exit_code, 0);

  // A plan made again removes the earlier plan's results (they may be of other inputs under the same options).
  const std::string earlier = bytes_of(work / "tiles" / "0.tile");
  ASSERT_EQ(sml_test::run_sml(plan_args + " --tile-size 1 --mu3 0.5", dir).exit_code, 0);
  EXPECT_FALSE(fs::exists(work / "tiles" / "0.tile"));
  r = merge();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no result for tiles 0, 1, 2"), std::string::npos) << r.output;
  // Stale: a straggler of the earlier plan that writes after the new plan is refused.
  for (std::size_t k = 0; k < tiles; ++k) ASSERT_EQ(run_tile(k).exit_code, 0);
  std::ofstream(work / "tiles" / "0.tile", std::ios::binary | std::ios::trunc) << earlier;
  r = merge();
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("0.tile: made for another plan"), std::string::npos) << r.output;

  // A plan's label options are checked when it is made: exit 2, no plan.
  r = sml_test::run_sml("--quiet tiles plan --work " + sml_test::quoted(dir / "bad") + " --scene " +
                          sml_test::quoted(*root / "scene") + " --out x --mu1 -1",
                        dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "plan.json"));
  // Global switches go before the command.
  r = sml_test::run_sml("tiles plan --work " + sml_test::quoted(dir / "bad") + " --scene " +
                          sml_test::quoted(*root / "scene") + " --out x --threads 2",
                        dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("a switch of the program"), std::string::npos) << r.output;
}

TEST_F(Tile_jobs, AFailingTileSaysItsIdAndLeavesNothing)
{
  // A copy of the scene whose view 0 has a broken likelihood file: the job
  // that reads view 0 fails (exit 3, the tile and how to rerun it, no result);
  // the others succeed.
  const fs::path dir = *root / "failing";
  fs::create_directories(dir);
  fs::copy(*root / "scene", dir / "scene", fs::copy_options::recursive);
  const sml::Scene scene = sml::read_scene(dir / "scene");
  std::ofstream(scene.views.front().likelihood_path, std::ios::binary | std::ios::trunc) << "not a npy file";
  const fs::path work = dir / "work";
  ASSERT_EQ(sml_test::run_sml("--quiet tiles plan --work " + sml_test::quoted(work) + " --scene " +
                                sml_test::quoted(dir / "scene") + " --out " + sml_test::quoted(dir / "out") +
                                " --tile-size 1",
                              dir)
              .exit_code,
            0);
  const std::size_t tiles = plan_tiles(work);
  std::size_t failed = 0, succeeded = 0;
  for (std::size_t k = 0; k < tiles; ++k) {
    const sml_test::Run_result r =
      sml_test::run_sml("--quiet tiles run --work " + sml_test::quoted(work) + " --tile " + std::to_string(k), dir);
    if (r.exit_code == 0) {
      ++succeeded;
      continue;
    }
    ++failed;
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("sml: tile " + std::to_string(k) + " failed"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(scene.views.front().likelihood_path.filename().string()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(work / "tiles" / (std::to_string(k) + ".tile")));
  }
  EXPECT_EQ(failed, 1u) << "view 0 is read by one job";
  EXPECT_GT(succeeded, 0u);
  EXPECT_TRUE(sml_test::temporary_files(work).empty());
}

} // namespace tile_jobs_test
