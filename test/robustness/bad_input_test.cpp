// SPDX-License-Identifier: GPL-3.0-or-later
// Every row of doc/bad_input.md: a synthesized scene is corrupted one way, the
// real `sml` program runs on it, and the test checks the exit code, that
// stderr names the file and the line or field, and that no output (nor a
// temporary file) is left in the output folder.
#include "robustness/robustness_util.h"

#include <sml/io/scene_io.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_bad_input_test {

namespace {

using namespace sml_test;

/// Splits a text file into lines, lets `edit` change line `number` (1-based), writes it back.
void edit_line(const fs::path& path, std::size_t number, const std::function<void(std::string&)>& edit)
{
  std::istringstream in(read_file(path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_LE(number, lines.size()) << path;
  edit(lines[number - 1]);
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  write_file(path, out);
}

/// Replaces whitespace-separated token `k` (0-based) of a line.
std::function<void(std::string&)> set_token(std::size_t k, const std::string& value)
{
  return [k, value](std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> tok;
    for (std::string t; in >> t;) tok.push_back(t);
    ASSERT_LT(k, tok.size());
    tok[k] = value;
    line.clear();
    for (std::size_t i = 0; i < tok.size(); ++i) line += (i ? " " : "") + tok[i];
  };
}

void write_likelihood(const fs::path& scene, const std::string& npy)
{
  write_file(scene / "likelihoods" / "view_000.npy", npy);
}

std::string float32_npy(int h, int w, int c, const std::function<void(std::vector<float>&)>& edit = {})
{
  std::vector<float> v = uniform_scores(h, w, c);
  if (edit) edit(v);
  return make_npy("<f4", "(" + std::to_string(h) + ", " + std::to_string(w) + ", " + std::to_string(c) + ")",
                  float_bytes(v));
}

void patch_mesh(const fs::path& scene, const std::function<void(std::string&, const Ply_layout&)>& edit)
{
  std::string bytes = read_file(scene / "mesh.ply");
  const Ply_layout layout = ply_layout(bytes);
  edit(bytes, layout);
  write_file(scene / "mesh.ply", bytes);
}

enum class Command { label, evaluate };

struct Bad_input
{
  const char* name;
  /// Corrupts the scene copy; may also redirect the output folder.
  std::function<void(const fs::path& scene, fs::path& out)> corrupt;
  int exit_code;
  /// Substrings stderr must contain: the file, then the line or field, then what is wrong.
  std::vector<std::string> messages;
  Command command = Command::label;
};

std::ostream& operator<<(std::ostream& os, const Bad_input& b) { return os << b.name; }

const std::vector<Bad_input>& bad_inputs()
{
  static const std::vector<Bad_input> rows = {
    {"scene_folder_missing", [](const fs::path& s, fs::path&) { fs::remove_all(s); }, 3,
     {"scene", "not a scene folder"}},
    {"mesh_missing", [](const fs::path& s, fs::path&) { fs::remove(s / "mesh.ply"); }, 3,
     {"scene", "no mesh: expected mesh.ply, mesh.off or mesh.obj"}},
    {"mesh_empty_file", [](const fs::path& s, fs::path&) { write_file(s / "mesh.ply", ""); }, 3,
     {"mesh.ply", "empty file, expected a PLY mesh"}},
    {"mesh_no_faces",
     [](const fs::path& s, fs::path&) {
       write_file(s / "mesh.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                                  "property double z\nelement face 0\nproperty list uchar int vertex_indices\n"
                                  "end_header\n0 0 0\n1 0 0\n0 1 0\n");
     },
     3, {"mesh.ply", "no vertices or no faces"}},
    {"mesh_property_before_element",
     [](const fs::path& s, fs::path&) {
       replace_in_file(s / "mesh.ply", "element vertex", "elem3nt vertex");
     },
     3, {"mesh.ply:4", "unknown PLY header keyword 'elem3nt'"}},
    {"mesh_truncated_binary_body",
     [](const fs::path& s, fs::path&) {
       std::string bytes = read_file(s / "mesh.ply");
       bytes.resize(bytes.size() / 2);
       write_file(s / "mesh.ply", bytes);
     },
     3, {"mesh.ply", "malformed or truncated"}},
    {"mesh_index_out_of_range",
     [](const fs::path& s, fs::path&) {
       patch_mesh(s, [](std::string& b, const Ply_layout& l) {
         poke_int(b, l.face_offset(17) + 1 + 4, static_cast<std::int32_t>(l.vertices + 5));
       });
     },
     3, {"mesh.ply", "face 17: vertex index", "out of range"}},
    {"mesh_negative_index",
     [](const fs::path& s, fs::path&) {
       patch_mesh(s, [](std::string& b, const Ply_layout& l) { poke_int(b, l.face_offset(3) + 1, -2); });
     },
     3, {"mesh.ply", "face 3: vertex index", "out of range"}},
    {"mesh_nan_coordinate",
     [](const fs::path& s, fs::path&) {
       patch_mesh(s, [](std::string& b, const Ply_layout& l) {
         poke_double(b, l.vertex_offset(7, 1), std::numeric_limits<double>::quiet_NaN());
       });
     },
     3, {"mesh.ply", "vertex 7: coordinate is not a finite number"}},
    {"mesh_infinite_coordinate",
     [](const fs::path& s, fs::path&) {
       patch_mesh(s, [](std::string& b, const Ply_layout& l) {
         poke_double(b, l.vertex_offset(11, 2), -std::numeric_limits<double>::infinity());
       });
     },
     3, {"mesh.ply", "vertex 11: coordinate is not a finite number"}},
    {"images_too_few_fields",
     [](const fs::path& s, fs::path&) {
       edit_line(s / "sparse" / "images.txt", 5, [](std::string& l) { l = l.substr(0, l.rfind(' ', l.rfind(' ') - 1)); });
     },
     3, {"images.txt:5", "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'"}},
    {"images_unknown_camera_id",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "images.txt", 7, set_token(8, "12")); }, 3,
     {"images.txt:7", "field CAMERA_ID", "unknown camera 12"}},
    {"images_zero_quaternion",
     [](const fs::path& s, fs::path&) {
       for (std::size_t k = 1; k <= 4; ++k) edit_line(s / "sparse" / "images.txt", 5, set_token(k, "0"));
     },
     3, {"images.txt:5", "QW QX QY QZ", "zero norm"}},
    {"images_quaternion_not_a_number",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "images.txt", 7, set_token(3, "nan")); }, 3,
     {"images.txt:7", "field QY", "finite number"}},
    {"images_lost_points2d_line",
     [](const fs::path& s, fs::path&) {
       std::string t = read_file(s / "sparse" / "images.txt");
       const std::size_t at = t.find("view_000.jpg\n\n");
       ASSERT_NE(at, std::string::npos);
       t.erase(at + 13, 1);
       write_file(s / "sparse" / "images.txt", t);
     },
     3, {"images.txt:6", "POINTS2D"}},
    {"images_duplicate_image_id",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "images.txt", 7, set_token(0, "1")); }, 3,
     {"images.txt:7", "field IMAGE_ID", "duplicate image 1"}},
    {"cameras_unknown_model",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "cameras.txt", 4, set_token(1, "FISHEYE_42")); }, 3,
     {"cameras.txt:4", "field MODEL", "unknown camera model"}},
    {"cameras_wrong_parameter_count",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "cameras.txt", 5, [](std::string& l) { l += " 0.1"; }); },
     3, {"cameras.txt:5", "field PARAMS", "has 4 parameters, found 5"}},
    {"cameras_negative_focal",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "cameras.txt", 4, set_token(4, "-100")); }, 3,
     {"cameras.txt:4", "field PARAMS", "focal length must be positive"}},
    {"cameras_zero_width",
     [](const fs::path& s, fs::path&) { edit_line(s / "sparse" / "cameras.txt", 4, set_token(2, "0")); }, 3,
     {"cameras.txt:4", "field WIDTH", "positive integer"}},
    {"cameras_missing", [](const fs::path& s, fs::path&) { fs::remove(s / "sparse" / "cameras.txt"); }, 3,
     {"cameras.txt", "missing"}},
    {"likelihood_missing", [](const fs::path& s, fs::path&) { fs::remove(s / "likelihoods" / "view_001.npy"); }, 3,
     {"view_001.npy", "missing", "view_001.jpg"}},
    {"likelihood_not_npy",
     [](const fs::path& s, fs::path&) { write_likelihood(s, "P6\n160 120\n255\nthis is not a numpy file"); }, 3,
     {"view_000.npy", "not a NumPy .npy file"}},
    {"likelihood_wrong_shape_2d",
     [](const fs::path& s, fs::path&) { write_likelihood(s, make_npy("<f4", "(120, 160)", std::string(120 * 160 * 4, '\0'))); },
     3, {"view_000.npy", "field shape", "expected (H, W, 4)"}},
    {"likelihood_wrong_dtype_f8",
     [](const fs::path& s, fs::path&) {
       write_likelihood(s, make_npy("<f8", "(120, 160, 4)", std::string(120 * 160 * 4 * 8, '\0')));
     },
     3, {"view_000.npy", "field descr", "'<f8' is not supported"}},
    {"likelihood_big_endian",
     [](const fs::path& s, fs::path&) {
       write_likelihood(s, make_npy(">f4", "(120, 160, 4)", std::string(120 * 160 * 4 * 4, '\0')));
     },
     3, {"view_000.npy", "field descr", "'>f4' is not supported"}},
    {"likelihood_wrong_class_count",
     [](const fs::path& s, fs::path&) { write_likelihood(s, float32_npy(120, 160, 3)); }, 3,
     {"view_000.npy", "field shape", "(120, 160, 3), expected (H, W, 4)"}},
    {"likelihood_nan",
     [](const fs::path& s, fs::path&) {
       write_likelihood(s, float32_npy(120, 160, 4, [](std::vector<float>& v) {
         v[(5 * 160 + 9) * 4 + 2] = std::numeric_limits<float>::quiet_NaN();
       }));
     },
     3, {"view_000.npy", "pixel (x=9, y=5) class 2 is NaN"}},
    {"likelihood_negative",
     [](const fs::path& s, fs::path&) {
       write_likelihood(s, float32_npy(120, 160, 4, [](std::vector<float>& v) { v[(100 * 160 + 30) * 4 + 1] = -0.5f; }));
     },
     3, {"view_000.npy", "pixel (x=30, y=100) class 1 is negative"}},
    {"likelihood_infinite",
     [](const fs::path& s, fs::path&) {
       write_likelihood(s, float32_npy(120, 160, 4, [](std::vector<float>& v) {
         v[(0 * 160 + 159) * 4 + 3] = std::numeric_limits<float>::infinity();
       }));
     },
     3, {"view_000.npy", "pixel (x=159, y=0) class 3 is infinite"}},
    {"likelihood_truncated",
     [](const fs::path& s, fs::path&) {
       std::string b = read_file(s / "likelihoods" / "view_000.npy");
       b.resize(b.size() - 1000);
       write_likelihood(s, b);
     },
     3, {"view_000.npy", "data:", "bytes after the header, expected"}},
    {"likelihood_non_uniform_scale",
     [](const fs::path& s, fs::path&) { write_likelihood(s, float32_npy(120, 100, 4)); }, 3,
     {"view_000.npy", "100x120"}},
    {"likelihood_png_16_bit",
     [](const fs::path& s, fs::path&) {
       fs::remove(s / "likelihoods" / "view_000.npy");
       // A 16-bit label image: no silent conversion to 8-bit labels.
       const cv::Mat labels(120, 160, CV_16UC1, cv::Scalar(2));
       ASSERT_TRUE(cv::imwrite((s / "likelihoods" / "view_000.png").string(), labels));
     },
     3, {"view_000.png", "found a 16-bit grey PNG"}},
    {"likelihood_png_undecodable",
     [](const fs::path& s, fs::path&) {
       fs::remove(s / "likelihoods" / "view_000.npy");
       write_file(s / "likelihoods" / "view_000.png", "\x89PNG\r\n\x1a\n not really");
     },
     3, {"view_000.png", "cannot be decoded as an image"}},
    {"classes_missing", [](const fs::path& s, fs::path&) { fs::remove(s / "classes.txt"); }, 3,
     {"classes.txt", "missing"}},
    {"classes_gap",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 4, set_token(0, "3")); }, 3,
     {"classes.txt:4", "field index", "expected 2"}},
    {"classes_duplicate_index",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 3, set_token(0, "0")); }, 3,
     {"classes.txt:3", "field index", "expected 1"}},
    {"classes_duplicate_name",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 5, set_token(1, "wall")); }, 3,
     {"classes.txt:5", "field name", "duplicate class name"}},
    {"classes_colour_out_of_range",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 3, set_token(3, "300")); }, 3,
     {"classes.txt:3", "field g", "expected an integer 0..255"}},
    {"classes_colour_not_a_number",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 2, set_token(4, "blue")); }, 3,
     {"classes.txt:2", "field b", "expected an integer 0..255"}},
    {"classes_bad_orientation",
     [](const fs::path& s, fs::path&) { edit_line(s / "classes.txt", 2, set_token(5, "sideways")); }, 3,
     {"classes.txt:2", "field orientation"}},
    {"classes_empty", [](const fs::path& s, fs::path&) { write_file(s / "classes.txt", "# nothing\n"); }, 3,
     {"classes.txt", "no class defined"}},
    {"gt_faces_wrong_count",
     [](const fs::path& s, fs::path&) { write_file(s / "gt_faces.txt", "0\n1\n2\n"); }, 3,
     {"gt_faces.txt", "expected", "labels (one per face of the mesh), found 3"}},
    {"gt_faces_label_out_of_range",
     [](const fs::path& s, fs::path&) { edit_line(s / "gt_faces.txt", 10, [](std::string& l) { l = "7"; }); }, 3,
     {"gt_faces.txt:10", "label 7 out of range"}},
    {"gt_image_wrong_size",
     [](const fs::path& s, fs::path&) {
       // 100x60 is not 160x120 scaled by one factor (80x60 would be, and is accepted).
       sml::write_label_png(s / "gt" / "view_001.png", 100, 60, std::vector<std::uint8_t>(100 * 60, 0));
     },
     3, {"view_001.png", "the image is 100x60; expected the size of camera 2"}, Command::evaluate},
    {"output_folder_under_a_file",
     [](const fs::path& s, fs::path& out) { out = s / "classes.txt" / "out"; }, 4,
     {"classes.txt/out", "cannot create the output folder"}},
    {"output_folder_is_a_file",
     [](const fs::path& s, fs::path& out) {
       out = s.parent_path() / (s.filename().string() + "_out_file");
       write_file(out, "x");
     },
     4, {"_out_file", "cannot create the output folder"}},
  };
  return rows;
}

