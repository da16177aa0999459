// SPDX-License-Identifier: GPL-3.0-or-later
// Signals during the output phase of `sml label` (tests Signal_output.*): SIGINT,
// SIGTERM and SIGKILL sent at many points after the run's staging set appears.
// After each: the exit code (130, 143, killed, or 0 when the run ended first),
// every output name in --out resolves to the files of exactly one run (A or B,
// whose options differ so that every output differs), that run's set is
// complete, and a handled signal leaves no staging set or temporary file.
#include "robustness/robustness_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_signal_output_test {

namespace {

using namespace sml_test;
using Clock = std::chrono::steady_clock;

/// A scene whose output phase takes a measurable time (about 0.06 s unloaded): 150k faces.
const fs::path& big_scene()
{
  static const fs::path scene = [] {
    const fs::path dir = scratch_root() / "signal_scene";
    fs::remove_all(dir);
    fs::create_directories(scratch_root());
    const Run_result r = run_sml("--quiet synth --preset street --faces 150000 --views 2 --width 160 --height 120 "
                                 "--dtype uint8 --out " + quote(dir),
                                 scratch_root() / "signal_synth.err");
    if (r.exit_code != 0) throw std::runtime_error("sml synth failed: " + r.err);
    return dir;
  }();
  return scene;
}

/// Run A writes overlays (overlays/), run B does not and culls back faces: labels,
/// meshes and reports differ, and B's set lacks a name that A's has.
std::vector<std::string> run_arguments(char run, const fs::path& out)
{
  std::vector<std::string> args{sml_program().string(), "--threads", "2", "label", "--method", "argmax",
                                "--scene", big_scene().string(), "--out", out.string()};
  if (run == 'A') args.push_back("--overlays");
  else args.push_back("--cull-back-faces");
  return args;
}

pid_t start(const std::vector<std::string>& args, const fs::path& stderr_file)
{
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(err, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The bytes of a run's outputs, name -> content (overlays/NAME for the overlays);
/// report.json as its "parameters" and "inputs", which tell the runs apart (the
/// seconds differ from run to run).
using Output_set = std::map<std::string, std::string>;

std::string report_identity(const std::string& json_text)
{
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  if (j.is_discarded()) return "unreadable report.json";
  return j["parameters"].dump() + j["inputs"].dump();
}

/// What `out` shows through its names (links followed), as a user's script reads it.
Output_set read_outputs(const fs::path& out)
{
  Output_set set;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".sml-", 0) == 0) continue;
    std::error_code ec;
    if (!fs::exists(e.path(), ec)) continue;  // a dangling link: an absent name
    if (fs::is_directory(e.path()))
      for (const auto& v : fs::directory_iterator(e.path()))
        set[name + "/" + v.path().filename().string()] = read_file(v.path());
    else
      set[name] = name == "report.json" ? report_identity(read_file(e.path())) : read_file(e.path());
  }
  return set;
}

/// sml's leftovers in `out`: set folders other than the current one, lock files
/// other than the current set's and the commit lock, commit temporaries, staging
/// folders and Atomic_output_file temporaries.
std::vector<std::string> leftovers(const fs::path& out)
{
  std::vector<std::string> found;
  std::error_code ec;
  const fs::path current = fs::read_symlink(out / ".sml-current", ec);
  const std::string cur = ec ? std::string() : current.filename().string();
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(".sml-tmp-", 0) == 0 || name.rfind(".sml-staging", 0) == 0 || name.find(".tmp") != std::string::npos)
      found.push_back(name);
  }
  if (fs::is_directory(out / ".sml-sets"))
    for (const auto& e : fs::directory_iterator(out / ".sml-sets")) {
      const std::string name = e.path().filename().string();
      if (name != ".lock" && name != cur && name != cur + ".lock") found.push_back(".sml-sets/" + name);
    }
  return found;
}

