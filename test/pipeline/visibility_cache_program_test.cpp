// SPDX-License-Identifier: GPL-3.0-or-later
// `sml label --visibility-cache DIR` (issue 18, fast re-runs): cached runs
// write the uncached run's outputs byte for byte (labeled.ply holds the
// posteriors, so the data costs are the same bits), with new likelihoods or
// other MRF options too; a changed camera or visibility option recomputes
// those views; a truncated entry is recomputed with a warning; a cache folder
// that cannot be written exits 4 before any work; two runs sharing a cache
// do not corrupt it. Needs the program built: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <regex>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_visibility_cache_program_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;
using sml_test::write_text;

std::string read_bytes(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& bytes)
{
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

nlohmann::json report_of(const fs::path& out) { return nlohmann::json::parse(read_text(out / "report.json")); }

std::vector<fs::path> entries(const fs::path& cache)
{
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(cache)) found.push_back(e.path());
  std::sort(found.begin(), found.end());
  return found;
}

class Visibility_cache_program : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    root() = fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("visibility_cache." + std::to_string(::getpid()));
    fs::remove_all(root());
    fs::create_directories(root());
    const Run_result r = run_sml("synth --preset street --faces 5000 --views 3 --width 160 --height 120 --out " +
                                   quoted(root() / "scene"),
                                 root());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(root(), ec);
  }
  static fs::path& root()
  {
    static fs::path path;
    return path;
  }
  void SetUp() override
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    m_dir = root() / info->name();
    fs::create_directories(m_dir);
  }

  /// `sml label` on `scene` into `out`, with `extra` arguments; must succeed.
  Run_result label(const fs::path& scene, const fs::path& out, const std::string& extra = "")
  {
    const Run_result r =
      run_sml("label --scene " + quoted(scene) + " --out " + quoted(out) + " " + extra, m_dir);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r;
  }
  /// The outputs that carry the labels and the data term, read back.
  static void expect_same_outputs(const fs::path& a, const fs::path& b)
  {
    EXPECT_EQ(read_bytes(a / "labels.txt"), read_bytes(b / "labels.txt")) << a << " vs " << b;
    EXPECT_EQ(read_bytes(a / "labeled.ply"), read_bytes(b / "labeled.ply")) << a << " vs " << b;
    const nlohmann::json ra = report_of(a)["result"], rb = report_of(b)["result"];
    EXPECT_EQ(ra["energy"], rb["energy"]);
    EXPECT_EQ(ra["faces_unseen"], rb["faces_unseen"]);
  }
  static nlohmann::json cache_report(const fs::path& out) { return report_of(out)["result"]["visibility_cache"]; }

  /// A copy of the scene whose likelihoods are the originals with the classes
  /// rotated in every pixel (uint8 .npy, 4 classes): new network predictions.
  fs::path scene_with_new_likelihoods()
  {
    const fs::path scene = m_dir / "new_likelihoods";
    fs::copy(root() / "scene", scene, fs::copy_options::recursive);
    for (const auto& e : fs::directory_iterator(scene / "likelihoods")) {
      std::string bytes = read_bytes(e.path());
      const std::size_t header = 10 + (std::size_t(std::uint8_t(bytes[8])) | std::size_t(std::uint8_t(bytes[9])) << 8);
      EXPECT_NE(bytes.find("'|u1'"), std::string::npos);
      for (std::size_t i = header; i + 4 <= bytes.size(); i += 4) std::rotate(&bytes[i], &bytes[i + 1], &bytes[i + 4]);
      write_bytes(e.path(), bytes);
    }
    return scene;
  }

  fs::path m_dir;
};