class Bad_input_test : public ::testing::TestWithParam<Bad_input>
{};

/// labels.txt of the untouched scene, for `sml evaluate`.
const fs::path& reference_labels()
{
  static const fs::path labels = [] {
    const fs::path out = scratch_root() / "reference_out";
    const Run_result r = run_sml("--quiet label --scene " + quote(base_scene()) + " --out " + quote(out),
                                 scratch_root() / "reference.err");
    if (r.exit_code != 0) throw std::runtime_error("sml label failed on the base scene: " + r.err);
    return out / "labels.txt";
  }();
  return labels;
}

TEST_P(Bad_input_test, ClearErrorAndNothingLeft)
{
  const Bad_input& row = GetParam();
  const fs::path dir = scratch_root() / row.name;
  const fs::path scene = dir / "scene";
  fs::path out = dir / "out";
  copy_base_scene(scene);
  const fs::path labels = reference_labels();
  row.corrupt(scene, out);
  if (::testing::Test::HasFatalFailure()) return;

  const std::string args =
    row.command == Command::label
      ? "label --scene " + quote(scene) + " --out " + quote(out)
      : "evaluate --scene " + quote(scene) + " --labels " + quote(labels) + " --out " + quote(out);
  const Run_result r = run_sml(args, dir / "stderr.txt");
  EXPECT_EQ(r.exit_code, row.exit_code) << r.err;
  for (const std::string& m : row.messages) EXPECT_NE(r.err.find(m), std::string::npos) << "'" << m << "' not in:\n" << r.err;
  EXPECT_NE(r.err.find("sml: error: "), std::string::npos) << r.err;
  if (fs::is_directory(out)) EXPECT_TRUE(files_under(out).empty()) << "left in " << out << ": " << files_under(out)[0];
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Rows, Bad_input_test, ::testing::ValuesIn(bad_inputs()),
                         [](const ::testing::TestParamInfo<Bad_input>& info) { return std::string(info.param.name); });

