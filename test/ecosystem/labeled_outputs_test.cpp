// SPDX-License-Identifier: GPL-3.0-or-later
// labeled.ply with label_probabilities, and the OBJ + MTL export.
#include <sml/io/obj_export.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_labeled_outputs_test {

using namespace sml;
using sml_test::Scratch_dir;

TEST(Labeled_outputs, PlyCarriesTheProbabilitiesAfterTheColours)
{
  Scratch_dir dir;
  const Scene scene = read_scene(sml_test::tiny_scene());
  const Scene_labeling result = label_scene(scene);
  const std::size_t F = scene.mesh.number_of_faces(), C = scene.classes.size();
  ASSERT_EQ(result.posteriors.size(), F * C);
  write_labeled_ply(dir / "labeled.ply", scene.mesh, scene.origin, result.labels, scene.classes, result.posteriors);
  const std::string bytes = sml_test::read_text(dir / "labeled.ply");
  const std::size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  EXPECT_NE(header.find("comment label 0 ground\ncomment label 1 wall\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar blue\nproperty list uchar float label_probabilities\n"), std::string::npos);
  // The existing reader still finds the labels.
  EXPECT_EQ(read_labels_file(dir / "labeled.ply", F), result.labels);
  // The body: vertices (3 doubles), then per face 1 + 12 + 4 + 3 + 1 + 4C bytes.
  const std::size_t V = scene.mesh.number_of_vertices();
  const char* body = bytes.data() + end + 11;
  ASSERT_EQ(bytes.size() - (end + 11), V * 24 + F * (20 + 1 + 4 * C));
  for (std::size_t f = 0; f < F; ++f) {
    const char* face = body + V * 24 + f * (21 + 4 * C);
    ASSERT_EQ(static_cast<unsigned char>(face[20]), C);
    float sum = 0;
    for (std::size_t c = 0; c < C; ++c) {
      float p;
      std::memcpy(&p, face + 21 + 4 * c, 4);
      EXPECT_EQ(p, result.posteriors[f * C + c]);
      sum += p;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
  }
  EXPECT_THROW(write_labeled_ply(dir / "x.ply", scene.mesh, scene.origin, result.labels, scene.classes,
                                 std::vector<float>(3)),
               std::invalid_argument);
}

TEST(Labeled_outputs, ObjHasOneMaterialPerClassAndReadsBack)
{
  Scratch_dir dir;
  const Scene scene = read_scene(sml_test::tiny_scene());
  std::vector<int> labels(scene.mesh.number_of_faces());
  for (std::size_t f = 0; f < labels.size(); ++f) labels[f] = f % 3 == 2 ? -1 : int(f % 2);
  std::vector<Class_info> classes = scene.classes;
  classes[1].name = "wall face";
  write_labeled_obj(dir / "labeled.obj", scene.mesh, scene.origin, labels, classes);
  const std::string mtl = sml_test::read_text(dir / "labeled.mtl");
  EXPECT_NE(mtl.find("newmtl ground\nKa 0 0 0\nKd 0.501961 0.25098 0.501961\n"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl wall_face\n"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl unlabeled\n"), std::string::npos);

  // Material of every face, in order, from the usemtl runs.
  std::istringstream obj(sml_test::read_text(dir / "labeled.obj"));
  std::string line, current;
  std::vector<std::string> face_materials;
  std::size_t vertices = 0;
  bool mtllib = false;
  while (std::getline(obj, line)) {
    if (line.rfind("mtllib labeled.mtl", 0) == 0) mtllib = true;
    if (line.rfind("v ", 0) == 0) ++vertices;
    if (line.rfind("usemtl ", 0) == 0) current = line.substr(7);
    if (line.rfind("f ", 0) == 0) face_materials.push_back(current);
  }
  EXPECT_TRUE(mtllib);
  EXPECT_EQ(vertices, scene.mesh.number_of_vertices());
  ASSERT_EQ(face_materials.size(), labels.size());
  for (std::size_t f = 0; f < labels.size(); ++f)
    EXPECT_EQ(face_materials[f], labels[f] < 0 ? "unlabeled" : labels[f] == 0 ? "ground" : "wall_face");

  // The geometry reads back through the mesh reader: same faces, same coordinates.
  const Mesh back = read_mesh(dir / "labeled.obj");
  ASSERT_EQ(back.number_of_faces(), scene.mesh.number_of_faces());
  const Triangle_arrays a = make_triangle_arrays(scene.mesh), b = make_triangle_arrays(back);
  for (std::size_t f = 0; f < a.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(b.points[b.triangles[f][k]], a.points[a.triangles[f][k]] + scene.origin);
  labels[0] = 5;
  EXPECT_THROW(write_labeled_obj(dir / "bad.obj", scene.mesh, scene.origin, labels, classes), std::invalid_argument);
}

} // namespace sml_labeled_outputs_test
