// SPDX-License-Identifier: GPL-3.0-or-later
// `mpirun -np P sml label`: the same files as one process, bit for bit; a killed process leaves none.
#include "sml_program_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace sml_mpi_label_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;

/// Runs a shell command, output (stdout and stderr) into `log`; returns its exit code.
int run_shell(const std::string& command, const fs::path& log, std::string& output)
{
  const std::string line = command + " > " + quoted(log) + " 2>&1";
  const int status = std::system(line.c_str());
  output = read_text(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// `mpirun -np P` in a test: more processes than cores, as root in CI containers.
std::string mpirun(int processes)
{
  return quoted(SML_MPIEXEC) + " --oversubscribe --allow-run-as-root -np " + std::to_string(processes) + " ";
}

/// The parts of report.json that must not depend on the process count:
/// energies, per-view coverage, faces, the tiling's structure and steps.
nlohmann::json process_free_report(const fs::path& report_file)
{
  const nlohmann::json r = nlohmann::json::parse(read_text(report_file));
  nlohmann::json out;
  out["result"] = r.at("result");
  // Seconds are the only per-run numbers of the result.
  std::function<void(nlohmann::json&)> drop_seconds = [&](nlohmann::json& j) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end();) {
        if (it.key() == "seconds" || it.key().find("_seconds") != std::string::npos) it = j.erase(it);
        else {
          drop_seconds(*it);
          ++it;
        }
      }
    } else if (j.is_array()) {
      for (auto& e : j) drop_seconds(e);
    }
  };
  drop_seconds(out);
  out["parameters"] = r.at("parameters");
  return out;
}

class Mpi_label : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_distributed_scratch" / ("mpi." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    std::string out;
    // Five views, so that with 2 and 4 processes every process has views and
    // some have more than others (views 0 and 4 on process 0 of 4).
    const int code = run_shell(quoted(sml_test::sml_program()) +
                                 " synth --preset street --faces 6000 --views 5 --width 160 --height 120 --out " +
                                 quoted(scene()),
                               *root / "synth.log", out);
    ASSERT_EQ(code, 0) << out;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }
  static fs::path scene() { return *root / "scene"; }

  /// `sml label` of the scene into `out`, alone (processes 0) or under mpirun -np P.
  static int label(int processes, const std::string& options, const fs::path& out, std::string& output)
  {
    return label_scene(scene(), processes, "--threads 2", options, out, output);
  }

  /// `sml GLOBALS label --scene SCENE --out OUT OPTIONS`, alone (processes 0) or under mpirun -np P.
  static int label_scene(const fs::path& scene, int processes, const std::string& globals, const std::string& options,
                         const fs::path& out, std::string& output)
  {
    const std::string program = processes == 0 ? quoted(sml_test::sml_program()) + " "
                                               : mpirun(processes) + quoted(sml_test::sml_program()) + " ";
    return run_shell(program + globals + " label --scene " + quoted(scene) + " --out " + quoted(out) + " " + options,
                     *root / (out.filename().string() + ".log"), output);
  }

  /// A synthesized street of about `faces` facets and `views` views of w x h pixels in `dir`.
  static void synth_street(const fs::path& dir, int faces, int views, int w, int h)
  {
    std::string output;
    ASSERT_EQ(run_shell(quoted(sml_test::sml_program()) + " synth --preset street --faces " + std::to_string(faces) +
                          " --views " + std::to_string(views) + " --width " + std::to_string(w) + " --height " +
                          std::to_string(h) + " --out " + quoted(dir),
                        *root / (dir.filename().string() + "_synth.log"), output),
              0)
      << output;
  }

  /// Runs the plain program and mpirun -np 1, 2, 4 with `options`; every
  /// output the same bytes, the report's results the same numbers.
  static void expect_same_for_every_process_count(const std::string& options, const std::string& name)
  {
    std::string output;
    const fs::path alone = *root / (name + "_alone");
    ASSERT_EQ(label(0, options, alone, output), 0) << output;
    const nlohmann::json alone_report = nlohmann::json::parse(read_text(alone / "report.json"));
    EXPECT_EQ(alone_report.at("processes").at("count"), 1);
    EXPECT_EQ(alone_report.at("processes").at("engine"), "serial");
    for (const int P : {1, 2, 4}) {
      const fs::path out = *root / (name + "_np" + std::to_string(P));
      ASSERT_EQ(label(P, options, out, output), 0) << "np " << P << ": " << output;
      for (const char* file : {"labels.txt", "labeled.ply", "labeled.obj"})
        EXPECT_TRUE(read_text(alone / file) == read_text(out / file)) << name << ", np " << P << ": " << file << " differs";
      EXPECT_EQ(process_free_report(alone / "report.json"), process_free_report(out / "report.json"))
        << name << ", np " << P;
      const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
      EXPECT_EQ(report.at("processes").at("count"), P);
      EXPECT_EQ(report.at("processes").at("engine"), "MPI");
      // Logs: process 0 only (one "wrote" line, not P).
      std::size_t wrote = 0;
      for (std::size_t at = output.find("[sml] wrote"); at != std::string::npos; at = output.find("[sml] wrote", at + 1))
        ++wrote;
      EXPECT_EQ(wrote, 1u) << output;
      EXPECT_TRUE(sml_test::temporary_files(out).empty());
    }
  }

  static fs::path* root;
};