// Inputs that are odd but valid: sml accepts them and says what it did.

TEST(Odd_input, ScaledQuaternionIsNormalised)
{
  const fs::path dir = scratch_root() / "scaled_quaternion";
  copy_base_scene(dir / "scene");
  const fs::path labels = reference_labels();
  // Multiply image 1's quaternion by 3 (exactly representable digits are not needed: it is normalised).
  edit_line(dir / "scene" / "sparse" / "images.txt", 5, [](std::string& l) {
    std::istringstream in(l);
    std::vector<std::string> tok;
    for (std::string t; in >> t;) tok.push_back(t);
    for (int k = 1; k <= 4; ++k) {
      std::ostringstream v;
      v.precision(17);
      v << 3.0 * std::stod(tok[k]);
      tok[k] = v.str();
    }
    l.clear();
    for (std::size_t i = 0; i < tok.size(); ++i) l += (i ? " " : "") + tok[i];
  });
  const Run_result r = run_sml("label --scene " + quote(dir / "scene") + " --out " + quote(dir / "out"), dir / "err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Normalising 3q is not bit-exact with q, but no facet changes its label on this scene.
  EXPECT_EQ(read_file(dir / "out" / "labels.txt"), read_file(labels));
  fs::remove_all(dir);
}

TEST(Odd_input, ViewThatSeesNothingIsSkippedWithAWarning)
{
  const fs::path dir = scratch_root() / "blind_view";
  copy_base_scene(dir / "scene");
  // Turn image 2 around: identity rotation, translated so that the whole mesh is behind it.
  edit_line(dir / "scene" / "sparse" / "images.txt", 7, [](std::string& l) {
    l = "2 1 0 0 0 0 0 -1000000 2 view_001.jpg";
  });
  const Run_result r = run_sml("label --scene " + quote(dir / "scene") + " --out " + quote(dir / "out"), dir / "err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: view 'view_001.jpg'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sees none of the mesh"), std::string::npos) << r.err;
  const std::string report = read_file(dir / "out" / "report.json");
  EXPECT_NE(report.find("\"warnings\""), std::string::npos);
  EXPECT_NE(report.find("view 'view_001.jpg' (image 2) sees none of the mesh"), std::string::npos) << report;
  fs::remove_all(dir);
}

} // namespace

