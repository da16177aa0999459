// SPDX-License-Identifier: GPL-3.0-or-later
// read_scene on the committed tiny scene, and on broken copies of it.
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_scene_reader_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;
using sml_test::write_text;

namespace {

void replace_in_file(const std::filesystem::path& path, const std::string& from, const std::string& to)
{
  std::string text = sml_test::read_text(path);
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from << " not in " << path;
  text.replace(pos, from.size(), to);
  write_text(path, text);
}

} // namespace

TEST(ReadScene, TinySceneIsLoadedAndRecentred)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  EXPECT_EQ(scene.mesh_path.filename(), "mesh.ply");
  ASSERT_EQ(scene.mesh.number_of_faces(), 4u);
  ASSERT_EQ(scene.mesh.number_of_vertices(), 6u);
  // The origin is, per coordinate, the lower middle value of the used vertices, rounded (read_scene):
  // x and y take -1 and 1 three times each, z 0 four times and 2 twice: origin (-1, 1, 0).
  EXPECT_EQ(scene.origin, Eigen::Vector3d(-1, 1, 0));
  const Triangle_arrays tris = make_triangle_arrays(scene.mesh);
  // Face 2 of the file is (3, 2, 5): (-1,1,0) (1,1,0) (1,1,2), stored minus the origin.
  EXPECT_EQ(tris.points[tris.triangles[2][0]], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(tris.points[tris.triangles[2][1]], Eigen::Vector3d(2, 0, 0));
  EXPECT_EQ(tris.points[tris.triangles[2][2]], Eigen::Vector3d(2, 0, 2));

  ASSERT_EQ(scene.num_classes(), 2);
  EXPECT_EQ(scene.classes[0].name, "ground");
  EXPECT_EQ(scene.classes[0].rgb, (std::array<std::uint8_t, 3>{{128, 64, 128}}));
  ASSERT_TRUE(scene.classes[0].orientation.has_value());
  EXPECT_EQ(*scene.classes[0].orientation, Class_orientation::up);
  EXPECT_EQ(scene.classes[1].name, "wall");
  EXPECT_FALSE(scene.classes[1].orientation.has_value());

  ASSERT_EQ(scene.views.size(), 2u);
  const View& v0 = scene.views[0];
  EXPECT_EQ(v0.image_id, 3);
  EXPECT_EQ(v0.name, "view0.jpg");
  EXPECT_EQ(v0.stem, "view0");
  EXPECT_EQ(v0.camera.id, 1);
  EXPECT_EQ(v0.camera.model, Camera_model::pinhole);
  EXPECT_EQ(v0.camera.width, 8);
  EXPECT_EQ(v0.camera.height, 6);
  EXPECT_EQ(v0.camera.params, (std::vector<double>{4, 4.5, 4, 3}));
  EXPECT_EQ(v0.likelihood_path, sml_test::tiny_scene() / "likelihoods" / "view0.npy");
  EXPECT_EQ(v0.gt_path, sml_test::tiny_scene() / "gt" / "view0.png");
  // Camera centre (0, -4, 1) in the file's frame, (1, -5, 1) after recentring.
  EXPECT_LT((v0.pose.center() - Eigen::Vector3d(1, -5, 1)).norm(), 1e-12);
  // The middle of the wall, (0, 1, 1) in the file, is 5 m straight ahead: the principal point.
  Eigen::Vector2d px;
  ASSERT_TRUE(v0.camera.project(v0.pose.to_camera(Eigen::Vector3d(0, 1, 1) - scene.origin), px));
  EXPECT_LT((px - Eigen::Vector2d(4, 3)).norm(), 1e-12);
  EXPECT_LT((v0.pose.to_camera(Eigen::Vector3d(0, 1, 1) - scene.origin) - Eigen::Vector3d(0, 0, 5)).norm(), 1e-12);

  const View& v1 = scene.views[1];
  EXPECT_EQ(v1.image_id, 5);
  EXPECT_EQ(v1.stem, "sub/view1");
  EXPECT_EQ(v1.camera.model, Camera_model::simple_radial);
  EXPECT_EQ(v1.likelihood_path, sml_test::tiny_scene() / "likelihoods" / "sub" / "view1.png");
  EXPECT_TRUE(v1.gt_path.empty());
  // Its quaternion has norm 2 in the file: normalised, same rotation as view 0.
  EXPECT_LT((v1.pose.R - v0.pose.R).norm(), 1e-12);
  EXPECT_LT((v1.pose.center() - Eigen::Vector3d(1.5, -5, 1)).norm(), 1e-12);

  EXPECT_EQ(scene.gt_faces, (std::vector<int>{0, 0, 1, 1}));
}