TEST_F(Visibility_cache_program, CachedRunsWriteTheUncachedOutputsByteForByte)
{
  const fs::path scene = root() / "scene", cache = m_dir / "not" / "yet" / "cache";
  label(scene, m_dir / "uncached");
  EXPECT_TRUE(report_of(m_dir / "uncached")["result"]["visibility_cache"].is_null());

  // First run: the folder is made, every view rendered and written.
  const Run_result first = label(scene, m_dir / "first", "--visibility-cache " + quoted(cache));
  ASSERT_TRUE(fs::is_directory(cache));
  EXPECT_EQ(entries(cache).size(), 3u);
  nlohmann::json c = cache_report(m_dir / "first");
  EXPECT_EQ(c["views_from_cache"], 0);
  EXPECT_EQ(c["missing"], 3);
  EXPECT_EQ(report_of(m_dir / "first")["parameters"]["visibility_cache"], cache.string());
  EXPECT_NE(first.output.find("visibility cache " + cache.string() + ": 0 of 3 views read, 3 rendered"),
            std::string::npos) << first.output;
  expect_same_outputs(m_dir / "uncached", m_dir / "first");

  // Second run: every view from the cache, the same bytes.
  const Run_result second = label(scene, m_dir / "second", "--visibility-cache " + quoted(cache));
  c = cache_report(m_dir / "second");
  EXPECT_EQ(c["views_from_cache"], 3);
  EXPECT_EQ(c["views_rendered"], 0);
  // Keep the report alive: a range-for over a member of a temporary dangles (C++20 extends only the temporary's
  // own lifetime, not that of the object it was taken from).
  const nlohmann::json second_report = report_of(m_dir / "second");
  for (const auto& v : second_report["result"]["views"]) EXPECT_EQ(v["visibility_cache"], "hit");
  EXPECT_NE(second.output.find("3 of 3 views read, 0 rendered"), std::string::npos) << second.output;
  expect_same_outputs(m_dir / "uncached", m_dir / "second");

  // New likelihoods (another scene folder, the same mesh and cameras): visibility from the cache.
  const fs::path renewed = scene_with_new_likelihoods();
  label(renewed, m_dir / "renewed_uncached");
  label(renewed, m_dir / "renewed_cached", "--visibility-cache " + quoted(cache));
  EXPECT_EQ(cache_report(m_dir / "renewed_cached")["views_from_cache"], 3);
  expect_same_outputs(m_dir / "renewed_uncached", m_dir / "renewed_cached");
  EXPECT_NE(read_bytes(m_dir / "uncached" / "labeled.ply"), read_bytes(m_dir / "renewed_uncached" / "labeled.ply"))
    << "the new likelihoods must change the data term for this test to mean anything";

  // Other MRF options.
  const std::string mrf = "--prior gravity --mu2 0.7 --max-sweeps 3";
  label(scene, m_dir / "mrf_uncached", mrf);
  label(scene, m_dir / "mrf_cached", mrf + " --visibility-cache " + quoted(cache));
  EXPECT_EQ(cache_report(m_dir / "mrf_cached")["views_from_cache"], 3);
  expect_same_outputs(m_dir / "mrf_uncached", m_dir / "mrf_cached");
}

TEST_F(Visibility_cache_program, AChangedCameraOrOptionRecomputesThoseViews)
{
  const fs::path scene = m_dir / "scene", cache = m_dir / "cache";
  fs::copy(root() / "scene", scene, fs::copy_options::recursive);
  label(scene, m_dir / "warm", "--visibility-cache " + quoted(cache));
  ASSERT_EQ(cache_report(m_dir / "warm")["missing"], 3);

  // Camera 2's focal length, changed in its last digit.
  std::string cameras = read_text(scene / "sparse" / "cameras.txt");
  const std::regex line2("\n2 PINHOLE 160 120 ([0-9.]+) ");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(cameras, m, line2)) << cameras;
  const std::string fx = m[1].str();
  char fx2[64];
  std::snprintf(fx2, sizeof fx2, "%.17g", std::stod(fx) * 1.0001);
  cameras.replace(std::size_t(m.position(1)), fx.size(), fx2);
  write_text(scene / "sparse" / "cameras.txt", cameras);
  label(scene, m_dir / "camera_uncached");
  label(scene, m_dir / "camera_cached", "--visibility-cache " + quoted(cache));
  nlohmann::json c = cache_report(m_dir / "camera_cached");
  EXPECT_EQ(c["views_from_cache"], 2);
  EXPECT_EQ(c["stale"], 1);
  expect_same_outputs(m_dir / "camera_uncached", m_dir / "camera_cached");
  label(scene, m_dir / "camera_again", "--visibility-cache " + quoted(cache));
  EXPECT_EQ(cache_report(m_dir / "camera_again")["views_from_cache"], 3);

  // A visibility option: every view.
  for (const std::string option : {"--cull-back-faces", "--visibility ray-cast"}) {
    const std::string tag = option.substr(2, 4);
    label(scene, m_dir / (tag + "_uncached"), option);
    label(scene, m_dir / (tag + "_cached"), option + " --visibility-cache " + quoted(cache));
    c = cache_report(m_dir / (tag + "_cached"));
    EXPECT_EQ(c["stale"], 3) << option;
    EXPECT_EQ(c["views_from_cache"], 0) << option;
    expect_same_outputs(m_dir / (tag + "_uncached"), m_dir / (tag + "_cached"));
  }
}

