// SPDX-License-Identifier: GPL-3.0-or-later
// The camera models through the real `sml label`: a synthesized scene's
// PINHOLE cameras rewritten as other models with the same focal lengths and
// centre. A distortion-free FULL_OPENCV (or OPENCV, or FOV with omega 0) is
// COLMAP's pinhole and gives PINHOLE's labels bit for bit, from the text and
// the binary model, with both visibility backends. A fisheye model with zero
// coefficients is not the pinhole in COLMAP (it is equidistant, radius
// f * theta): its labels differ from PINHOLE's, and every fisheye model with
// zero coefficients gives the same labels. Bad cameras exit with 3, naming
// the file and line (text) or the camera (binary) and what was expected.
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_camera_models_program_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;
using sml_test::write_text;

struct Pinhole_line
{
  std::string id, width, height, fx, fy, cx, cy;
};

class Camera_models_program : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("camera_models." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    const Run_result r = run_sml("-q synth --preset street --faces 5000 --views 2 --width 160 --height 120 --out " +
                                   quoted(*root / "scene"),
                                 *root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }

  // The PINHOLE lines of the synthesized cameras.txt.
  static std::vector<Pinhole_line> pinhole_lines()
  {
    std::vector<Pinhole_line> lines;
    std::istringstream in(read_text(*root / "scene/sparse/cameras.txt"));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream l(line);
      Pinhole_line p;
      std::string model;
      l >> p.id >> model >> p.width >> p.height >> p.fx >> p.fy >> p.cx >> p.cy;
      EXPECT_EQ(model, "PINHOLE") << line;
      lines.push_back(p);
    }
    return lines;
  }

  // A copy of the scene whose cameras.txt says `make(line)` for each camera.
  static fs::path scene_with(const std::string& name, const std::function<std::string(const Pinhole_line&)>& make)
  {
    const fs::path dir = *root / name;
    fs::remove_all(dir);
    fs::copy(*root / "scene", dir, fs::copy_options::recursive);
    std::string text = "# " + name + "\n";
    for (const Pinhole_line& p : pinhole_lines()) text += make(p) + "\n";
    write_text(dir / "sparse/cameras.txt", text);
    return dir;
  }

  // labels.txt of `sml label` on `scene`.
  static std::string labels_of(const fs::path& scene, const std::string& options = "")
  {
    const fs::path out = scene.string() + ".out" + std::to_string(runs++);
    const Run_result r = run_sml("-q label --scene " + quoted(scene) + " --out " + quoted(out) + " " + options, *root);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_text(out / "labels.txt");
  }

  static fs::path* root;
  static int runs;
};
fs::path* Camera_models_program::root = nullptr;
int Camera_models_program::runs = 0;

std::string head(const Pinhole_line& p, const char* model)
{
  return p.id + " " + model + " " + p.width + " " + p.height;
}

TEST_F(Camera_models_program, DistortionFreeFullOpencvGivesPinholesLabelsBitForBit)
{
  const std::vector<Pinhole_line> lines = pinhole_lines();
  ASSERT_EQ(lines.size(), 2u);
  const std::string pinhole = labels_of(*root / "scene");
  ASSERT_FALSE(pinhole.empty());
  const fs::path full = scene_with("full_opencv", [](const Pinhole_line& p) {
    return head(p, "FULL_OPENCV") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy + " 0 0 0 0 0 0 0 0";
  });
  EXPECT_EQ(labels_of(full), pinhole) << "FULL_OPENCV without distortion";
  const fs::path opencv = scene_with("opencv", [](const Pinhole_line& p) {
    return head(p, "OPENCV") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy + " 0 0 0 0";
  });
  EXPECT_EQ(labels_of(opencv), pinhole) << "OPENCV without distortion";
  const fs::path fov = scene_with("fov0", [](const Pinhole_line& p) {
    return head(p, "FOV") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy + " 0";
  });
  EXPECT_EQ(labels_of(fov), pinhole) << "FOV with omega 0";

  // The ray caster too.
  EXPECT_EQ(labels_of(full, "--visibility ray-cast"), labels_of(*root / "scene", "--visibility ray-cast"));

  // The same FULL_OPENCV cameras from cameras.bin.
  const std::vector<sml::View> views =
    sml::read_colmap_text(full / "sparse/cameras.txt", full / "sparse/images.txt");
  fs::remove(full / "sparse/cameras.txt");
  fs::remove(full / "sparse/images.txt");
  sml::write_colmap_binary(full / "sparse", views);
  EXPECT_EQ(labels_of(full), pinhole) << "FULL_OPENCV from cameras.bin";
}

