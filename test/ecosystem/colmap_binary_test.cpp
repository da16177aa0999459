// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP binary models: round trip, agreement with the text model, the choice
// of model in read_scene, and the errors of malformed files.
#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

#include <cstring>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_colmap_binary_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;

namespace {

std::vector<View> sample_views()
{
  std::vector<View> views = read_colmap_text(sml_test::tiny_scene() / "sparse/cameras.txt",
                                             sml_test::tiny_scene() / "sparse/images.txt");
  View extra = views[0];
  extra.image_id = 9;
  extra.name = "deep/er/name with blank.jpeg";
  extra.stem = "deep/er/name with blank";
  extra.camera.id = 4;
  extra.camera.model = Camera_model::opencv;
  extra.camera.params = {1000.5, 1001.25, 800.125, 600.0625, -0.1, 0.01, 1e-4, -2e-4};
  extra.pose = pose_from_colmap(0.1, 0.7, -0.3, 0.2, Eigen::Vector3d(1.0 / 3, -2e5, 7.25));
  views.push_back(extra);
  return views;
}

void expect_same_views(const std::vector<View>& a, const std::vector<View>& b, double t_tolerance = 0.0)
{
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].image_id, b[i].image_id);
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].stem, b[i].stem);
    EXPECT_EQ(a[i].camera.id, b[i].camera.id);
    EXPECT_EQ(a[i].camera.model, b[i].camera.model);
    EXPECT_EQ(a[i].camera.width, b[i].camera.width);
    EXPECT_EQ(a[i].camera.height, b[i].camera.height);
    EXPECT_EQ(a[i].camera.params, b[i].camera.params);
    EXPECT_LT((a[i].pose.R - b[i].pose.R).norm(), 1e-14);
    EXPECT_LE((a[i].pose.t - b[i].pose.t).norm(), t_tolerance);
  }
}

template <typename T>
void append(std::string& s, T v)
{
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// One PINHOLE camera 640x480, written by hand (not by our writer).
std::string one_camera_bin(std::int32_t id, std::int32_t model)
{
  std::string s;
  append(s, std::uint64_t(1));
  append(s, id);
  append(s, model);
  append(s, std::uint64_t(640));
  append(s, std::uint64_t(480));
  for (double p : {500.0, 501.0, 320.0, 240.0}) append(s, p);
  return s;
}

// One image with two 2D points.
std::string one_image_bin(std::int32_t camera_id, const std::string& name)
{
  std::string s;
  append(s, std::uint64_t(1));
  append(s, std::int32_t(7));
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.5, -1.5, 2.0}) append(s, v);
  append(s, camera_id);
  s.append(name);
  s.push_back('\0');
  append(s, std::uint64_t(2));
  for (int k = 0; k < 2; ++k) {
    append(s, 10.5 * k);
    append(s, 3.25);
    append(s, std::int64_t(k == 0 ? -1 : 42));
  }
  return s;
}

} // namespace

TEST(Colmap_binary, WriteThenReadGivesTheSameViews)
{
  Scratch_dir dir;
  const std::vector<View> views = sample_views();
  write_colmap_binary(dir / "sparse", views);
  expect_same_views(read_colmap_binary(dir / "sparse/cameras.bin", dir / "sparse/images.bin"), views);
}

TEST(Colmap_binary, HandWrittenFileWithPointsIsRead)
{
  Scratch_dir dir;
  sml_test::write_text(dir / "cameras.bin", one_camera_bin(3, 1));
  sml_test::write_text(dir / "images.bin", one_image_bin(3, "sub/dir/a.jpg"));
  const std::vector<View> v = read_colmap_binary(dir / "cameras.bin", dir / "images.bin");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].image_id, 7);
  EXPECT_EQ(v[0].name, "sub/dir/a.jpg");
  EXPECT_EQ(v[0].stem, "sub/dir/a");
  EXPECT_EQ(v[0].camera.model, Camera_model::pinhole);
  EXPECT_EQ(v[0].camera.width, 640);
  EXPECT_EQ(v[0].camera.params, (std::vector<double>{500.0, 501.0, 320.0, 240.0}));
  EXPECT_EQ(v[0].pose.R, Eigen::Matrix3d::Identity());
  EXPECT_EQ(v[0].pose.t, Eigen::Vector3d(0.5, -1.5, 2.0));
}