namespace {

TEST(Memory_limit, JobOverTheBoundFailsEarlyWithExitCode5)
{
  using namespace sml_test;
  const fs::path dir = scratch_root() / "max_memory";
  fs::create_directories(dir);
  const Run_result r = run_sml("label --max-memory 8M --scene " + quote(base_scene()) + " --out " + quote(dir / "out"),
                               dir / "err");
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("mesh.ply: this job needs about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than --max-memory 8 MiB"), std::string::npos) << r.err;
  EXPECT_TRUE(files_under(dir / "out").empty());
  // The estimate of this 5k-face scene (~74 MiB with headroom) fits in 1G.
  const Run_result ok = run_sml("--quiet label --max-memory 1G --scene " + quote(base_scene()) + " --out " +
                                  quote(dir / "out"), dir / "err");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // A tiled run is checked again once its tiles are known: with a halo that
  // makes every region the whole scene, two threads hold twice its faces in
  // regions, over a bound that the untiled estimate fits.
  const Run_result untiled = run_sml("--threads 2 label --max-memory 1 --scene " + quote(base_scene()) + " --out " +
                                       quote(dir / "out"), dir / "err");
  ASSERT_EQ(untiled.exit_code, 5) << untiled.err;
  const std::size_t at = untiled.err.find("needs about ");
  ASSERT_NE(at, std::string::npos) << untiled.err;
  const double untiled_mib = std::stod(untiled.err.substr(at + 12));
  // Just above the untiled estimate (printed to 3 digits: within 0.05 MiB here),
  // well below the tiled one (1.7 MiB more for this scene's 5k faces).
  const std::string bound = std::to_string(std::llround((untiled_mib + 0.2) * 1024)) + "K";
  const Run_result fits = run_sml("--quiet --threads 2 label --max-memory " + bound + " --scene " +
                                    quote(base_scene()) + " --out " + quote(dir / "out"), dir / "err");
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
  fs::remove_all(dir / "out");
  const Run_result tiled = run_sml("--threads 2 label --max-memory " + bound + " --tile-size 1 --halo 1000 --scene " +
                                     quote(base_scene()) + " --out " + quote(dir / "out"), dir / "err");
  EXPECT_EQ(tiled.exit_code, 5) << tiled.err;
  EXPECT_NE(tiled.err.find("tiles, halo 1000, largest region"), std::string::npos) << tiled.err;
  EXPECT_NE(tiled.err.find("more than --max-memory"), std::string::npos) << tiled.err;
  EXPECT_TRUE(files_under(dir / "out").empty());
  const Run_result bad = run_sml("label --max-memory 12Q --scene " + quote(base_scene()) + " --out " +
                                   quote(dir / "bad"), dir / "err");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--max-memory"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

// Outputs are a set (tests Output_set.*): when one of them cannot be put in
// place, none is, and an older run's files stay as they were.

/// Every entry directly in `dir`, sorted, for "no staging folder left" checks;
/// not sml's .sml-current and .sml-sets, which must hold the current set only.
std::vector<std::string> entries_in(const fs::path& dir)
{
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != ".sml-current" && name != ".sml-sets") names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  if (fs::is_directory(dir / ".sml-sets")) {
    std::error_code ec;
    const std::string current = fs::read_symlink(dir / ".sml-current", ec).filename().string();
    for (const auto& e : fs::directory_iterator(dir / ".sml-sets")) {
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(name == ".lock" || name == current || name == current + ".lock") << "left in .sml-sets: " << name;
    }
  }
  return names;
}

