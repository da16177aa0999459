// SPDX-License-Identifier: GPL-3.0-or-later
// sml label's memory estimate (--max-memory, exit 5) against measured peaks
// (issue 16, item 7). The estimate used the camera's size for the face-ID and
// depth buffers, but the data term renders each view at its likelihood map's
// size: a 100000x75000 camera with 320x240 maps was refused ("needs 1.43e+05
// MiB") though it runs in 64 MB. Here, over a range of camera and map sizes and
// mesh sizes, each point runs `sml label` twice in a fresh process: once with
// --max-memory 1 (refused, exit 5: the message gives the estimate) and once
// without a bound, whose peak resident size (wait4's ru_maxrss of that child
// alone) is the measured peak. The estimate must be at least the measured
// peak (the program's own baseline is part of both: the estimate counts 64 MiB
// for it) and at most 3 times it plus 64 MiB. A tiled point (every region the
// whole scene, two in flight) checks the estimate made once the tiles are known.
#include "robustness/robustness_util.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;  // POSIX: declared by no header (posix_spawn takes it)

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_memory_estimate_test {

namespace {

using namespace sml_test;

constexpr double mib = 1024.0 * 1024.0;
constexpr double baseline_mib = 64.0;  // what the estimate counts for the program itself

struct Child_run
{
  int exit_code = -1;
  double peak_mib = 0.0;  ///< ru_maxrss of the child
  std::string err;
};

/// Runs the sml program with `args` in a fresh process (no shell in between,
/// so the rusage is sml's own), stderr to a file.
Child_run run_child(const std::vector<std::string>& args, const fs::path& err_file)
{
  std::vector<std::string> all = {sml_program().string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  Child_run r;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    r.err = std::string("posix_spawn failed: ") + std::strerror(spawned);
    return r;
  }
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) != pid) {
    r.err = "wait4 failed";
    return r;
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_mib = double(usage.ru_maxrss) * 1024.0 / mib;  // kilobytes on Linux
  r.err = read_file(err_file);
  return r;
}

/// Multiplies the size and the intrinsics (focal lengths, principal point) of
/// every camera of sparse/cameras.txt by `k`; the likelihood maps keep their
/// size, now a uniform down-scaling of the camera.
void scale_cameras(const fs::path& scene, double k)
{
  const fs::path path = scene / "sparse" / "cameras.txt";
  std::istringstream in(read_file(path));
  std::ostringstream out;
  out.precision(17);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') {
      out << line << "\n";
      continue;
    }
    std::istringstream l(line);
    std::string id, model;
    double w = 0, h = 0;
    l >> id >> model >> w >> h;
    std::vector<double> params;
    for (double p; l >> p;) params.push_back(p);
    // PINHOLE fx fy cx cy, SIMPLE_PINHOLE / SIMPLE_RADIAL / RADIAL f cx cy [k...], OPENCV fx fy cx cy k1 k2 p1 p2.
    const std::size_t scaled = model == "PINHOLE" || model == "OPENCV" ? 4 : 3;
    ASSERT_GE(params.size(), scaled) << line;
    out << id << " " << model << " " << std::llround(w * k) << " " << std::llround(h * k);
    for (std::size_t i = 0; i < params.size(); ++i) out << " " << (i < scaled ? params[i] * k : params[i]);
    out << "\n";
  }
  write_file(path, out.str());
}

double estimate_mib(const std::string& message)
{
  static const std::regex needs("needs about ([0-9.e+]+) MiB");
  std::smatch m;
  if (!std::regex_search(message, m, needs)) return -1.0;
  return std::stod(m[1].str());
}

struct Point
{
  int faces, map_width, map_height;
  double camera_factor;  ///< camera size / map size
  const char* dtype;
  /// Extra `sml label` options: a tiled run, whose estimate is the one made
  /// once its tiles are known (refused under a bound just above the untiled one).
  std::vector<std::string> tiling = {};
};

