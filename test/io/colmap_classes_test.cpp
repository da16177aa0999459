// SPDX-License-Identifier: GPL-3.0-or-later
// Round trips of the COLMAP text writer and the classes writer.
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_colmap_classes_test {

using namespace sml;
using sml_test::Scratch_dir;

TEST(Colmap, WriteThenReadGivesTheSameViews)
{
  Scratch_dir dir;
  std::vector<View> views = read_colmap_text(sml_test::tiny_scene() / "sparse/cameras.txt",
                                             sml_test::tiny_scene() / "sparse/images.txt");
  ASSERT_EQ(views.size(), 2u);
  View extra = views[0];
  extra.image_id = 9;
  extra.name = "deep/er/name with blank.jpeg";
  extra.camera.id = 4;
  extra.camera.model = Camera_model::opencv;
  extra.camera.params = {1000.5, 1001.25, 800.125, 600.0625, -0.1, 0.01, 1e-4, -2e-4};
  extra.pose = pose_from_colmap(0.1, 0.7, -0.3, 0.2, Eigen::Vector3d(1.0 / 3, -2e5, 7.25));
  views.push_back(extra);
  write_colmap_text(dir / "sparse", views);
  const std::vector<View> back = read_colmap_text(dir / "sparse/cameras.txt", dir / "sparse/images.txt");
  ASSERT_EQ(back.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    EXPECT_EQ(back[i].image_id, views[i].image_id);
    EXPECT_EQ(back[i].name, views[i].name);
    EXPECT_EQ(back[i].camera.id, views[i].camera.id);
    EXPECT_EQ(back[i].camera.model, views[i].camera.model);
    EXPECT_EQ(back[i].camera.width, views[i].camera.width);
    EXPECT_EQ(back[i].camera.params, views[i].camera.params); // 17 significant digits: exact
    EXPECT_LT((back[i].pose.R - views[i].pose.R).norm(), 1e-14);
    EXPECT_EQ(back[i].pose.t, views[i].pose.t);
  }
  EXPECT_EQ(back[2].stem, "deep/er/name with blank");
  views[2].camera.id = 1; // same id as view 0, different intrinsics
  EXPECT_THROW(write_colmap_text(dir / "sparse", views), std::invalid_argument);
}

TEST(Classes, WriteThenRead)
{
  Scratch_dir dir;
  std::vector<Class_info> classes(3);
  classes[0] = {0, "ground", {{1, 2, 3}}, Class_orientation::up};
  classes[1] = {1, "wall", {{255, 0, 128}}, Class_orientation::horizontal};
  classes[2] = {2, "other", {{0, 0, 0}}, std::nullopt};
  write_classes(dir / "classes.txt", classes);
  const auto back = read_classes(dir / "classes.txt");
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back[i].index, classes[i].index);
    EXPECT_EQ(back[i].name, classes[i].name);
    EXPECT_EQ(back[i].rgb, classes[i].rgb);
    EXPECT_EQ(back[i].orientation, classes[i].orientation);
  }
  classes[2].name = "two words";
  EXPECT_THROW(write_classes(dir / "classes.txt", classes), std::invalid_argument);
}

} // namespace sml_colmap_classes_test