TEST(Output_set, LabelWritesEveryOutputOrNone)
{
  const fs::path dir = scratch_root() / "output_set_label", out = dir / "out";
  copy_base_scene(dir / "scene");
  fs::create_directories(out / "labels.txt");
  write_file(out / "labels.txt" / "keep", "x");   // labels.txt cannot replace a folder
  write_file(out / "labeled.ply", "an older run's");
  const std::string args = "label --scene " + quote(dir / "scene") + " --out " + quote(out);
  Run_result r = run_sml(args, dir / "err");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("labels.txt: is a folder; expected a file (or nothing) to replace"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(out / "labeled.ply"), "an older run's");
  EXPECT_EQ(entries_in(out), (std::vector<std::string>{"labeled.ply", "labels.txt"}));
  EXPECT_EQ(entries_in(out / "labels.txt"), std::vector<std::string>{"keep"});

  fs::remove_all(out / "labels.txt");
  r = run_sml(args, dir / "err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(entries_in(out),
            (std::vector<std::string>{"labeled.mtl", "labeled.obj", "labeled.ply", "labels.txt", "report.json"}));
  EXPECT_NE(read_file(out / "labeled.ply"), "an older run's");
  EXPECT_EQ(read_file(out / "labels.txt"), read_file(reference_labels()));
  fs::remove_all(dir);
}