TEST_F(Visibility_cache_program, ATruncatedEntryIsRecomputedWithAWarning)
{
  const fs::path scene = root() / "scene", cache = m_dir / "cache";
  label(scene, m_dir / "uncached");
  label(scene, m_dir / "warm", "--visibility-cache " + quoted(cache));
  const std::vector<fs::path> files = entries(cache);
  ASSERT_EQ(files.size(), 3u);
  const std::string whole = read_bytes(files[1]);
  write_bytes(files[1], whole.substr(0, whole.size() / 2));

  const Run_result r = label(scene, m_dir / "after", "--visibility-cache " + quoted(cache));
  EXPECT_NE(r.output.find("sml: warning: visibility cache: " + files[1].string() + ": checksum mismatch"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not used, recomputed"), std::string::npos) << r.output;
  const nlohmann::json report = report_of(m_dir / "after");
  const nlohmann::json c = report["result"]["visibility_cache"];
  EXPECT_EQ(c["corrupt"], 1);
  EXPECT_EQ(c["views_from_cache"], 2);
  ASSERT_EQ(c["problems"].size(), 1u);
  EXPECT_NE(c["problems"][0].get<std::string>().find(files[1].filename().string()), std::string::npos);
  EXPECT_EQ(report["warnings"].size(), 1u) << report["warnings"].dump();
  expect_same_outputs(m_dir / "uncached", m_dir / "after");
  EXPECT_EQ(read_bytes(files[1]), whole) << "the entry is rewritten whole";

  label(scene, m_dir / "again", "--visibility-cache " + quoted(cache));
  EXPECT_EQ(cache_report(m_dir / "again")["views_from_cache"], 3);
}

TEST_F(Visibility_cache_program, AnUnwritableCacheExits4BeforeAnyWork)
{
  write_text(m_dir / "a_file", "x");
  for (const fs::path& bad : {m_dir / "a_file" / "cache", m_dir / "a_file"}) {
    const Run_result r = run_sml("label --scene " + quoted(root() / "scene") + " --out " + quoted(m_dir / "out") +
                                   " --visibility-cache " + quoted(bad),
                                 m_dir);
    EXPECT_EQ(r.exit_code, 4) << r.output;
    EXPECT_NE(r.output.find(bad.string() + ": the visibility cache folder "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("loaded"), std::string::npos) << "work started: " << r.output;
    EXPECT_FALSE(fs::exists(m_dir / "out" / "labels.txt"));
  }
  if (::geteuid() != 0) {  // root writes anywhere
    const fs::path ro = m_dir / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    const Run_result r = run_sml("label --scene " + quoted(root() / "scene") + " --out " + quoted(m_dir / "out") +
                                   " --visibility-cache " + quoted(ro),
                                 m_dir);
    fs::permissions(ro, fs::perms::owner_all);
    EXPECT_EQ(r.exit_code, 4) << r.output;
  }
}

TEST_F(Visibility_cache_program, TwoRunsSharingACacheDoNotCorruptIt)
{
  const fs::path scene = root() / "scene", cache = m_dir / "cache";
  label(scene, m_dir / "plain_uncached");
  label(scene, m_dir / "cull_uncached", "--cull-back-faces");
  // Two programs at once, three times: both write every entry, then they fight
  // over them with different keys (one culls back faces).
  for (int round = 0; round < 3; ++round) {
    const std::string tail = " --visibility-cache " + quoted(cache);
    const std::string a = "'" + sml_test::sml_program().string() + "' label --scene " + quoted(scene) + " --out " +
                          quoted(m_dir / ("a" + std::to_string(round))) + (round == 0 ? "" : " --cull-back-faces") +
                          tail + " > " + quoted(m_dir / "a.log") + " 2>&1";
    const std::string b = "'" + sml_test::sml_program().string() + "' label --scene " + quoted(scene) + " --out " +
                          quoted(m_dir / ("b" + std::to_string(round))) + tail + " > " + quoted(m_dir / "b.log") +
                          " 2>&1";
    const std::string both = "(" + a + ") & (" + b + ") & wait";
    ASSERT_EQ(std::system(both.c_str()), 0);
    const std::string la = read_text(m_dir / "a.log"), lb = read_text(m_dir / "b.log");
    EXPECT_EQ(la.find("warning"), std::string::npos) << la;
    EXPECT_EQ(lb.find("warning"), std::string::npos) << lb;
    expect_same_outputs(m_dir / (round == 0 ? "plain_uncached" : "cull_uncached"),
                        m_dir / ("a" + std::to_string(round)));
    expect_same_outputs(m_dir / "plain_uncached", m_dir / ("b" + std::to_string(round)));
    EXPECT_EQ(cache_report(m_dir / ("a" + std::to_string(round)))["corrupt"], 0);
    EXPECT_EQ(cache_report(m_dir / ("b" + std::to_string(round)))["corrupt"], 0);
  }
  for (const fs::path& p : entries(cache)) {
    EXPECT_EQ(p.extension(), ".smlvis") << p;
    EXPECT_NE(p.filename().string()[0], '.') << "a temporary was left behind: " << p;
  }
  EXPECT_EQ(entries(cache).size(), 3u);
  label(scene, m_dir / "after", "--visibility-cache " + quoted(cache));
  EXPECT_EQ(cache_report(m_dir / "after")["corrupt"], 0);
  expect_same_outputs(m_dir / "plain_uncached", m_dir / "after");
}

} // namespace

} // namespace sml_visibility_cache_program_test