/// The staging set of process `pid` has appeared: it has started writing its
/// outputs (sets are named p<pid>n<counter>t<time>).
bool staging_appeared(const fs::path& out, pid_t pid)
{
  const std::string prefix = "p" + std::to_string(pid) + "n";
  std::error_code ec;
  for (fs::directory_iterator it(out / ".sml-sets", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

/// Polls until the staging set of `pid` appears (false) or the process ends (true, `status` set).
bool wait_for_staging(const fs::path& out, pid_t pid, int& status)
{
  while (!staging_appeared(out, pid)) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return false;
}

TEST(Signal_output, EveryPointOfTheOutputPhaseLeavesOneRunsCompleteSet)
{
  const fs::path dir = scratch_root() / "signal_output";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The reference sets, and how long the output phase lasts.
  std::map<char, Output_set> reference;
  double phase = 0;
  for (char run : {'A', 'B'}) {
    const fs::path out = dir / (std::string("ref_") + run);
    fs::create_directories(out);
    const pid_t pid = start(run_arguments(run, out), dir / "ref.err");
    int status = 0;
    const bool ended = wait_for_staging(out, pid, status);
    const auto t0 = Clock::now();
    if (!ended) ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(dir / "ref.err");
    phase = std::max(phase, std::chrono::duration<double>(Clock::now() - t0).count());
    reference[run] = read_outputs(out);
  }
  auto has_overlays = [](const Output_set& set) {
    return std::any_of(set.begin(), set.end(), [](const auto& e) { return e.first.rfind("overlays/", 0) == 0; });
  };
  ASSERT_TRUE(has_overlays(reference['A'])) << "run A has no overlays";
  ASSERT_FALSE(has_overlays(reference['B']));
  for (const char* name : {"labels.txt", "labeled.ply", "labeled.obj", "report.json"})
    ASSERT_NE(reference['A'][name], reference['B'][name]) << name << " does not tell the runs apart";

  // An older sml's outputs (plain files of run A) are where the first run of each
  // signal's loop writes: the migration to links is interrupted too.
  const fs::path out = dir / "out";
  auto plain_outputs_of_a = [&] {
    fs::remove_all(out);
    for (const auto& e : fs::directory_iterator(dir / "ref_A")) {
      const std::string name = e.path().filename().string();
      if (name.rfind(".sml-", 0) == 0) continue;
      if (fs::is_directory(e.path())) {
        fs::create_directories(out / name);
        for (const auto& v : fs::directory_iterator(e.path())) fs::copy_file(v.path(), out / name / v.path().filename());
      }
      else
        fs::copy_file(e.path(), out / name);
    }
  };

  const int points = 11;  // per signal, from the staging set's appearance to past the run's end
  const double step = 1.15 * phase / (points - 1);
  std::map<std::string, int> outcome;  // "SIGINT 130", "SIGKILL killed", "SIGTERM 0 (ended first)"
  int trials = 0, mixed = 0;
  const auto loop_start = Clock::now();
  for (const int sig : {SIGINT, SIGTERM, SIGKILL}) {
    const std::string sig_name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGKILL";
    plain_outputs_of_a();
    char shown = 'A';
    for (int k = 0; k < points; ++k, ++trials) {
      const char run = shown == 'A' ? 'B' : 'A';
      const pid_t pid = start(run_arguments(run, out), dir / "run.err");
      int status = 0;
      if (!wait_for_staging(out, pid, status)) {
        std::this_thread::sleep_for(std::chrono::duration<double>(k * step));
        ::kill(pid, sig);
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      }
      const std::string err = read_file(dir / "run.err");
      const std::string where = sig_name + " at " + std::to_string(k * step) + " s, run " + run + ": ";
      std::string result;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        result = "0 (ended first)";
      } else if (WIFEXITED(status)) {
        const int expected = sig == SIGINT ? 130 : 143;
        EXPECT_NE(sig, SIGKILL) << where << "exit " << WEXITSTATUS(status);
        EXPECT_EQ(WEXITSTATUS(status), expected) << where << err;
        EXPECT_NE(err.find("sml: interrupted by " + sig_name + ": removed"), std::string::npos) << where << err;
        result = std::to_string(WEXITSTATUS(status));
      } else {
        EXPECT_EQ(WTERMSIG(status), sig) << where;
        EXPECT_EQ(sig, SIGKILL) << where << "killed by a signal it handles";
        result = "killed";
      }
      ++outcome[sig_name + " " + result];

      // Exactly one run's complete set, whichever it is.
      const Output_set seen = read_outputs(out);
      char which = 0;
      for (char r : {'A', 'B'})
        if (seen == reference[r]) which = r;
      if (!which) {
        ++mixed;
        std::string diff;
        for (const auto& [name, bytes] : seen)
          diff += name + (bytes == reference['A'][name] ? " (A)" : bytes == reference['B'][name] ? " (B)" : " (?)") +
                  "; ";
        ADD_FAILURE() << where << "the folder holds no single run's set: " << diff;
      } else {
        if (result == "0 (ended first)") EXPECT_EQ(which, run) << where;
        shown = which;
      }
      // A handled signal leaves nothing of the run behind.
      if (sig != SIGKILL) EXPECT_EQ(leftovers(out), std::vector<std::string>{}) << where;
    }
  }
  const double loop_seconds = std::chrono::duration<double>(Clock::now() - loop_start).count();
  // A following normal run removes what the killed runs left.
  const pid_t pid = start(run_arguments('A', out), dir / "run.err");
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(dir / "run.err");
  EXPECT_EQ(read_outputs(out), reference['A']);
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
  EXPECT_EQ(mixed, 0);
  std::cout << "[ figures  ] output phase " << phase << " s, " << trials << " signals every " << step << " s in "
            << loop_seconds << " s:";
  for (const auto& [what, n] : outcome) std::cout << " " << what << ": " << n << ";";
  std::cout << std::endl;
  fs::remove_all(dir);
}

} // namespace

} // namespace sml_signal_output_test