TEST(Output_set, EvaluateWritesEveryOutputOrNone)
{
  const fs::path dir = scratch_root() / "output_set_evaluate", out = dir / "out";
  copy_base_scene(dir / "scene");
  fs::create_directories(out / "evaluation.txt");
  write_file(out / "evaluation.txt" / "keep", "x");
  const std::string args =
    "evaluate --scene " + quote(dir / "scene") + " --labels " + quote(reference_labels()) + " --out " + quote(out);
  Run_result r = run_sml(args, dir / "err");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("evaluation.txt: is a folder"), std::string::npos) << r.err;
  EXPECT_EQ(entries_in(out), std::vector<std::string>{"evaluation.txt"});   // no image, no evaluation.json

  fs::remove_all(out / "evaluation.txt");
  r = run_sml(args, dir / "err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(entries_in(out), (std::vector<std::string>{"evaluation.json", "evaluation.txt", "view_000_eval.png",
                                                       "view_001_eval.png"}));
  // The report names the images where they are, not where they were staged.
  const std::string json = read_file(out / "evaluation.json");
  EXPECT_NE(json.find((out / "view_000_eval.png").string()), std::string::npos) << json;
  EXPECT_EQ(json.find(".sml-staging"), std::string::npos) << json;
  fs::remove_all(dir);
}

TEST(Output_set, SynthWritesTheWholeSceneOrNothing)
{
  const fs::path dir = scratch_root() / "output_set_synth", out = dir / "scene";
  fs::remove_all(dir);
  fs::create_directories(out);
  write_file(out / "sparse", "a file where the synthesizer puts a folder");
  const std::string args =
    "synth --preset street --faces 2000 --views 2 --width 80 --height 60 --out " + quote(out);
  Run_result r = run_sml(args, dir / "err");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("sparse: is not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(entries_in(out), std::vector<std::string>{"sparse"});

  fs::remove(out / "sparse");
  r = run_sml(args, dir / "err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"classes.txt", "mesh.ply", "sparse", "likelihoods", "gt", "synth.json"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  for (const std::string& e : entries_in(out)) EXPECT_EQ(e.rfind(".sml-staging", 0), std::string::npos) << e;
  fs::remove_all(dir);
}

} // namespace

} // namespace sml_bad_input_test