fs::path* Mpi_label::root = nullptr;

TEST_F(Mpi_label, UntiledOutputsAreTheSingleProcessOnesForOneTwoAndFourProcesses)
{
  expect_same_for_every_process_count("--tile-size 0", "untiled");
}

TEST_F(Mpi_label, TiledOutputsAreTheSingleProcessOnesForOneTwoAndFourProcesses)
{
  // Tiles of one cell, halo 0 and 1: several tiles, seams and cores on every process count.
  expect_same_for_every_process_count("--tile-size 1 --halo 1", "tiled_halo1");
  expect_same_for_every_process_count("--tile-size 1 --halo 0 --prior none", "tiled_halo0");
}

TEST_F(Mpi_label, RobustPriorOutputsAreTheSingleProcessOnes)
{
  // The local histograms counted by range of faces and summed over the
  // processes, at every scale of the robust prior: the same prior, the same files.
  expect_same_for_every_process_count("--tile-size 0 --prior robust", "robust");
}

TEST_F(Mpi_label, TiledReportHasSeveralTiles)
{
  // Guards the test above: the tiled runs really have tiles to spread.
  std::string output;
  const fs::path out = *root / "tiles_check";
  ASSERT_EQ(label(2, "--tile-size 1 --halo 1", out, output), 0) << output;
  const nlohmann::json r = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_GE(r.at("result").at("tiling").at("tiles").get<int>(), 4) << r.at("result").at("tiling").dump();
  EXPECT_GE(r.at("result").at("tiling").at("seam_strips").get<int>(), 1);
}

TEST_F(Mpi_label, LargeMessagesTravelBitForBit)
{
  // Large messages: the data term's ranges of sums go in place
  // (broadcast_bytes: the sizes checked politely, then MPI_Bcast), and the
  // untiled solve's labels, above 1 MiB, from process 0 by the blocking path
  // of broadcast() (a polite barrier, then MPI_Bcast): labels.txt and the
  // posteriors in labeled.ply are the plain run's bytes for 2 and 3 processes.
  const fs::path large = *root / "large_scene";
  ASSERT_NO_FATAL_FAILURE(synth_street(large, 300000, 3, 160, 120));
  std::string output;
  const auto run = [&](int processes, const fs::path& out) {
    return label_scene(large, processes, "--threads 1", "--tile-size 0", out, output);
  };
  const fs::path alone = *root / "large_alone";
  ASSERT_EQ(run(0, alone), 0) << output;
  const nlohmann::json r = nlohmann::json::parse(read_text(alone / "report.json"));
  const std::size_t faces = r.at("inputs").at("faces").get<std::size_t>();
  const std::size_t classes = r.at("inputs").at("classes").size();
  // Guards the test: the labels (4 bytes a face) and the smallest range of 3
  // processes' sums are above broadcast()'s 1 MiB threshold.
  EXPECT_GT(faces * sizeof(std::int32_t), std::size_t(1) << 20) << faces << " faces";
  EXPECT_GT(faces / 3 * (classes * sizeof(double) + sizeof(float)), std::size_t(1) << 20) << faces << " faces";
  for (const int P : {2, 3}) {
    const fs::path out = *root / ("large_np" + std::to_string(P));
    ASSERT_EQ(run(P, out), 0) << "np " << P << ": " << output;
    for (const char* file : {"labels.txt", "labeled.ply"})
      EXPECT_TRUE(read_text(alone / file) == read_text(out / file)) << "np " << P << ": " << file << " differs";
  }
}