TEST(ReadScene, OptionsSkipGroundTruthAndMissingLikelihoods)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  std::filesystem::remove(dir / "likelihoods/sub/view1.png");
  expect_input_error([&] { read_scene(dir.path()); }, {"likelihoods/sub/view1.npy", "missing", "image 5"});
  Scene_read_options options;
  options.require_likelihoods = false;
  options.read_ground_truth = false;
  const Scene scene = read_scene(dir.path(), options);
  EXPECT_TRUE(scene.views[1].likelihood_path.empty());
  EXPECT_TRUE(scene.views[0].gt_path.empty());
  EXPECT_TRUE(scene.gt_faces.empty());
}

TEST(ReadScene, NpyPreferredOverPng)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  std::filesystem::copy_file(dir / "likelihoods/sub/view1.png", dir / "likelihoods/view0.png");
  EXPECT_EQ(read_scene(dir.path()).views[0].likelihood_path.extension(), ".npy");
}

TEST(ReadScene, MeshFilesAreTriedInOrder)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  write_text(dir / "mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(read_scene(dir.path(), Scene_read_options{false, true}).mesh_path.filename(), "mesh.ply");
  std::filesystem::remove(dir / "mesh.ply");
  const Scene scene = read_scene(dir.path(), Scene_read_options{false, true});
  EXPECT_EQ(scene.mesh_path.filename(), "mesh.obj");
  EXPECT_EQ(scene.mesh.number_of_faces(), 1u);
  std::filesystem::remove(dir / "mesh.obj");
  expect_input_error([&] { read_scene(dir.path()); }, {"no mesh", "mesh.ply, mesh.off or mesh.obj"});
}

TEST(ReadScene, LargeCoordinatesAreRecentredWithoutLoss)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  // UTM-like coordinates, written in double precision.
  const Eigen::Vector3d base(512345.123456789, 5012345.987654321, 123.456789);
  Mesh mesh;
  const auto a = mesh.add_vertex(Point_3(base.x(), base.y(), base.z()));
  const auto b = mesh.add_vertex(Point_3(base.x() + 10.25, base.y(), base.z()));
  const auto c = mesh.add_vertex(Point_3(base.x(), base.y() + 7.5, base.z() + 3.125));
  mesh.add_face(a, b, c);
  std::filesystem::remove(dir / "mesh.ply");
  write_mesh_ply(dir / "mesh.ply", mesh, Eigen::Vector3d::Zero());
  const Scene scene = read_scene(dir.path(), Scene_read_options{false, true});
  // Per coordinate the lower middle of the three vertices' values, rounded.
  EXPECT_EQ(scene.origin, Eigen::Vector3d(512345, 5012346, 123));
  const Triangle_arrays tris = make_triangle_arrays(scene.mesh);
  EXPECT_LT(tris.points[tris.triangles[0][0]].norm(), 10.0); // stored small
  EXPECT_NEAR(tris.points[tris.triangles[0][0]].x() + scene.origin.x(), base.x(), 1e-6);
  EXPECT_NEAR(tris.points[tris.triangles[0][0]].y() + scene.origin.y(), base.y(), 1e-6);
  EXPECT_NEAR(tris.points[tris.triangles[0][2]].z() + scene.origin.z(), base.z() + 3.125, 1e-6);
  // The camera still sees the same points: pose recentred consistently.
  const Scene plain = read_scene(sml_test::tiny_scene(), Scene_read_options{false, true});
  const Eigen::Vector3d X(512340.5, 5012349.25, 130.0);
  EXPECT_LT((scene.views[0].pose.to_camera(X - scene.origin) - plain.views[0].pose.to_camera(X - plain.origin)).norm(),
            1e-6);
  // Writing back restores the file's coordinates.
  write_mesh_ply(dir / "back.ply", scene.mesh, scene.origin);
  const Mesh back = read_mesh(dir / "back.ply");
  const Point_3& p = back.point(*back.vertices().begin());
  EXPECT_NEAR(p.x(), base.x(), 1e-6);
  EXPECT_NEAR(p.y(), base.y(), 1e-6);
}

