// SPDX-License-Identifier: GPL-3.0-or-later
// The second round of hostile inputs (doc/bad_input.md, "Second round"): the
// classes of input that used to give exit 0 with wrong labels, an "internal
// error", or a misleading message. Each row corrupts a copy of the base scene
// or passes a bad option, runs the real `sml` program and checks the exit
// code, the message (the file, the line or field or option, and what is
// wrong) and that nothing is left in the output folder.
#include "robustness/robustness_util.h"

#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>

#include <functional>
#include <limits>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_hostile_input_test {

namespace {

using namespace sml_test;

/// Replaces whitespace-separated token `k` (0-based) of line `number` (1-based) of a text file.
void set_token(const fs::path& path, std::size_t number, std::size_t k, const std::string& value)
{
  std::istringstream in(read_file(path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_LE(number, lines.size()) << path;
  std::istringstream line(lines[number - 1]);
  std::vector<std::string> tok;
  for (std::string t; line >> t;) tok.push_back(t);
  ASSERT_LT(k, tok.size()) << path << ":" << number;
  tok[k] = value;
  lines[number - 1].clear();
  for (std::size_t i = 0; i < tok.size(); ++i) lines[number - 1] += (i ? " " : "") + tok[i];
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  write_file(path, out);
}

const fs::path likelihood(const fs::path& scene, int view) {
  char name[32];
  std::snprintf(name, sizeof name, "view_%03d.npy", view);
  return scene / "likelihoods" / name;
}

enum class Command { label, evaluate, none };

struct Hostile_input
{
  const char* name;
  /// Corrupts the scene copy (may be empty).
  std::function<void(const fs::path& scene)> corrupt;
  /// Options after `label --scene S --out O` (or the whole command line with Command::none).
  std::string options;
  int exit_code;
  std::vector<std::string> messages;
  Command command = Command::label;
};

std::ostream& operator<<(std::ostream& os, const Hostile_input& b) { return os << b.name; }

const std::vector<Hostile_input>& hostile_inputs()
{
  const auto none = [](const fs::path&) {};
  static const std::vector<Hostile_input> rows = {
    // 3. Two images, one likelihood file: NAMEs sharing a stem.
    {"two_images_share_a_stem",
     [](const fs::path& s) { set_token(s / "sparse" / "images.txt", 7, 9, "view_000.png"); }, "", 3,
     {"images.txt:7", "field NAME", "'view_000.jpg' (line 5) and 'view_000.png' share the stem 'view_000'",
      "likelihoods/view_000.npy"}},
    {"two_images_share_a_stem_binary",
     [](const fs::path& s) {
       std::vector<sml::View> views = sml::read_colmap_model(s / "sparse");
       views[1].name = "view_000.png";
       fs::remove_all(s / "sparse");
       sml::write_colmap_binary(s / "sparse", views);
     },
     "", 3, {"images.bin", "field name", "share the stem 'view_000'"}},
    // 8. A NAME may not read files outside the scene.
    {"image_name_absolute",
     [](const fs::path& s) { set_token(s / "sparse" / "images.txt", 5, 9, (s / "likelihoods" / "view_000.jpg").string()); },
     "", 3, {"images.txt:5", "field NAME", "is an absolute path", "relative to the scene's image folders"}},
    {"image_name_climbs_out",
     [](const fs::path& s) { set_token(s / "sparse" / "images.txt", 5, 9, "sub/../../outside/view_000.jpg"); }, "", 3,
     {"images.txt:5", "field NAME", "climbs out of the scene's folders"}},
    {"image_name_absolute_binary",
     [](const fs::path& s) {
       std::vector<sml::View> views = sml::read_colmap_model(s / "sparse");
       views[0].name = "/etc/view_000.jpg";
       fs::remove_all(s / "sparse");
       sml::write_colmap_binary(s / "sparse", views);
     },
     "", 3, {"images.bin", "field name", "is an absolute path"}},
    // 9. What stands in place of a likelihood file is named, not called "missing".
    {"likelihood_is_a_directory",
     [](const fs::path& s) {
       fs::remove(likelihood(s, 0));
       fs::create_directory(likelihood(s, 0));
     },
     "", 3, {"view_000.npy", "is a directory, expected the likelihoods of image 1"}},
    {"likelihood_is_a_fifo",
     [](const fs::path& s) {
       fs::remove(likelihood(s, 1));
       ASSERT_EQ(::mkfifo(likelihood(s, 1).c_str(), 0600), 0);
     },
     "", 3, {"view_001.npy", "is a FIFO (named pipe)"}},
    {"likelihood_symlink_loop",
     [](const fs::path& s) {
       fs::remove(likelihood(s, 0));
       fs::create_symlink("view_000.npy", likelihood(s, 0));
     },
     "", 3, {"view_000.npy", "is a symbolic link loop"}},
    {"likelihood_dangling_symlink",
     [](const fs::path& s) {
       fs::remove(likelihood(s, 0));
       fs::create_symlink("no_such_file.npy", likelihood(s, 0));
     },
     "", 3, {"view_000.npy", "is a symbolic link to nothing"}},
    // 9. A likelihood map one pixel off the camera's aspect: no common factor rounds to both sides.
    {"likelihood_map_off_the_aspect",
     [](const fs::path& s) {
       write_file(likelihood(s, 0), make_npy("<f4", "(121, 160, 4)", float_bytes(uniform_scores(121, 160, 4))));
     },
     "", 3, {"view_000.npy", "image is 160x121 but camera 1 is 160x120", "uniform scaling"}},
    {"likelihood_map_half_size_off_by_one",
     [](const fs::path& s) {
       write_file(likelihood(s, 1), make_npy("<f4", "(61, 79, 4)", float_bytes(uniform_scores(61, 79, 4))));
     },
     "", 3, {"view_001.npy", "image is 79x61 but camera 2 is 160x120"}},
    {"gt_image_grey_alpha",
     [](const fs::path& s) {
       fs::copy_file(fs::path(SML_TEST_DATA_DIR) / "hostile" / "grey_alpha_160x120.png", s / "gt" / "view_001.png",
                     fs::copy_options::overwrite_existing);
     },
     "", 3, {"gt/view_001.png", "found an 8-bit grey+alpha PNG"}, Command::evaluate},
    // 6. A vertex beyond any scene (its square or the extent would overflow).
    {"mesh_vertex_at_max_double",
     [](const fs::path& s) {
       std::string bytes = read_file(s / "mesh.ply");
       const Ply_layout l = ply_layout(bytes);
       poke_double(bytes, l.vertex_offset(7, 0), 1.7e308);
       write_file(s / "mesh.ply", bytes);
     },
     "", 3, {"mesh.ply", "vertex 7: coordinate 1.7e+308 is out of range, expected |x|, |y|, |z| <= 1e12"}},
    {"mesh_vertex_at_minus_max_double",
     [](const fs::path& s) {
       std::string bytes = read_file(s / "mesh.ply");
       const Ply_layout l = ply_layout(bytes);
       poke_double(bytes, l.vertex_offset(3, 2), -1.7e308);
       write_file(s / "mesh.ply", bytes);
     },
     "", 3, {"mesh.ply", "vertex 3: coordinate 1.7e+308 is out of range"}},
    // 9. OBJ indices are named as the file writes them (1-based), with the line.
    {"mesh_obj_zero_based",
     [](const fs::path& s) {
       fs::remove(s / "mesh.ply");
       write_file(s / "mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 0 1 2\nf 1 3 2\n");
     },
     "", 3, {"mesh.obj:5", "face 0: vertex index 0; OBJ indices start at 1", "0-based"}},
    {"mesh_obj_index_out_of_range",
     [](const fs::path& s) {
       fs::remove(s / "mesh.ply");
       write_file(s / "mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2/1 4/1 5/2\n");
     },
     "", 3, {"mesh.obj:6", "face 1: vertex index 5 out of range, the mesh has 4 vertices (OBJ indices are 1..4)"}},
    // 9. A ground-truth image that is not a label image says what it is.
    {"gt_image_rgba",
     [](const fs::path& s) {
       const cv::Mat rgba(120, 160, CV_8UC4, cv::Scalar(1, 1, 1, 255));
       ASSERT_TRUE(cv::imwrite((s / "gt" / "view_000.png").string(), rgba));
     },
     "", 3, {"gt/view_000.png", "expected an 8-bit single-channel label image, found an 8-bit RGBA PNG"},
     Command::evaluate},
    // 6. Bad numbers in options: a usage error naming the option and the range.
    {"mu1_nan", none, "--mu1 nan", 2, {"--mu1", "expected a finite number in [0, 1e+06], found 'nan'"}},
    {"mu1_inf", none, "--mu1 inf", 2, {"--mu1", "expected a finite number in [0, 1e+06], found 'inf'"}},
    {"mu1_negative", none, "--mu1 -1", 2, {"--mu1", "found '-1'"}},
    {"mu2_huge", none, "--mu2 1e300", 2, {"--mu2", "expected a finite number in [0, 1e+06]"}},
    {"mu3_negative", none, "--mu3 -1", 2, {"--mu3", "found '-1'"}},
    {"up_zero", none, "--prior gravity --up 0 0 0", 2, {"--up", "expected a direction", "not all zero"}},
    {"up_denormal", none, "--prior gravity --up 0 0 1e-320", 2, {"--up", "expected a direction"}},
    {"up_nan", none, "--prior gravity --up nan 0 1", 2, {"--up", "expected three finite numbers"}},
    {"cell_size_nan", none, "--cell-size nan", 2, {"--cell-size", "expected a finite number > 0, found 'nan'"}},
    {"cell_size_inf", none, "--cell-size inf", 2, {"--cell-size", "expected a finite number > 0, found 'inf'"}},
    {"cell_size_too_small_for_the_scene", none, "--cell-size 1e-6", 2,
     {"--cell-size", "1e-06 is too small for the scene", "expected at least about"}},
    {"tolerance_nan", none, "--tolerance nan", 2, {"--tolerance", "expected a finite number in [0, 1]"}},
    {"hard_confidence_nan", none, "--hard-confidence nan", 2, {"--hard-confidence", "found 'nan'"}},
    {"robust_confidence_nan", none, "--prior robust --robust-confidence nan", 2, {"--robust-confidence", "found 'nan'"}},
    {"threads_negative", none, "--threads -1", 2, {"--threads", "expected an integer in [0, 4096], found '-1'"}},
    {"config_key_out_of_range",
     [](const fs::path& s) { write_file(s / "config.json", "{\"mu1\": -0.5}"); }, "--config CONFIG", 2,
     {"--mu1", "found '-0.5'"}},
    // 9. An unknown subcommand is named.
    {"unknown_command", none, "lable --scene SCENE --out OUT", 2,
     {"unknown command 'lable'", "synth, label, evaluate"}, Command::none},
    // 5. Evaluation with nothing to score is an error, not a table of zeros.
    {"evaluate_without_ground_truth",
     [](const fs::path& s) {
       fs::remove_all(s / "gt");
       fs::remove(s / "gt_faces.txt");
     },
     "", 3, {"nothing to evaluate", "gt/<stem>.png", "gt_faces.txt"}, Command::evaluate},
  };
  return rows;
}

class Hostile_input_test : public ::testing::TestWithParam<Hostile_input>
{
};

/// Replaces every SCENE, OUT and CONFIG in `options`.
std::string substitute(std::string options, const fs::path& scene, const fs::path& out)
{
  const std::pair<std::string, std::string> words[] = {
    {"SCENE", quote(scene)}, {"OUT", quote(out)}, {"CONFIG", quote(scene / "config.json")}};
  for (const auto& [word, value] : words)
    for (std::size_t at; (at = options.find(word)) != std::string::npos;) options.replace(at, word.size(), value);
  return options;
}

TEST_P(Hostile_input_test, ClearErrorAndNothingLeft)
{
  const Hostile_input& row = GetParam();
  const fs::path dir = scratch_root() / ("hostile_" + std::string(row.name));
  const fs::path scene = dir / "scene", out = dir / "out";
  copy_base_scene(scene);
  row.corrupt(scene);
  if (::testing::Test::HasFatalFailure()) return;
  std::string args;
  if (row.command == Command::label)
    args = "label --scene SCENE --out OUT " + row.options;
  else if (row.command == Command::evaluate)
    args = "evaluate --scene SCENE --labels " + quote(base_scene() / "gt_faces.txt") + " --out OUT " + row.options;
  else
    args = row.options;
  // Global options (--threads, --config) work after the subcommand too.
  const Run_result r = run_sml(substitute(args, scene, out), dir / "stderr.txt");
  EXPECT_EQ(r.exit_code, row.exit_code) << r.err;
  for (const std::string& m : row.messages) EXPECT_NE(r.err.find(m), std::string::npos) << "'" << m << "' not in:\n" << r.err;
  EXPECT_NE(r.err.find("sml: error: "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  if (fs::is_directory(out)) EXPECT_TRUE(files_under(out).empty()) << "left in " << out << ": " << files_under(out)[0];
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Rows, Hostile_input_test, ::testing::ValuesIn(hostile_inputs()),
                         [](const ::testing::TestParamInfo<Hostile_input>& info) { return std::string(info.param.name); });

// Odd but valid inputs: the labels are the ones of the clean scene.

const std::string& reference_labels_text()
{
  static const std::string text = [] {
    const fs::path out = scratch_root() / "hostile_reference_out";
    const Run_result r = run_sml("--quiet label --scene " + quote(base_scene()) + " --out " + quote(out),
                                 scratch_root() / "hostile_reference.err");
    if (r.exit_code != 0) throw std::runtime_error("sml label failed on the base scene: " + r.err);
    return read_file(out / "labels.txt");
  }();
  return text;
}

/// Labels `scene` into dir/out and returns labels.txt (empty on failure, with the error in a test failure).
std::string labels_of(const fs::path& scene, const fs::path& dir, Run_result* run = nullptr)
{
  const Run_result r = run_sml("--quiet label --scene " + quote(scene) + " --out " + quote(dir / "out"), dir / "err.txt");
  if (run) *run = r;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? read_file(dir / "out" / "labels.txt") : std::string();
}

TEST(Odd_input_second_round, ByteOrderMarkIsSkipped)
{
  const fs::path dir = scratch_root() / "hostile_bom";
  copy_base_scene(dir / "scene");
  for (const char* file : {"sparse/cameras.txt", "sparse/images.txt", "classes.txt"})
    write_file(dir / "scene" / file, "\xEF\xBB\xBF" + read_file(dir / "scene" / file));
  EXPECT_EQ(labels_of(dir / "scene", dir), reference_labels_text());
  fs::remove_all(dir);
}

TEST(Odd_input_second_round, HugeQuaternionIsNormalised)
{
  // QW..QZ of every image times 1e300: the squared norm overflows a double, the rotation is the same.
  const fs::path dir = scratch_root() / "hostile_huge_quaternion";
  copy_base_scene(dir / "scene");
  const std::vector<sml::View> views = sml::read_colmap_model(dir / "scene" / "sparse");
  for (std::size_t i = 0; i < views.size(); ++i)
    for (std::size_t k = 1; k <= 4; ++k) {
      std::istringstream in(read_file(dir / "scene" / "sparse" / "images.txt"));
      std::vector<std::string> lines;
      for (std::string l; std::getline(in, l);) lines.push_back(l);
      const std::size_t line = 5 + 2 * i;
      std::istringstream tokens(lines[line - 1]);
      std::vector<std::string> tok;
      for (std::string t; tokens >> t;) tok.push_back(t);
      std::ostringstream value;
      value.precision(17);
      value << std::stod(tok[k]) * 1e300;
      set_token(dir / "scene" / "sparse" / "images.txt", line, k, value.str());
    }
  const std::vector<sml::View> scaled = sml::read_colmap_model(dir / "scene" / "sparse");
  ASSERT_EQ(scaled.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i)
    EXPECT_LT((scaled[i].pose.R - views[i].pose.R).norm(), 1e-12) << "image " << i;
  EXPECT_EQ(labels_of(dir / "scene", dir), reference_labels_text());
  fs::remove_all(dir);
}

TEST(Odd_input_second_round, AllZeroLikelihoodsAreWarnedAbout)
{
  const fs::path dir = scratch_root() / "hostile_zero_scores";
  copy_base_scene(dir / "scene");
  const sml::Scene scene = sml::read_scene(dir / "scene");
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    const sml::Camera& c = scene.views[v].camera;
    const std::vector<float> zeros(std::size_t(c.width) * c.height * scene.num_classes(), 0.f);
    write_file(likelihood(dir / "scene", int(v)),
               make_npy("<f4", "(" + std::to_string(c.height) + ", " + std::to_string(c.width) + ", " +
                                 std::to_string(scene.num_classes()) + ")",
                        float_bytes(zeros)));
  }
  const Run_result r = run_sml("label --scene " + quote(dir / "scene") + " --out " + quote(dir / "out"), dir / "err.txt");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sml: warning: no view gives any class evidence"), std::string::npos) << r.err;
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "out" / "report.json"));
  EXPECT_EQ(report["result"]["faces_without_evidence"], report["result"]["faces"]);
  ASSERT_EQ(report["warnings"].size(), 1u);
  // The clean scene has evidence everywhere it is seen, and no such warning.
  Run_result clean;
  fs::create_directories(dir / "clean");
  labels_of(base_scene(), dir / "clean", &clean);
  const nlohmann::json clean_report = nlohmann::json::parse(read_file(dir / "clean" / "out" / "report.json"));
  EXPECT_EQ(clean_report["result"]["faces_without_evidence"], clean_report["result"]["faces_unseen"]);
  EXPECT_TRUE(clean_report["warnings"].empty());
  fs::remove_all(dir);
}

TEST(Odd_input_second_round, EvaluationWithOnlyVoidPixelsIsNull)
{
  // gt/ images that are all void (255) and no gt_faces.txt: nothing is scored,
  // and the scores are null, not 0.
  const fs::path dir = scratch_root() / "hostile_void_gt";
  copy_base_scene(dir / "scene");
  fs::remove(dir / "scene" / "gt_faces.txt");
  for (const auto& e : fs::directory_iterator(dir / "scene" / "gt")) {
    cv::Mat gt = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    gt.setTo(255);
    ASSERT_TRUE(cv::imwrite(e.path().string(), gt));
  }
  const Run_result r = run_sml("evaluate --scene " + quote(dir / "scene") + " --labels " +
                                 quote(base_scene() / "gt_faces.txt") + " --out " + quote(dir / "out"),
                               dir / "err.txt");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json e = nlohmann::json::parse(read_file(dir / "out" / "evaluation.json"));
  EXPECT_TRUE(e["pixel_accuracy"].is_null());
  EXPECT_TRUE(e["mean_iou"].is_null());
  EXPECT_TRUE(e["pixels"]["accuracy"].is_null());
  EXPECT_EQ(e["pixels"]["total"], 0);
  EXPECT_TRUE(e["face_accuracy"].is_null());
  for (const auto& v : e["views"]) EXPECT_TRUE(v["pixel_accuracy"].is_null());
  EXPECT_NE(read_file(dir / "out" / "evaluation.txt").find("pixel accuracy -"), std::string::npos);
  fs::remove_all(dir);
}

} // namespace

namespace {

TEST(Odd_input_second_round, MapsRoundedFromOneFactorAreAccepted)
{
  // A third of 160x120 is 53.3x40: 53x40 (rounded down, or to the nearest) and 54x40 (up) are that scaling.
  const fs::path dir = sml_test::scratch_root() / "hostile_rounded_maps";
  sml_test::copy_base_scene(dir / "scene");
  sml_test::write_file(likelihood(dir / "scene", 0), sml_test::make_npy("<f4", "(40, 53, 4)",
                                                                        sml_test::float_bytes(sml_test::uniform_scores(40, 53, 4))));
  sml_test::write_file(likelihood(dir / "scene", 1), sml_test::make_npy("<f4", "(40, 54, 4)",
                                                                        sml_test::float_bytes(sml_test::uniform_scores(40, 54, 4))));
  sml_test::Run_result r;
  labels_of(dir / "scene", dir, &r);
  const nlohmann::json report = nlohmann::json::parse(sml_test::read_file(dir / "out" / "report.json"));
  for (const auto& v : report["result"]["views"]) EXPECT_TRUE(v["used"].get<bool>());
  EXPECT_EQ(report["result"]["views"][0]["width"], 53);
  EXPECT_EQ(report["result"]["views"][1]["width"], 54);
  fs::remove_all(dir);
}

} // namespace

} // namespace sml_hostile_input_test