TEST(Memory_estimate, WithinMeasuredPeakAndThreeTimesItOverCameraAndMapSizes)
{
  const fs::path root = scratch_root() / "memory_estimate";
  fs::remove_all(root);
  fs::create_directories(root);
  const Point points[] = {
    {5000, 320, 240, 1.0, "uint8"},
    {5000, 320, 240, 312.5, "uint8"},      // a 100000x75000 camera, 320x240 maps (the refused case)
    {5000, 1280, 960, 1.0, "float32"},
    {5000, 1280, 960, 10.0, "float32"},    // a 12800x9600 camera
    {5000, 400, 300, 40.0, "float16"},     // a 16000x12000 camera
    {40000, 320, 240, 100.0, "uint8"},     // a 32000x24000 camera, a larger mesh
    {250000, 640, 480, 1.0, "uint8"},      // the bytes per face weigh more than the program
    // Tiled, with every region the whole scene: two of them in flight.
    {250000, 640, 480, 1.0, "uint8", {"--tile-size", "3", "--halo", "1000"}},
  };
  int k = 0;
  for (const Point& p : points) {
    const fs::path scene = root / ("scene_" + std::to_string(k++));
    const std::string what = std::to_string(p.faces) + " faces, maps " + std::to_string(p.map_width) + "x" +
                             std::to_string(p.map_height) + " " + p.dtype + ", camera x" +
                             std::to_string(p.camera_factor) + (p.tiling.empty() ? "" : ", tiled");
    const Child_run synth = run_child({"--quiet", "synth", "--preset", "street", "--faces", std::to_string(p.faces),
                                       "--views", "2", "--width", std::to_string(p.map_width), "--height",
                                       std::to_string(p.map_height), "--dtype", p.dtype, "--out", scene.string()},
                                      root / "synth.err");
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
    if (p.camera_factor != 1.0) scale_cameras(scene, p.camera_factor);
    fs::remove_all(scene / "gt");  // sml label does not read them; keep the scene to what it reads

    std::vector<std::string> label = {"--quiet", "--threads", "2", "label", "--scene", scene.string(),
                                      "--out", (scene / "out").string()};
    label.insert(label.end(), p.tiling.begin(), p.tiling.end());
    std::vector<std::string> refused = label;
    refused.insert(refused.end(), {"--max-memory", "1"});
    const Child_run bound = run_child(refused, root / "bound.err");
    ASSERT_EQ(bound.exit_code, 5) << what << ": " << bound.err;
    double estimate = estimate_mib(bound.err);
    ASSERT_GT(estimate, 0.0) << what << ": " << bound.err;
    if (!p.tiling.empty()) {
      std::vector<std::string> tiled = label;
      tiled.insert(tiled.end(), {"--max-memory", std::to_string(int(std::ceil(estimate)) + 1) + "M"});
      const Child_run second = run_child(tiled, root / "bound.err");
      ASSERT_EQ(second.exit_code, 5) << what << ", tiled: " << second.err;
      ASSERT_NE(second.err.find("largest region"), std::string::npos) << second.err;
      ASSERT_GT(estimate_mib(second.err), estimate) << second.err;
      estimate = estimate_mib(second.err);
    }

    const Child_run run = run_child(label, root / "run.err");
    ASSERT_EQ(run.exit_code, 0) << what << ": " << run.err;
    std::printf("[ memory ] %-52s estimate %8.1f MiB, measured peak %7.1f MiB\n", what.c_str(), estimate,
                run.peak_mib);
    EXPECT_GE(estimate, run.peak_mib) << what;
    EXPECT_LE(estimate, 3.0 * run.peak_mib + baseline_mib) << what;
    fs::remove_all(scene);
  }
  fs::remove_all(root);
}

TEST(Memory_estimate, TileJobWithinItsMeasuredPeak)
{
  // `sml tiles run --tile K` solves nothing: its estimate leaves out the
  // solve's share; it must still cover the job's peak (every job, here).
  const fs::path root = scratch_root() / "memory_estimate_jobs";
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path scene = root / "scene", work = root / "work";
  const Child_run synth = run_child({"--quiet", "synth", "--preset", "street", "--faces", "250000", "--views", "6",
                                     "--width", "640", "--height", "480", "--out", scene.string()},
                                    root / "synth.err");
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const std::vector<std::string> plan = {"--quiet", "--threads", "2", "tiles", "plan", "--work", work.string(),
                                         "--scene", scene.string(), "--out", (root / "out").string(),
                                         "--tile-size", "2"};
  std::vector<std::string> refused = plan;
  refused.insert(refused.end(), {"--max-memory", "1"});
  const Child_run bound = run_child(refused, root / "bound.err");
  ASSERT_EQ(bound.exit_code, 5) << bound.err;
  const double estimate = estimate_mib(bound.err);  // the plan's and every job's: the same scene, no solve
  ASSERT_GT(estimate, 0.0) << bound.err;
  ASSERT_EQ(run_child(plan, root / "plan.err").exit_code, 0) << read_file(root / "plan.err");
  std::size_t tiles = 0;
  {
    const std::string plan_json = read_file(work / "tiles.json");
    for (std::size_t at = plan_json.find("\"result\""); at != std::string::npos; at = plan_json.find("\"result\"", at + 1))
      ++tiles;
  }
  ASSERT_GE(tiles, 2u);
  double largest = 0.0;
  for (std::size_t k = 0; k < tiles; ++k) {
    const Child_run run = run_child({"--quiet", "--threads", "2", "tiles", "run", "--work", work.string(), "--tile",
                                     std::to_string(k)},
                                    root / "run.err");
    ASSERT_EQ(run.exit_code, 0) << "tile " << k << ": " << run.err;
    largest = std::max(largest, run.peak_mib);
    EXPECT_GE(estimate, run.peak_mib) << "tile " << k;
  }
  std::printf("[ memory ] tiles run, 250000 faces, %zu tiles: estimate %8.1f MiB, largest peak %7.1f MiB\n", tiles,
              estimate, largest);
  EXPECT_LE(estimate, 3.0 * largest + baseline_mib);
  fs::remove_all(root);
}

} // namespace

} // namespace sml_memory_estimate_test