TEST_F(Mpi_label, TileSizeChosenFromTheMemoryBoundIsTheSameOnEveryProcessCount)
{
  // Without --tile-size, over the bound: process 0 chooses the size and tells
  // the others; the files are the plain run's for 2 and 3 processes.
  const fs::path scene20k = *root / "scene20k";
  ASSERT_NO_FATAL_FAILURE(synth_street(scene20k, 20000, 4, 240, 180));
  std::string output;
  const auto run = [&](int processes, const std::string& options, const fs::path& out) {
    return label_scene(scene20k, processes, "--threads 1", "--halo 0 " + options, out, output);
  };
  ASSERT_EQ(run(0, "--tile-size 0 --max-memory 1", *root / "bound_untiled"), 5) << output;
  const std::size_t at = output.find("needs about ");
  ASSERT_NE(at, std::string::npos) << output;
  const std::string bound =
    "--max-memory " + std::to_string(std::llround((std::stod(output.substr(at + 12)) - 0.3) * 1024)) + "K";
  const fs::path alone = *root / "bound_alone";
  ASSERT_EQ(run(0, bound, alone), 0) << output;
  const nlohmann::json r = nlohmann::json::parse(read_text(alone / "report.json"));
  ASSERT_EQ(r.at("parameters").at("tile_size"), "memory");
  const int size = r.at("result").at("tiling").at("tile_size").get<int>();
  ASSERT_GE(size, 1);
  for (const int P : {2, 3}) {
    const fs::path out = *root / ("bound_np" + std::to_string(P));
    ASSERT_EQ(run(P, bound, out), 0) << "np " << P << ": " << output;
    for (const char* file : {"labels.txt", "labeled.ply"})
      EXPECT_TRUE(read_text(alone / file) == read_text(out / file)) << "np " << P << ": " << file << " differs";
    EXPECT_EQ(process_free_report(alone / "report.json"), process_free_report(out / "report.json")) << "np " << P;
  }
}

TEST_F(Mpi_label, BadLikelihoodFileOfAnotherProcessIsReportedOnceWithExitThree)
{
  // View 1 belongs to process 1 of 2: its failure travels to process 0, which says it, once.
  const fs::path bad_scene = *root / "bad_scene";
  fs::remove_all(bad_scene);
  fs::copy(scene(), bad_scene, fs::copy_options::recursive);
  std::vector<fs::path> npy;
  for (const auto& e : fs::directory_iterator(bad_scene / "likelihoods")) npy.push_back(e.path());
  std::sort(npy.begin(), npy.end());
  ASSERT_GE(npy.size(), 2u);
  { std::ofstream(npy[1], std::ios::binary | std::ios::trunc) << "not a numpy file"; }
  std::string alone_output, output;
  const fs::path out_alone = *root / "bad_alone", out = *root / "bad_np2";
  const int alone = run_shell(quoted(sml_test::sml_program()) + " label --scene " + quoted(bad_scene) + " --out " +
                                quoted(out_alone),
                              *root / "bad_alone.log", alone_output);
  const int code = run_shell(mpirun(2) + quoted(sml_test::sml_program()) + " label --scene " + quoted(bad_scene) +
                               " --out " + quoted(out),
                             *root / "bad_np2.log", output);
  EXPECT_EQ(alone, 3) << alone_output;
  EXPECT_EQ(code, 3) << output;
  EXPECT_NE(output.find(npy[1].filename().string()), std::string::npos) << output;
  EXPECT_EQ(output.find("process 1 of 2"), std::string::npos) << "said by process 0 only: " << output;
  EXPECT_FALSE(fs::exists(out / "labels.txt"));
  EXPECT_FALSE(fs::exists(out / "report.json"));
}

