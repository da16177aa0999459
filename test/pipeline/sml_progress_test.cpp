// SPDX-License-Identifier: GPL-3.0-or-later
// Progress of long stages: plain log lines when stderr is not a terminal, a bar
// redrawn in place on a terminal (run under script(1), which gives the program a
// pseudo-terminal), nothing with --quiet.
#include "sml_program_runner.h"

#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_sml_progress_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::run_sml;

/// Runs a whole shell command line; returns its exit code and output.
std::pair<int, std::string> run_sml_through(const std::string& command_line)
{
  const fs::path log = fs::temp_directory_path() / ("sml_progress_tty_" + std::to_string(::getpid()) + ".log");
  const int status = std::system((command_line + " > '" + log.string() + "' 2>&1").c_str());
  std::pair<int, std::string> r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, sml_test::read_text(log)};
  fs::remove(log);
  return r;
}

class Sml_progress : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    s_dir = fs::temp_directory_path() / ("sml_progress_" + std::to_string(::getpid()));
    fs::create_directories(s_dir);
    sml::synth::Synth_options o;
    o.faces = 5000;
    o.views = 3;
    o.width = 160;
    o.height = 120;
    sml::synth::synthesize_scene(o, s_dir / "scene");
  }
  static void TearDownTestSuite() { fs::remove_all(s_dir); }
  static fs::path s_dir;
};
fs::path Sml_progress::s_dir;

TEST_F(Sml_progress, plain_log_lines_when_stderr_is_not_a_terminal)
{
  const auto r = run_sml("label --scene " + quoted(s_dir / "scene") + " --out " + quoted(s_dir / "plain"), s_dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[sml] data term, views: 3/3\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[sml] alpha-expansion, sweeps: 1/"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "no carriage returns in a log";
  EXPECT_EQ(r.output.find("\x1b["), std::string::npos) << "no terminal escapes in a log";
}

TEST_F(Sml_progress, a_bar_on_a_terminal)
{
  if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "script(1) is not installed";
  // script -q -e -c CMD /dev/null: run CMD on a pseudo-terminal, its output on ours.
  const std::string inner = sml_test::sml_program().string() + " label --scene " + quoted(s_dir / "scene") +
                            " --out " + quoted(s_dir / "tty");
  const auto r = run_sml_through("/usr/bin/script -qec \"" + inner + "\" /dev/null");
  ASSERT_EQ(r.first, 0) << r.second;
  EXPECT_NE(r.second.find("[sml] data term, views ["), std::string::npos) << r.second;
  EXPECT_NE(r.second.find("] 3/3"), std::string::npos) << r.second;
  EXPECT_NE(r.second.find("\x1b[K"), std::string::npos) << "the bar is redrawn in place";
  // Every bar is ended before the next log line: the lines after the solves
  // start at the beginning of a line, not behind the last sweep's bar.
  for (const char* line : {"[sml] data term ", "[sml] energy ", "[sml] wrote "}) {
    const std::size_t at = r.second.find(line);  // the bars read "[sml] data term, views [...]"
    ASSERT_NE(at, std::string::npos) << line << " not in:\n" << r.second;
    ASSERT_GT(at, 0u);
    EXPECT_EQ(r.second[at - 1], '\n') << "'" << line << "' does not start a line:\n" << r.second;
  }
}

TEST_F(Sml_progress, nothing_with_quiet)
{
  const auto r = run_sml("--quiet label --scene " + quoted(s_dir / "scene") + " --out " + quoted(s_dir / "quiet"), s_dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
}

} // namespace

} // namespace sml_sml_progress_test
