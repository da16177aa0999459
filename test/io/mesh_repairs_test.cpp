// SPDX-License-Identifier: GPL-3.0-or-later
// Repairs are said and the input stays the input: what read_mesh repairs
// (non-manifold edges and vertices split, faces reversed, repeated-index
// faces on copied vertices) is counted in Mesh_read_report, refused when
// strict, and the writers (labeled.ply, labeled.obj, write_mesh_ply) write
// the file's vertices and faces, not the repaired mesh's.
#include <sml/io/obj_export.h>
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"
#include "io/ply_soup_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_mesh_repairs_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Mesh_soup;
using sml_test::Scratch_dir;
using sml_test::write_text;

namespace {

// Every kind of trouble at once, as an ASCII PLY (file numbers in the comments):
// faces 0-2 share edge (0, 1): a non-manifold edge; faces 3 and 4 meet only at
// vertex 6: a bow-tie; faces 5 and 6 both run along 11 -> 12: inconsistent
// orientation; face 7 is (2, 2, 0): a repeated index; face 8 is three distinct
// collinear vertices: zero area; vertex 18 has the coordinates of vertex 0.
const char* troubled_ply =
  "ply\nformat ascii 1.0\nelement vertex 19\nproperty double x\nproperty double y\nproperty double z\n"
  "element face 9\nproperty list uchar int vertex_indices\nend_header\n"
  "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n"
  "5 0 0\n6 0 0\n5 1 0\n4 0 0\n5 -1 0\n"
  "10 0 0\n11 0 0\n10 1 0\n10 -1 0\n"
  "20 0 0\n21 0 0\n22 0 0\n"
  "0 0 0\n"
  "3 0 1 2\n3 1 0 3\n3 0 1 4\n"
  "3 6 7 8\n3 6 9 10\n"
  "3 11 12 13\n3 11 12 14\n"
  "3 2 2 0\n"
  "3 15 16 17\n";

void expect_same_soup(const Mesh_soup& written, const Mesh_soup& file, const std::string& what)
{
  ASSERT_EQ(written.points.size(), file.points.size()) << what << ": vertex count";
  for (std::size_t i = 0; i < file.points.size(); ++i)
    ASSERT_EQ(written.points[i], file.points[i]) << what << ": vertex " << i;
  ASSERT_EQ(written.faces.size(), file.faces.size()) << what << ": face count";
  for (std::size_t f = 0; f < file.faces.size(); ++f) ASSERT_EQ(written.faces[f], file.faces[f]) << what << ": face " << f;
}

} // namespace

TEST(ReadMesh_repairs, every_repair_is_counted_in_file_numbers)
{
  Scratch_dir dir;
  write_text(dir / "m.ply", troubled_ply);
  Mesh_read_report r;
  const Mesh mesh = read_mesh(dir / "m.ply", &r);
  EXPECT_TRUE(mesh.is_valid(false));
  EXPECT_EQ(mesh.number_of_faces(), 9u);
  EXPECT_TRUE(r.repaired);
  EXPECT_TRUE(r.needs_repair());
  EXPECT_EQ(r.num_points, 19u);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(r.first_non_manifold_edge, (std::array<std::size_t, 2>{{0, 1}}));
  EXPECT_GE(r.non_manifold_vertices, 1u);  // the bow-tie's vertex 6 (and the ends of the split edge)
  EXPECT_GE(r.duplicated_vertices, r.non_manifold_vertices);
  EXPECT_EQ(r.reversed_faces, 1u);
  EXPECT_EQ(r.first_reversed_face, 6u);  // the orientation walk starts at face 5 and turns face 6 to match
  EXPECT_EQ(r.repeated_index_faces, 1u);
  EXPECT_EQ(r.first_repeated_index_face, 7u);
  EXPECT_EQ(r.copied_vertices, 1u);
  EXPECT_EQ(r.zero_area_faces, 1u);
  EXPECT_EQ(r.coincident_vertices, 1u);
  EXPECT_EQ(mesh.number_of_vertices(), 19u + r.copied_vertices + r.duplicated_vertices);
  const std::string said = describe_mesh_repairs(r);
  for (const char* part : {"1 non-manifold edge", "first: vertices 0-1", "1 face reversed", "first: face 6",
                           "1 face with a repeated vertex index (first: face 7)", "1 zero-area face",
                           "1 vertex at the coordinates of an earlier vertex"})
    EXPECT_NE(said.find(part), std::string::npos) << "'" << part << "' not in: " << said;
}