TEST_F(Mpi_label, TiledRunOverTheMemoryBoundExitsFiveBeforeTheDataTerm)
{
  // Every process makes the same plan and the same estimate: all refuse it
  // (exit 5, the tiles named), and mpirun ends, with nothing written.
  std::string output;
  const fs::path out = *root / "over_bound";
  ASSERT_EQ(label(0, "--max-memory 1", out, output), 5) << output;
  const std::size_t at = output.find("needs about ");
  ASSERT_NE(at, std::string::npos) << output;
  // Just above the untiled estimate (printed to 3 digits), below the tiled one (2 MiB more for 6000 faces).
  const std::string bound = " --max-memory " + std::to_string(std::llround((std::stod(output.substr(at + 12)) + 0.2) * 1024)) + "K";
  for (const int P : {1, 2}) {
    EXPECT_EQ(label(P, "--tile-size 1 --halo 1000" + bound, out, output), 5) << "np " << P << ": " << output;
    EXPECT_NE(output.find("largest region"), std::string::npos) << output;
    EXPECT_EQ(output.find("data term, views"), std::string::npos) << "refused before the data term: " << output;
    EXPECT_FALSE(fs::exists(out / "labels.txt")) << "np " << P;
    EXPECT_FALSE(fs::exists(out / "report.json")) << "np " << P;
  }
  EXPECT_EQ(label(2, "--tile-size 1 --halo 0" + bound, out, output), 0) << "halo 0 fits: " << output;
  EXPECT_NE(output.find("data term, views"), std::string::npos) << "the check above reads the log: " << output;
}

TEST_F(Mpi_label, OtherCommandsRefuseSeveralProcesses)
{
  std::string output;
  const int code = run_shell(mpirun(2) + quoted(sml_test::sml_program()) +
                               " synth --preset street --faces 2000 --views 1 --out " + quoted(*root / "synth_np2"),
                             *root / "synth_np2.log", output);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("does not run on several processes"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(*root / "synth_np2" / "mesh.ply"));
}

TEST_F(Mpi_label, KilledProcessGivesNonZeroExitAndNoOutputs)
{
  // A larger scene, so that the run lasts long enough for the kill to land partway.
  const fs::path big = *root / "big_scene";
  std::string output;
  ASSERT_EQ(run_shell(quoted(sml_test::sml_program()) +
                        " synth --preset street --faces 150000 --views 4 --width 800 --height 600 --out " + quoted(big),
                      *root / "big_synth.log", output),
            0)
    << output;
  // The wrapper starts the program; on process 1 it kills it with SIGKILL
  // after 1 s, and says so if the program had already ended (then the test
  // cannot show anything and fails).
  const fs::path wrapper = *root / "kill_rank.sh";
  {
    std::ofstream w(wrapper);
    w << "#!/bin/sh\n"
         "if [ \"$OMPI_COMM_WORLD_RANK\" != 1 ]; then exec \"$@\"; fi\n"
         "\"$@\" & pid=$!\n"
         "sleep 1\n"
         "if ! kill -KILL $pid 2>/dev/null; then echo 'kill_rank.sh: too late, the program had ended'; exit 0; fi\n"
         "wait $pid\n";
  }
  fs::permissions(wrapper, fs::perms::owner_all);
  const fs::path out = *root / "killed";
  const int code = run_shell(mpirun(2) + quoted(wrapper) + " " + quoted(sml_test::sml_program()) +
                               " --threads 1 label --tile-size 1 --scene " + quoted(big) + " --out " + quoted(out),
                             *root / "killed.log", output);
  EXPECT_EQ(output.find("too late"), std::string::npos) << output;
  EXPECT_NE(code, 0) << output;
  // mpirun names the process that ended: the wrapper, which returns the killed program's status 128 + 9.
  EXPECT_TRUE(output.find("Exit code:    137") != std::string::npos || output.find("signal 9") != std::string::npos)
    << output;
  for (const char* file : {"labels.txt", "labeled.ply", "labeled.obj", "report.json"})
    EXPECT_FALSE(fs::exists(out / file)) << file;
  if (fs::exists(out)) EXPECT_TRUE(sml_test::temporary_files(out).empty());
}

} // namespace

} // namespace sml_mpi_label_test