TEST_F(Camera_models_program, FisheyeWithoutDistortionIsEquidistantNotPinhole)
{
  const std::string pinhole = labels_of(*root / "scene");
  const fs::path opencv_fisheye = scene_with("opencv_fisheye", [](const Pinhole_line& p) {
    return head(p, "OPENCV_FISHEYE") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy + " 0 0 0 0";
  });
  const std::string fisheye = labels_of(opencv_fisheye);
  ASSERT_EQ(fisheye.size(), pinhole.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < fisheye.size(); ++i) differ += fisheye[i] != pinhole[i];
  std::printf("  OPENCV_FISHEYE (k = 0) against PINHOLE: %zu of %zu characters of labels.txt differ\n", differ,
              fisheye.size());
  EXPECT_GT(differ, 0u) << "COLMAP's fisheye with zero coefficients is equidistant, not the pinhole";
  // Every equidistant model, the same labels.
  const fs::path thin = scene_with("thin_prism", [](const Pinhole_line& p) {
    return head(p, "THIN_PRISM_FISHEYE") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy + " 0 0 0 0 0 0 0 0";
  });
  EXPECT_EQ(labels_of(thin), fisheye) << "THIN_PRISM_FISHEYE, zero coefficients";
  for (const Pinhole_line& p : pinhole_lines()) ASSERT_EQ(p.fx, p.fy) << "one focal length expected";
  const fs::path radial = scene_with("radial_fisheye", [](const Pinhole_line& p) {
    return head(p, "RADIAL_FISHEYE") + " " + p.fx + " " + p.cx + " " + p.cy + " 0 0";
  });
  EXPECT_EQ(labels_of(radial), fisheye) << "RADIAL_FISHEYE, zero coefficients";
}

// `sml label` on `scene` exits with 3, says every one of `parts`, writes no labels.
void expect_bad_input(const fs::path& scene, const fs::path& scratch, const std::vector<std::string>& parts)
{
  const fs::path out = scene.string() + ".bad";
  const Run_result r = run_sml("label --scene " + quoted(scene) + " --out " + quoted(out), scratch);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string& p : parts) EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' not in: " << r.output;
  EXPECT_FALSE(fs::exists(out / "labels.txt"));
}

TEST_F(Camera_models_program, BadCamerasExitWith3NamingTheFileTheLineOrCameraAndWhatWasExpected)
{
  const auto one_bad = [](const std::string& name, const std::string& bad) {
    bool first = true;
    return scene_with(name, [&](const Pinhole_line& p) {
      const std::string line = first ? p.id + " " + bad : head(p, "PINHOLE") + " " + p.fx + " " + p.fy + " " + p.cx + " " + p.cy;
      first = false;
      return line;
    });
  };
  // cameras.txt: line 1 is the comment, the first camera is line 2.
  expect_bad_input(one_bad("unknown_model", "FISHEYE_624 160 120 100 100 80 60 0 0 0 0"), *root,
                   {"sparse/cameras.txt:2: field MODEL: unknown camera model 'FISHEYE_624', expected SIMPLE_PINHOLE,",
                    "RADIAL_FISHEYE or THIN_PRISM_FISHEYE"});
  expect_bad_input(one_bad("fov_count", "FOV 160 120 100 100 80 60"), *root,
                   {"sparse/cameras.txt:2: field PARAMS: model FOV has 5 parameters, found 4; expected fx, fy, cx, cy, omega"});
  expect_bad_input(one_bad("full_opencv_inf", "FULL_OPENCV 160 120 100 100 80 60 0 0 0 0 0 0 inf 0"), *root,
                   {"sparse/cameras.txt:2: field PARAMS[10]: expected a finite number, found 'inf'"});
  expect_bad_input(one_bad("fov_omega", "FOV 160 120 100 100 80 60 3.5"), *root,
                   {"sparse/cameras.txt:2: field PARAMS[4]: FOV omega must be in (-pi, pi) radians, found 3.5"});

  // cameras.bin: the first camera's model id (bytes 12..15) set to 12, then a NaN parameter.
  const fs::path bin = one_bad("binary", "OPENCV_FISHEYE 160 120 100 100 80 60 0.01 0 0 0");
  const std::vector<sml::View> views = sml::read_colmap_text(bin / "sparse/cameras.txt", bin / "sparse/images.txt");
  fs::remove(bin / "sparse/cameras.txt");
  fs::remove(bin / "sparse/images.txt");
  sml::write_colmap_binary(bin / "sparse", views);
  const std::string good = read_text(bin / "sparse/cameras.bin");
  std::int32_t first_id;
  std::memcpy(&first_id, good.data() + 8, 4);
  const std::string camera = "(camera_id " + std::to_string(first_id) + ")";
  std::string bad = good;
  const std::int32_t twelve = 12;
  std::memcpy(&bad[12], &twelve, 4);
  write_text(bin / "sparse/cameras.bin", bad);
  expect_bad_input(bin, *root,
                   {"sparse/cameras.bin: byte", "camera record 1 " + camera + ", field model_id: unsupported model id 12",
                    "expected 0 SIMPLE_PINHOLE,", "10 THIN_PRISM_FISHEYE"});
  bad = good;
  std::int32_t model;
  std::memcpy(&model, good.data() + 12, 4);
  ASSERT_EQ(model, first_id == std::stoi(pinhole_lines()[0].id) ? 5 : 1);
  const double nan = std::nan("");
  std::memcpy(&bad[8 + 24 + 8 * 5], &nan, 8); // params[5]
  write_text(bin / "sparse/cameras.bin", bad);
  expect_bad_input(bin, *root, {"sparse/cameras.bin: byte", "camera record 1 " + camera + ", field params[5]: not a finite number"});
}

} // namespace

} // namespace sml_camera_models_program_test
