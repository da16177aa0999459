// SPDX-License-Identifier: GPL-3.0-or-later
// Every COLMAP camera model through the text and binary models: written and
// read back with its parameters bit for bit, and the errors of bad cameras
// (unknown model name or id, wrong parameter count, non-finite or out of range
// parameters) naming the file, the line or the camera, and what was expected.
#include "io/io_test_util.h"

#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_camera_models_io_test {

namespace {

using sml::Camera;
using sml::Camera_model;
using sml::View;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;
using sml_test::write_text;

std::uint64_t bits(double x)
{
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// One view per model, parameters that do not print short (thirds, tiny and
// huge magnitudes, negative zero), camera ids that are not their model ids.
std::vector<View> views_of_every_model()
{
  std::vector<View> views;
  for (const Camera_model m : sml::camera_models()) {
    View v;
    v.image_id = 100 + int(views.size());
    v.camera.id = 40 - int(views.size());
    v.camera.model = m;
    v.camera.width = 640 + int(views.size());
    v.camera.height = 480;
    const int n = sml::camera_model_num_params(m);
    for (int k = 0; k < n; ++k) v.camera.params.push_back(k == 0 ? 512.0 / 3.0 : std::pow(-1.0, k) * (k + 0.1) / 7.0);
    v.camera.params[1] += 1e-13;
    if (n > 5) v.camera.params[5] = 1.2345678901234567e-300;
    if (n > 6) v.camera.params[6] = -0.0;
    if (n > 4) v.camera.params[n - 1] = std::nextafter(0.25, 1.0);
    if (m == Camera_model::fov) v.camera.params[4] = std::nextafter(0.9, 0.0); // omega in (-pi, pi)
    if (m == Camera_model::pinhole || m == Camera_model::opencv || m == Camera_model::opencv_fisheye ||
        m == Camera_model::full_opencv || m == Camera_model::fov || m == Camera_model::thin_prism_fisheye)
      v.camera.params[1] = 515.0 / 3.0; // fy must be a positive focal length
    v.name = "sub/" + std::string(sml::camera_model_name(m)) + ".jpg";
    v.stem = "sub/" + std::string(sml::camera_model_name(m));
    v.pose = sml::pose_from_colmap(0.9, 0.1 * double(views.size()), -0.2, 0.3, Eigen::Vector3d(1, -2, 3));
    views.push_back(v);
  }
  return views;
}

void expect_same_cameras(const std::vector<View>& read, const std::vector<View>& written, const char* how)
{
  ASSERT_EQ(read.size(), written.size()) << how;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const Camera &a = read[i].camera, &b = written[i].camera;
    const std::string name = std::string(how) + ", " + sml::camera_model_name(b.model);
    EXPECT_EQ(a.model, b.model) << name;
    EXPECT_EQ(a.id, b.id) << name;
    EXPECT_EQ(a.width, b.width) << name;
    EXPECT_EQ(a.height, b.height) << name;
    ASSERT_EQ(a.params.size(), b.params.size()) << name;
    for (std::size_t k = 0; k < a.params.size(); ++k)
      EXPECT_EQ(bits(a.params[k]), bits(b.params[k])) << name << ", params[" << k << "] " << a.params[k] << " vs "
                                                      << b.params[k];
    EXPECT_EQ(read[i].name, written[i].name);
  }
}

TEST(Colmap_camera_models, TextRoundTripOfEveryModelIsBitForBit)
{
  Scratch_dir dir;
  const std::vector<View> views = views_of_every_model();
  ASSERT_EQ(views.size(), 11u);
  sml::write_colmap_text(dir / "sparse", views);
  const std::string text = sml_test::read_text(dir / "sparse/cameras.txt");
  for (const char* name : {"OPENCV_FISHEYE", "FULL_OPENCV", "FOV", "SIMPLE_RADIAL_FISHEYE", "RADIAL_FISHEYE",
                           "THIN_PRISM_FISHEYE"})
    EXPECT_NE(text.find(std::string(" ") + name + " "), std::string::npos) << name << " not in\n" << text;
  expect_same_cameras(sml::read_colmap_text(dir / "sparse/cameras.txt", dir / "sparse/images.txt"), views, "text");
}

TEST(Colmap_camera_models, BinaryRoundTripOfEveryModelIsBitForBit)
{
  Scratch_dir dir;
  const std::vector<View> views = views_of_every_model();
  sml::write_colmap_binary(dir / "sparse", views);
  expect_same_cameras(sml::read_colmap_binary(dir / "sparse/cameras.bin", dir / "sparse/images.bin"), views, "binary");
  // The model id in the file is COLMAP's: the record of camera 40 - i holds id i.
  const std::string bin = sml_test::read_text(dir / "sparse/cameras.bin");
  std::size_t at = 8;
  for (std::size_t i = 0; i < views.size(); ++i) { // in the order of the camera ids
    std::int32_t id, model;
    std::memcpy(&id, bin.data() + at, 4);
    std::memcpy(&model, bin.data() + at + 4, 4);
    Camera_model m;
    ASSERT_TRUE(sml::camera_model_from_id(model, m));
    EXPECT_EQ(model, 40 - id) << "camera " << id;
    at += 24 + 8 * std::size_t(sml::camera_model_num_params(m));
  }
  EXPECT_EQ(at, bin.size());
  // Text to binary and back: the same cameras.
  sml::write_colmap_text(dir / "text", sml::read_colmap_binary(dir / "sparse/cameras.bin", dir / "sparse/images.bin"));
  expect_same_cameras(sml::read_colmap_text(dir / "text/cameras.txt", dir / "text/images.txt"), views, "binary, text");
}

// A scene's sparse folder with one image on camera 3, whose line is `camera`.
struct Text_model
{
  Scratch_dir dir;
  std::filesystem::path cameras = dir / "cameras.txt", images = dir / "images.txt";
  explicit Text_model(const std::string& camera)
  {
    write_text(cameras, "# one camera\n" + camera + "\n");
    write_text(images, "1 1 0 0 0 0 0 0 3 a.jpg\n\n");
  }
  void read() const { sml::read_colmap_text(cameras, images); }
};

TEST(Colmap_camera_models, TextErrorsNameTheLineTheFieldAndWhatWasExpected)
{
  expect_input_error([] { Text_model("3 FISHEYE_624 640 480 300 300 320 240 0 0 0 0").read(); },
                     {"cameras.txt:2:", "field MODEL", "unknown camera model 'FISHEYE_624'",
                      "expected SIMPLE_PINHOLE, PINHOLE,", "FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE or THIN_PRISM_FISHEYE"});
  expect_input_error([] { Text_model("3 fov 640 480 300 300 320 240 0.9").read(); },
                     {"cameras.txt:2:", "unknown camera model 'fov'"});
  expect_input_error([] { Text_model("3 FOV 640 480 300 300 320 240").read(); },
                     {"cameras.txt:2:", "field PARAMS", "model FOV has 5 parameters, found 4",
                      "expected fx, fy, cx, cy, omega"});
  expect_input_error([] { Text_model("3 THIN_PRISM_FISHEYE 640 480 300 300 320 240 0 0 0 0 0 0 0 0 0").read(); },
                     {"cameras.txt:2:", "model THIN_PRISM_FISHEYE has 12 parameters, found 13",
                      "expected fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"});
  expect_input_error([] { Text_model("3 SIMPLE_RADIAL_FISHEYE 640 480 300 320 240").read(); },
                     {"cameras.txt:2:", "model SIMPLE_RADIAL_FISHEYE has 4 parameters, found 3", "expected f, cx, cy, k"});
  expect_input_error([] { Text_model("3 FULL_OPENCV 640 480 300 300 320 240 0 0 0 0 0 0 inf 0").read(); },
                     {"cameras.txt:2:", "field PARAMS[10]: expected a finite number, found 'inf'"});
  expect_input_error([] { Text_model("3 OPENCV_FISHEYE 640 480 300 300 320 240 0.1 nan 0 0").read(); },
                     {"cameras.txt:2:", "field PARAMS[5]: expected a finite number, found 'nan'"});
  expect_input_error([] { Text_model("3 RADIAL_FISHEYE 640 480 -300 320 240 0 0").read(); },
                     {"cameras.txt:2:", "field PARAMS: focal length must be positive"});
  expect_input_error([] { Text_model("3 FOV 640 480 300 300 320 240 3.5").read(); },
                     {"cameras.txt:2:", "field PARAMS[4]: FOV omega must be in (-pi, pi) radians, found 3.5"});
  // The same lines with the right counts and values are read.
  Text_model("3 FOV 640 480 300 300 320 240 -0.9").read();
  Text_model("3 THIN_PRISM_FISHEYE 640 480 300 300 320 240 0 0 0 0 0 0 0 0").read();
}

template <typename T>
void append(std::string& s, T value)
{
  s.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// cameras.bin with one camera 3 of model id `model` and `params`.
std::string camera_bin(std::int32_t model, const std::vector<double>& params)
{
  std::string s;
  append(s, std::uint64_t(1));
  append(s, std::int32_t(3));
  append(s, model);
  append(s, std::uint64_t(640));
  append(s, std::uint64_t(480));
  for (double p : params) append(s, p);
  return s;
}

struct Binary_model
{
  Scratch_dir dir;
  std::filesystem::path cameras = dir / "cameras.bin", images = dir / "images.bin";
  Binary_model(std::int32_t model, const std::vector<double>& params)
  {
    write_text(cameras, camera_bin(model, params));
    std::string s;
    append(s, std::uint64_t(1));
    append(s, std::int32_t(1));
    for (double q : {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}) append(s, q);
    append(s, std::int32_t(3));
    s += std::string("a.jpg") + '\0';
    append(s, std::uint64_t(0));
    write_text(images, s);
  }
  void read() const { sml::read_colmap_binary(cameras, images); }
};

TEST(Colmap_camera_models, BinaryErrorsNameTheCameraTheFieldAndWhatWasExpected)
{
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  expect_input_error([] { Binary_model(12, {300, 320, 240, 0}).read(); },
                     {"cameras.bin", "camera record 1 (camera_id 3)", "field model_id: unsupported model id 12",
                      "expected 0 SIMPLE_PINHOLE, 1 PINHOLE,", "9 RADIAL_FISHEYE or 10 THIN_PRISM_FISHEYE"});
  expect_input_error([] { Binary_model(-1, {300, 320, 240}).read(); }, {"camera_id 3", "unsupported model id -1"});
  expect_input_error([&] { Binary_model(5, {300, 300, 320, 240, 0.1, nan, 0, 0}).read(); },
                     {"cameras.bin", "camera record 1 (camera_id 3), field params[5]: not a finite number"});
  expect_input_error([&] { Binary_model(10, {300, 300, 320, 240, 0, 0, 0, 0, 0, 0, 0, inf}).read(); },
                     {"camera_id 3", "field params[11]: not a finite number"});
  expect_input_error([] { Binary_model(7, {300, 300, 320, 240, -4}).read(); },
                     {"cameras.bin", "camera record 1 (camera_id 3), field params[4]: FOV omega must be in (-pi, pi) radians, found -4"});
  expect_input_error([] { Binary_model(8, {0, 320, 240, 0}).read(); },
                     {"camera_id 3", "focal length must be positive"});
  // A binary camera has as many parameters as its model: FULL_OPENCV (6) with
  // only OPENCV's 8 runs out of file; FOV (7) with 8 leaves 3 doubles over.
  expect_input_error([] { Binary_model(6, {300, 300, 320, 240, 0, 0, 0, 0}).read(); },
                     {"cameras.bin", "camera record 1, field params[8]", "truncated"});
  expect_input_error([] { Binary_model(7, {300, 300, 320, 240, 0.9, 0, 0, 0}).read(); },
                     {"cameras.bin", "24 bytes after the 1 cameras announced"});
  Binary_model(7, {300, 300, 320, 240, 0.9}).read();
  Binary_model(9, {300, 320, 240, 0.01, -0.001}).read();
}

} // namespace

} // namespace sml_camera_models_io_test