TEST(ReadMesh_repairs, the_writers_write_the_files_vertices_and_faces)
{
  Scratch_dir dir;
  write_text(dir / "m.ply", troubled_ply);
  const Mesh_soup file = sml_test::read_ply_soup(dir / "m.ply");
  ASSERT_EQ(file.faces.size(), 9u);
  const Mesh mesh = read_mesh(dir / "m.ply");
  ASSERT_GT(mesh.number_of_vertices(), file.points.size());  // the repaired mesh is larger, internally
  std::vector<int> labels(mesh.number_of_faces(), 1);
  labels[0] = -1;
  std::vector<Class_info> classes(2);
  classes[0].name = "a";
  classes[1].index = 1;
  classes[1].name = "b";
  const std::vector<float> probabilities(mesh.number_of_faces() * 2, 0.5f);
  write_labeled_ply(dir / "labeled.ply", mesh, Eigen::Vector3d::Zero(), labels, classes, probabilities);
  write_labeled_ply(dir / "plain_labeled.ply", mesh, Eigen::Vector3d::Zero(), labels, classes);
  write_mesh_ply(dir / "mesh_out.ply", mesh, Eigen::Vector3d::Zero());
  write_labeled_obj(dir / "labeled.obj", mesh, Eigen::Vector3d::Zero(), labels, classes);
  expect_same_soup(sml_test::read_ply_soup(dir / "labeled.ply"), file, "labeled.ply");
  expect_same_soup(sml_test::read_ply_soup(dir / "plain_labeled.ply"), file, "labeled.ply without probabilities");
  expect_same_soup(sml_test::read_ply_soup(dir / "mesh_out.ply"), file, "write_mesh_ply");
  expect_same_soup(sml_test::read_obj_soup(dir / "labeled.obj"), file, "labeled.obj");
  // The labels still follow the faces, and a written file reads back as a mesh.
  EXPECT_EQ(read_labels_file(dir / "labeled.ply", mesh.number_of_faces()), labels);
  Mesh_read_report again;
  read_mesh(dir / "labeled.ply", &again);
  EXPECT_EQ(again.num_points, 19u);
  EXPECT_EQ(again.non_manifold_edges, 1u);
  EXPECT_EQ(again.repeated_index_faces, 1u);
}

TEST(ReadMesh_repairs, a_valid_mesh_carries_no_input_maps_and_is_written_as_it_is)
{
  Scratch_dir dir;
  write_text(dir / "m.ply", "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
                            "property double z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n7 7 7\n3 0 1 2\n3 2 3 0\n");
  Mesh_read_report r;
  const Mesh mesh = read_mesh(dir / "m.ply", &r, true);  // strict: nothing to refuse
  EXPECT_FALSE(r.needs_repair());
  EXPECT_EQ(describe_mesh_repairs(r), "");
  EXPECT_FALSE((mesh.property_map<vertex_descriptor, std::uint32_t>("v:sml_input_vertex").second));
  EXPECT_FALSE((mesh.property_map<face_descriptor, std::uint8_t>("f:sml_input_reversed").second));
  write_mesh_ply(dir / "out.ply", mesh, Eigen::Vector3d::Zero());
  expect_same_soup(sml_test::read_ply_soup(dir / "out.ply"), sml_test::read_ply_soup(dir / "m.ply"), "valid mesh");
}

