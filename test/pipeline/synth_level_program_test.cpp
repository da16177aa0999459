// SPDX-License-Identifier: GPL-3.0-or-later
// sml synth --confusion and --level (issue 13, doc/synthesizer.md "Harder scenes"): bad values
// exit 2 and write nothing, the default and --level base write the preset's files, a harder
// level lowers the pixel accuracy recorded in synth.json.
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_synth_level_program_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::run_sml;

fs::path scratch(const std::string& name)
{
  const fs::path p = fs::path(SML_BINARY_DIR) / "test_pipeline_tmp" / "synth_level" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Every file of a scene but synth.json (which holds timings), relative path -> bytes.
std::map<std::string, std::string> scene_files(const fs::path& root)
{
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().filename() != "synth.json") {
      std::ifstream in(e.path(), std::ios::binary);
      out[fs::relative(e.path(), root).string()] =
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  return out;
}

nlohmann::json synth_json(const fs::path& scene)
{
  std::ifstream in(scene / "synth.json");
  return nlohmann::json::parse(in);
}

const std::string small_scene = " --quiet synth --preset street --faces 5000 --views 2 --width 160 --height 120";

} // namespace

TEST(Synth_level_program, BadValuesExit2AndWriteNothing)
{
  const fs::path dir = scratch("bad");
  for (const std::string bad : {"--confusion -1", "--confusion nan", "--confusion inf", "--confusion 11",
                                "--confusion x", "--level hardest", "--level ''", "--level hard --confusion 2"}) {
    const fs::path out = dir / "scene";
    const sml_test::Run_result r = run_sml(small_scene + " " + bad + " --out " + quoted(out), dir);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

TEST(Synth_level_program, DefaultIsThePresetAndHarderLowersPixelAccuracy)
{
  const fs::path dir = scratch("levels");
  std::map<std::string, nlohmann::json> summary;
  for (const std::string level : {"default", "base", "confusion1", "hard", "harder"}) {
    const std::string extra = level == "default"      ? ""
                              : level == "confusion1" ? " --confusion 1"
                                                      : " --level " + level;
    const sml_test::Run_result r = run_sml(small_scene + extra + " --out " + quoted(dir / level), dir);
    ASSERT_EQ(r.exit_code, 0) << level << "\n" << r.output;
    summary[level] = synth_json(dir / level);
  }
  EXPECT_TRUE(scene_files(dir / "default") == scene_files(dir / "base"));
  EXPECT_TRUE(scene_files(dir / "default") == scene_files(dir / "confusion1"));
  EXPECT_FALSE(scene_files(dir / "default") == scene_files(dir / "hard"));
  EXPECT_EQ(summary["default"]["parameters"]["confusion"].get<double>(), 1.0);
  EXPECT_GT(summary["hard"]["parameters"]["confusion"].get<double>(), 1.0);
  const double base = summary["default"]["argmax_pixel_accuracy"].get<double>();
  const double hard = summary["hard"]["argmax_pixel_accuracy"].get<double>();
  const double harder = summary["harder"]["argmax_pixel_accuracy"].get<double>();
  EXPECT_EQ(summary["default"]["labelled_pixels"], summary["harder"]["labelled_pixels"]);
  EXPECT_GT(base, hard + 0.03);
  EXPECT_GT(hard, harder + 0.03);
}

} // namespace sml_synth_level_program_test