TEST(Colmap_binary, TextAndBinaryOfTheSameModelAgree)
{
  Scratch_dir dir;
  const std::vector<View> views = sample_views();
  write_colmap_binary(dir / "bin", views);
  write_colmap_text(dir / "txt", views);
  expect_same_views(read_colmap_model(dir / "bin"), read_colmap_model(dir / "txt"));
}

TEST(Colmap_binary, SceneWithOnlyABinaryModelOrAnotherSparseFolder)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  const Scene text = read_scene(dir.path());
  const std::vector<View> views = read_colmap_model(dir / "sparse");
  std::filesystem::remove(dir / "sparse/cameras.txt");
  std::filesystem::remove(dir / "sparse/images.txt");
  expect_input_error([&] { read_scene(dir.path()); }, {"sparse", "no COLMAP model", "cameras.bin"});
  write_colmap_binary(dir / "sparse", views);
  const Scene binary = read_scene(dir.path());
  // The recentred translations t + R origin differ by the rounding of R through the quaternion.
  expect_same_views(binary.views, text.views, 1e-12);
  EXPECT_EQ(binary.views[0].likelihood_path, text.views[0].likelihood_path);

  // Scene_read_options::sparse_dir (sml label --cameras): another folder wins over sparse/.
  std::vector<View> moved = views;
  for (View& v : moved) v.pose.t += Eigen::Vector3d(1, 0, 0);
  write_colmap_binary(dir / "other_model", moved);
  Scene_read_options options;
  options.sparse_dir = dir / "other_model";
  const Scene other = read_scene(dir.path(), options);
  ASSERT_EQ(other.views.size(), text.views.size());
  EXPECT_NE(other.views[0].pose.t, text.views[0].pose.t);
}

TEST(Colmap_binary, ErrorsNameTheFileTheRecordAndTheField)
{
  Scratch_dir dir;
  const auto cams = dir / "cameras.bin", imgs = dir / "images.bin";
  sml_test::write_text(cams, one_camera_bin(3, 11)); // RAD_TAN_THIN_PRISM_FISHEYE: not supported
  sml_test::write_text(imgs, one_image_bin(3, "a.jpg"));
  expect_input_error([&] { read_colmap_binary(cams, imgs); },
                     {"cameras.bin", "camera record 1", "model_id", "unsupported model id 11"});

  sml_test::write_text(cams, one_camera_bin(3, 1).substr(0, 40));
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"cameras.bin", "truncated"});

  sml_test::write_text(cams, one_camera_bin(3, 1) + "x");
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"cameras.bin", "1 bytes after the 1 cameras"});

  sml_test::write_text(cams, one_camera_bin(3, 1));
  sml_test::write_text(imgs, one_image_bin(5, "a.jpg"));
  expect_input_error([&] { read_colmap_binary(cams, imgs); },
                     {"images.bin", "image record 1 (image_id 7)", "camera_id", "unknown camera 5"});

  std::string points_cut = one_image_bin(3, "a.jpg");
  points_cut.resize(points_cut.size() - 10);
  sml_test::write_text(imgs, points_cut);
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"images.bin", "num_points2D", "do not fit"});

  std::string no_nul = one_image_bin(3, "a_rather_long_name_that_is_cut.jpg");
  no_nul.resize(8 + 4 + 56 + 4 + 30);
  sml_test::write_text(imgs, no_nul);
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"images.bin", "field name", "truncated"});

  std::string huge;
  append(huge, std::uint64_t(1) << 60);
  sml_test::write_text(imgs, huge);
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"images.bin", "num_images", "does not fit"});

  std::string zero_q = one_image_bin(3, "a.jpg");
  std::memset(&zero_q[12], 0, 8); // qw = 0 with qx = qy = qz = 0
  sml_test::write_text(imgs, zero_q);
  expect_input_error([&] { read_colmap_binary(cams, imgs); }, {"images.bin", "quaternion has zero norm"});
}

} // namespace sml_colmap_binary_test