TEST(ReadMesh_repairs, strict_refuses_each_repair_naming_the_file_and_the_first_offender)
{
  Scratch_dir dir;
  write_text(dir / "m.ply", troubled_ply);
  expect_input_error([&] { read_mesh(dir / "m.ply", nullptr, true); },
                     {"m.ply", "strict", "1 non-manifold edge", "first: vertices 0-1", "1 face reversed",
                      "repeated vertex index (first: face 7)"});
  // Only a repeated index (the soup is otherwise a valid mesh).
  write_text(dir / "r.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 1\n");
  Mesh_read_report r;
  EXPECT_NO_THROW(read_mesh(dir / "r.off", &r));
  EXPECT_FALSE(r.repaired);
  EXPECT_EQ(r.repeated_index_faces, 1u);
  expect_input_error([&] { read_mesh(dir / "r.off", nullptr, true); },
                     {"r.off", "1 face with a repeated vertex index (first: face 1) kept on 1 copied vertex"});
  // Only an orientation flip.
  write_text(dir / "o.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n3 0 1 2\n3 0 1 3\n");
  expect_input_error([&] { read_mesh(dir / "o.off", nullptr, true); }, {"o.off", "1 face reversed", "(first: face 1)"});
  // Zero-area faces and coincident vertices are found, not repaired: strict accepts them.
  write_text(dir / "z.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n2 0 0\n0 0 0\n3 0 1 2\n");
  Mesh_read_report z;
  EXPECT_NO_THROW(read_mesh(dir / "z.off", &z, true));
  EXPECT_EQ(z.zero_area_faces, 1u);
  EXPECT_EQ(z.coincident_vertices, 1u);
}

TEST(ReadMesh_repairs, strict_read_scene_refuses_a_mesh_that_needs_a_repair)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  std::filesystem::remove(dir / "mesh.ply");
  std::filesystem::remove(dir / "mesh.off");
  std::filesystem::remove(dir / "mesh.obj");
  write_text(dir / "mesh.ply", troubled_ply);
  Scene_read_options strict;
  strict.strict = true;
  strict.read_ground_truth = false;
  expect_input_error([&] { read_scene(dir.path(), strict); }, {"mesh.ply", "strict", "non-manifold edge"});
  Scene_read_options lenient = strict;
  lenient.strict = false;
  Mesh_read_report r;
  const Scene scene = read_scene(dir.path(), lenient, &r);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(scene.mesh.number_of_faces(), 9u);
}

// The real reconstruction of test/data/real_fountain (its README): what reading
// it repairs, and labeled.ply written from the recentred scene mesh keeps its
// vertices and faces.
TEST(ReadMesh_repairs, real_fountain_mesh_is_written_as_its_file)
{
  const std::filesystem::path path = std::filesystem::path(SML_TEST_DATA_DIR) / "real_fountain" / "mesh.ply";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  Mesh_read_report r;
  const Mesh mesh = read_mesh(path, &r);
  std::cout << "[ real_fountain ] " << r.num_points << " vertices, " << r.num_triangles << " faces; "
            << (describe_mesh_repairs(r).empty() ? std::string("nothing repaired or found") : describe_mesh_repairs(r))
            << "; " << mesh.number_of_vertices() << " vertices internally" << std::endl;
  const Mesh_soup file = sml_test::read_ply_soup(path);
  ASSERT_EQ(file.points.size(), r.num_points);
  Scratch_dir dir;
  write_mesh_ply(dir / "out.ply", mesh, Eigen::Vector3d::Zero());
  expect_same_soup(sml_test::read_ply_soup(dir / "out.ply"), file, "real_fountain");
  // Through read_scene, recentred, and labeled.ply with the origin added back.
  Scene_read_options options;
  options.require_likelihoods = false;
  const Scene scene = read_scene(path.parent_path(), options);
  const std::vector<Class_info>& classes = scene.classes;
  write_labeled_ply(dir / "labeled.ply", scene.mesh, scene.origin, std::vector<int>(scene.mesh.number_of_faces(), 0),
                    classes);
  const Mesh_soup labeled = sml_test::read_ply_soup(dir / "labeled.ply");
  ASSERT_EQ(labeled.points.size(), file.points.size());
  EXPECT_EQ(labeled.faces, file.faces);
  std::size_t exact = 0;
  for (std::size_t i = 0; i < file.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(labeled.points[i][k], file.points[i][k], 1e-12 * (1 + std::abs(file.points[i][k])));
    exact += labeled.points[i] == file.points[i] ? 1 : 0;
  }
  std::cout << "[ real_fountain ] labeled.ply: " << exact << " of " << file.points.size()
            << " vertices bit for bit (origin " << scene.origin.transpose() << ")" << std::endl;
}

} // namespace sml_mesh_repairs_test
