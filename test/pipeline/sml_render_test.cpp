// SPDX-License-Identifier: GPL-3.0-or-later
// The picture and configuration features of the sml program: `sml render`,
// `sml label --overlays`, a strict `--config FILE.json` echoed in report.json,
// and `--cameras` with a binary COLMAP model.
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>
#include <sml/visibility.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_sml_render_test {

namespace {

namespace fs = std::filesystem;
using sml_test::read_text;
using sml_test::write_text;

using sml_test::quoted;
using sml_test::run_sml;
using sml_test::Run_result;

bool is_black(const cv::Vec3b& p) { return p[0] == 0 && p[1] == 0 && p[2] == 0; }

/// The class whose colour, scaled by one factor in [0.3, 1] (the Lambert
/// shading of the renders), is `p` to within rounding; -1 if none.
int shaded_class(const cv::Vec3b& p, const std::vector<sml::Class_info>& classes)
{
  for (const sml::Class_info& c : classes) {
    const int m = std::max({int(c.rgb[0]), int(c.rgb[1]), int(c.rgb[2])});
    if (m == 0) continue;
    const int k = c.rgb[0] == m ? 0 : c.rgb[1] == m ? 1 : 2;  // the brightest channel fixes the factor
    const double s = double(p[2 - k]) / m;                     // p is BGR
    if (s < 0.29 || s > 1.0) continue;
    bool match = true;
    for (int ch = 0; ch < 3; ++ch) match = match && std::abs(double(p[2 - ch]) - s * c.rgb[ch]) <= 1.5;
    if (match) return c.index;
  }
  return -1;
}

std::size_t count_temporary_files(const fs::path& dir) { return sml_test::temporary_files(dir).size(); }

class Sml_render : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("render." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    Run_result r = run_sml("-q synth --preset street --faces 3000 --views 3 --width 160 --height 120 --seed 5 --out " +
                             quoted(scene()),
                           *root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_sml("-q label --method argmax --overlays --scene " + quoted(scene()) + " --out " + quoted(labeled()), *root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }
  static fs::path scene() { return *root / "scene"; }
  static fs::path labeled() { return *root / "labeled"; }

  static fs::path* root;
  sml_test::Scratch_dir m_dir;
};

fs::path* Sml_render::root = nullptr;

TEST_F(Sml_render, render_draws_the_class_of_each_visible_face_at_the_requested_size_and_black_elsewhere)
{
  const fs::path png = m_dir.path() / "view.png";
  const Run_result r = run_sml("-q render --scene " + quoted(scene()) + " --labels " +
                                 quoted(labeled() / "labels.txt") + " --view 1 --width 200 --height 150 --out " +
                                 quoted(png),
                               m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat picture = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(picture.empty());
  EXPECT_EQ(picture.cols, 200);
  EXPECT_EQ(picture.rows, 150);
  ASSERT_EQ(picture.type(), CV_8UC3);
  EXPECT_EQ(count_temporary_files(m_dir.path()), 0u);

  // The face each pixel sees, rendered here independently of the program.
  sml::Scene_read_options read;
  read.require_likelihoods = false;
  const sml::Scene s = sml::read_scene(scene(), read);
  const std::vector<int> labels = sml::read_labels_file(labeled() / "labels.txt", s.mesh.number_of_faces());
  const sml::Visibility_context visibility(s.mesh);
  const sml::Face_id_buffer faces = visibility.render(s.views[1].camera.scaled_to(200, 150), s.views[1].pose);
  std::size_t mesh_pixels = 0, wrong = 0;
  std::set<int> classes_seen;
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 200; ++x) {
      const cv::Vec3b p = picture.at<cv::Vec3b>(y, x);
      const std::int32_t f = faces.at(x, y);
      if (f < 0) {
        EXPECT_TRUE(is_black(p)) << "background pixel " << x << "," << y;
        continue;
      }
      ++mesh_pixels;
      const int c = shaded_class(p, s.classes);
      classes_seen.insert(c);
      if (c != labels[std::size_t(f)]) ++wrong;
    }
  EXPECT_GT(mesh_pixels, 200u * 150u / 2);
  EXPECT_EQ(wrong, 0u) << "pixels not in the shaded colour of their face's class";
  EXPECT_GE(classes_seen.size(), 2u);
}

TEST_F(Sml_render, render_finds_the_view_by_name_and_keeps_the_aspect_ratio)
{
  const fs::path png = m_dir.path() / "by_name.png";
  const std::string name = sml::read_scene(scene()).views[2].name;
  const Run_result r = run_sml("-q render --scene " + quoted(scene()) + " --labels " +
                                 quoted(labeled() / "labeled.ply") + " --view " + name + " --width 80 --out " +
                                 quoted(png),
                               m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cv::Mat picture = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(picture.cols, 80);
  EXPECT_EQ(picture.rows, 60);
}

TEST_F(Sml_render, render_of_an_unknown_view_exits_2_and_writes_nothing)
{
  const fs::path png = m_dir.path() / "none.png";
  const Run_result r = run_sml("-q render --scene " + quoted(scene()) + " --labels " +
                                 quoted(labeled() / "labels.txt") + " --view no_such_view --out " + quoted(png),
                               m_dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no_such_view"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(png));
}

TEST_F(Sml_render, overlays_are_one_three_panel_png_per_view_whose_middle_is_the_render)
{
  const sml::Scene s = sml::read_scene(scene());
  ASSERT_EQ(s.views.size(), 3u);
  const nlohmann::json report = nlohmann::json::parse(read_text(labeled() / "report.json"));
  ASSERT_EQ(report["outputs"]["overlays"].size(), 3u);
  EXPECT_EQ(count_temporary_files(labeled()), 0u);
  std::set<std::array<std::uint8_t, 3>> class_bgr;
  for (const sml::Class_info& c : s.classes) class_bgr.insert({c.rgb[2], c.rgb[1], c.rgb[0]});
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    const fs::path path = labeled() / "overlays" / (s.views[v].stem + ".png");
    EXPECT_EQ(report["outputs"]["overlays"][v], path.string());
    const cv::Mat panels = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(panels.empty()) << path;
    EXPECT_EQ(panels.cols, 3 * 160);
    EXPECT_EQ(panels.rows, 120);

    // The left panel is the segmentation's argmax: class colours (or black) only.
    std::size_t not_a_class = 0;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const cv::Vec3b p = panels.at<cv::Vec3b>(y, x);
        if (!is_black(p) && !class_bgr.count({p[0], p[1], p[2]})) ++not_a_class;
      }
    EXPECT_EQ(not_a_class, 0u) << path;

    // The middle panel is what `sml render` draws from the same view at the likelihoods' size.
    const fs::path png = m_dir.path() / ("render" + std::to_string(v) + ".png");
    const Run_result r = run_sml("-q render --scene " + quoted(scene()) + " --labels " +
                                   quoted(labeled() / "labels.txt") + " --view " + std::to_string(v) +
                                   " --out " + quoted(png),
                                 m_dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const cv::Mat render = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(render.size(), cv::Size(160, 120));
    EXPECT_EQ(cv::norm(render, panels(cv::Rect(160, 0, 160, 120)), cv::NORM_INF), 0.0) << path;

    // The right panel marks disagreements red, and the weak classifier of the
    // synthesizer disagrees somewhere with the labeling.
    std::size_t red = 0;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const cv::Vec3b d = panels.at<cv::Vec3b>(y, 320 + x);
        if (d == cv::Vec3b(0, 0, 230)) {
          ++red;
          EXPECT_FALSE(is_black(render.at<cv::Vec3b>(y, x))) << "a disagreement where the mesh is not seen";
        }
      }
    EXPECT_GT(red, 0u) << path;
  }
}

TEST_F(Sml_render, config_with_every_parameter_is_used_and_echoed_in_the_report)
{
  const nlohmann::json config = {{"method", "mrf"},          {"prior", "gravity"},        {"mu1", 0.35},
                                 {"mu2", 0.7},               {"mu3", 0.9},                {"cell-size", 2.5},
                                 {"azimuth-bins", 12},       {"inclination-bins", 6},     {"normalization", "per-class"},
                                 {"histograms-from", "coarse"}, {"orientation", {"wall=horizontal"}},
                                 {"up", {0.0, 0.0, 1.0}},    {"max-sweeps", 3},           {"tolerance", 1e-4},
                                 {"hard-confidence", 0.8},   {"visibility", "ray-cast"},  {"cull-back-faces", true},
                                 {"overlays", true},         {"max-memory", "64G"}};
  const fs::path file = m_dir.path() / "params.json";
  write_text(file, config.dump(2));
  const fs::path out = m_dir.path() / "out";
  const Run_result r = run_sml("-q label --config " + quoted(file) + " --scene " + quoted(scene()) + " --out " +
                                 quoted(out),
                               m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_EQ(report["config"]["file"], file.string());
  EXPECT_EQ(report["config"]["values"], config);
  const nlohmann::json& p = report["parameters"];
  EXPECT_EQ(p["method"], "mrf");
  EXPECT_EQ(p["prior"], "gravity");
  EXPECT_DOUBLE_EQ(p["mu1"].get<double>(), 0.35);
  EXPECT_DOUBLE_EQ(p["mu2"].get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(p["mu3"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(p["local"]["cell_size"].get<double>(), 2.5);
  EXPECT_EQ(p["local"]["azimuth_bins"], 12);
  EXPECT_EQ(p["local"]["inclination_bins"], 6);
  EXPECT_EQ(p["local"]["normalization"], "per-class");
  EXPECT_EQ(p["histograms_from"], "coarse");
  EXPECT_EQ(p["up"], nlohmann::json({0.0, 0.0, 1.0}));
  EXPECT_EQ(p["max_sweeps"], 3);
  EXPECT_DOUBLE_EQ(p["tolerance"].get<double>(), 1e-4);
  EXPECT_NEAR(p["hard_confidence"].get<double>(), 0.8, 1e-6);
  EXPECT_EQ(p["visibility"], "ray-cast");
  EXPECT_EQ(p["cull_back_faces"], true);
  EXPECT_EQ(report["outputs"]["overlays"].size(), 3u);
}

TEST_F(Sml_render, config_with_an_unknown_key_exits_2_naming_the_key_and_the_file)
{
  const fs::path file = m_dir.path() / "typo.json";
  write_text(file, R"({"mu1": 0.3, "cel-size": 2.0})");
  const fs::path out = m_dir.path() / "out";
  const Run_result r = run_sml("-q label --config " + quoted(file) + " --scene " + quoted(scene()) + " --out " +
                                 quoted(out),
                               m_dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cel-size"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "labels.txt"));
}

TEST_F(Sml_render, cameras_from_a_binary_model_folder_give_the_labels_of_the_text_model)
{
  const fs::path binary = m_dir.path() / "binary_model";
  sml::write_colmap_binary(binary, sml::read_colmap_model(scene() / "sparse"));
  ASSERT_TRUE(fs::exists(binary / "cameras.bin"));
  ASSERT_FALSE(fs::exists(binary / "cameras.txt"));
  const fs::path out = m_dir.path() / "out";
  const Run_result r = run_sml("-q label --method argmax --cameras " + quoted(binary) + " --scene " +
                                 quoted(scene()) + " --out " + quoted(out),
                               m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(out / "labels.txt"), read_text(labeled() / "labels.txt"));

  // The renderer takes the same folder.
  const fs::path png = m_dir.path() / "bin.png";
  const Run_result rr = run_sml("-q render --cameras " + quoted(binary) + " --scene " + quoted(scene()) +
                                  " --labels " + quoted(out / "labels.txt") + " --view 0 --out " + quoted(png),
                                m_dir.path());
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  EXPECT_EQ(cv::imread(png.string(), cv::IMREAD_UNCHANGED).size(), cv::Size(160, 120));
}

} // namespace

} // namespace sml_sml_render_test