TEST(ReadScene, ClassesErrorsNameLineAndField)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  const auto classes = dir / "classes.txt";
  write_text(classes, "0 ground 1 2 3\n2 wall 4 5 6\n");
  expect_input_error([&] { read_scene(dir.path()); }, {"classes.txt:2:", "field index", "expected 1"});
  write_text(classes, "# c\n0 ground 1 2 3\n0 wall 4 5 6\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:3:", "field index"});
  write_text(classes, "0 ground 1 2\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:1:", "expected '<index> <name> <r> <g> <b>"});
  write_text(classes, "0 ground 1 256 3\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:1:", "field g", "0..255"});
  write_text(classes, "0 ground 1 2 3 sideways\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:1:", "field orientation"});
  write_text(classes, "0 ground 1 2 3\n1 ground 1 2 3\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:2:", "duplicate class name"});
  write_text(classes, "# nothing\n\n");
  expect_input_error([&] { read_classes(classes); }, {"classes.txt:", "no class"});
  std::filesystem::remove(classes);
  expect_input_error([&] { read_scene(dir.path()); }, {"classes.txt", "missing"});
}

TEST(ReadScene, CamerasErrorsNameLineAndField)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  const auto cameras = dir / "sparse/cameras.txt";
  replace_in_file(cameras, "7 SIMPLE_RADIAL 8 6 4 4 3 0.01", "7 FISHEYE 8 6 4 4 3 0.01");
  expect_input_error([&] { read_scene(dir.path()); }, {"cameras.txt:4:", "field MODEL", "FISHEYE"});
  replace_in_file(cameras, "7 FISHEYE 8 6 4 4 3 0.01", "7 SIMPLE_RADIAL 8 6 4 4 3");
  expect_input_error([&] { read_scene(dir.path()); }, {"cameras.txt:4:", "field PARAMS", "has 4 parameters, found 3"});
  replace_in_file(cameras, "7 SIMPLE_RADIAL 8 6 4 4 3", "7 SIMPLE_RADIAL 8 0 4 4 3 0");
  expect_input_error([&] { read_scene(dir.path()); }, {"cameras.txt:4:", "field HEIGHT"});
  replace_in_file(cameras, "7 SIMPLE_RADIAL 8 0 4 4 3 0", "1 SIMPLE_RADIAL 8 6 4 4 3 0");
  expect_input_error([&] { read_scene(dir.path()); }, {"cameras.txt:4:", "field CAMERA_ID", "duplicate camera 1"});
  replace_in_file(cameras, "1 SIMPLE_RADIAL 8 6 4 4 3 0", "7 SIMPLE_RADIAL 8 6 4 nan 3 0");
  expect_input_error([&] { read_scene(dir.path()); }, {"cameras.txt:4:", "field PARAMS[1]"});
}

TEST(ReadScene, ImagesErrorsNameLineAndField)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  const auto images = dir / "sparse/images.txt";
  const std::string good = sml_test::read_text(images);
  replace_in_file(images, " 1 4 7 sub/view1.png", " 1 4 12 sub/view1.png");
  expect_input_error([&] { read_scene(dir.path()); },
                     {"sparse/images.txt:6: field CAMERA_ID: unknown camera 12"});
  write_text(images, good);
  replace_in_file(images, "5 1.4142135623730951 1.4142135623730951", "3 1.4142135623730951 1.4142135623730951");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt:6:", "field IMAGE_ID", "duplicate image 3"});
  write_text(images, good);
  replace_in_file(images, "5 1.4142135623730951 1.4142135623730951 0 0", "5 0 0 0 0");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt:6:", "quaternion has zero norm"});
  write_text(images, good);
  replace_in_file(images, "0 1 4 1 view0.jpg", "0 x 4 1 view0.jpg");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt:4:", "field TY"});
  write_text(images, good);
  replace_in_file(images, "1.5 2.5 -1 4.0 3.0 12\n", "");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt:5:", "POINTS2D line of image 3"});
  write_text(images, good);
  replace_in_file(images, "0 1 4 1 view0.jpg", "0 1 4 1");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt:4:", "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'"});
  write_text(images, "# no images\n");
  expect_input_error([&] { read_scene(dir.path()); }, {"images.txt", "no image"});
}

TEST(ReadScene, GroundTruthFacesAreChecked)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  write_text(dir / "gt_faces.txt", "0\n-1\n2\n1\n");
  expect_input_error([&] { read_scene(dir.path()); }, {"gt_faces.txt:3:", "label 2 out of range", "0..1"});
  write_text(dir / "gt_faces.txt", "0\n-1\n1\n");
  expect_input_error([&] { read_scene(dir.path()); }, {"gt_faces.txt", "expected 4 labels", "found 3"});
  write_text(dir / "gt_faces.txt", "0\n-1\nwall\n1\n");
  expect_input_error([&] { read_scene(dir.path()); }, {"gt_faces.txt:3:", "expected one integer"});
}

} // namespace sml_scene_reader_test
