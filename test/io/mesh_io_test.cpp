// SPDX-License-Identifier: GPL-3.0-or-later
// read_mesh (PLY ASCII/binary, OFF, OBJ), write_mesh_ply, write_labeled_ply and read_labels_file.
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_mesh_io_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;
using sml_test::write_text;

namespace {

std::vector<std::array<Eigen::Vector3d, 3>> face_points(const Mesh& mesh)
{
  const Triangle_arrays t = make_triangle_arrays(mesh);
  std::vector<std::array<Eigen::Vector3d, 3>> out;
  for (const auto& tri : t.triangles) out.push_back({t.points[tri[0]], t.points[tri[1]], t.points[tri[2]]});
  return out;
}

// A binary little-endian PLY with float coordinates and a given face list, written by hand.
void write_binary_ply(const std::filesystem::path& path, const std::vector<std::array<float, 3>>& points,
                      const std::vector<std::vector<int>>& faces)
{
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : points) out.write(reinterpret_cast<const char*>(p.data()), 12);
  for (const auto& f : faces) {
    const unsigned char n = static_cast<unsigned char>(f.size());
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(4 * f.size()));
  }
}

} // namespace

TEST(ReadMesh, ObjQuadIsFanTriangulatedInPlace)
{
  Scratch_dir dir;
  // A triangle, a quad, a pentagon, a triangle (with OBJ's v/vt syntax and a
  // negative index), forming a consistently oriented manifold.
  write_text(dir / "m.obj", "# test\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 3 0 0\nv 3 1 0\n"
                            "v 4 0.5 0\nvt 0 0\n"
                            "f 1 2 4\n"
                            "f 2/1 5/1 6/1 3/1\n"
                            "f 5 7 9 8 6\n"
                            "f 4 2 -7\n");
  Mesh_read_report report;
  const Mesh mesh = read_mesh(dir / "m.obj", &report);
  EXPECT_FALSE(report.repaired);
  EXPECT_EQ(report.num_polygons, 4u);
  EXPECT_EQ(report.num_triangles, 1u + 2u + 3u + 1u);
  ASSERT_EQ(mesh.number_of_faces(), 7u);
  const auto f = face_points(mesh);
  using V = Eigen::Vector3d;
  using T = std::array<V, 3>;
  EXPECT_EQ(f[0], (T{V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)}));
  // Quad 2 5 6 3 -> (2 5 6) (2 6 3), faces 1 and 2.
  EXPECT_EQ(f[1], (T{V(1, 0, 0), V(2, 0, 0), V(2, 1, 0)}));
  EXPECT_EQ(f[2], (T{V(1, 0, 0), V(2, 1, 0), V(1, 1, 0)}));
  // Pentagon 5 7 9 8 6 -> (5 7 9) (5 9 8) (5 8 6), faces 3..5.
  EXPECT_EQ(f[3], (T{V(2, 0, 0), V(3, 0, 0), V(4, 0.5, 0)}));
  EXPECT_EQ(f[4], (T{V(2, 0, 0), V(4, 0.5, 0), V(3, 1, 0)}));
  EXPECT_EQ(f[5], (T{V(2, 0, 0), V(3, 1, 0), V(2, 1, 0)}));
  // f 4 2 -7: -7 is vertex 3 (9 vertices before it).
  EXPECT_EQ(f[6], (T{V(0, 1, 0), V(1, 0, 0), V(1, 1, 0)}));
}

TEST(ReadMesh, OffAndAsciiPlyGiveTheSameMesh)
{
  Scratch_dir dir;
  write_text(dir / "m.off", "OFF\n# comment\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 1 2 3\n3 1 0 4\n");
  write_text(dir / "m.ply", "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
                            "property double z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 1 2 3\n3 1 0 4\n");
  const auto a = face_points(read_mesh(dir / "m.off"));
  const auto b = face_points(read_mesh(dir / "m.ply"));
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[1][2], Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(a[2][0], Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(a[2][2], Eigen::Vector3d(0.5, 0.5, 1));
}

TEST(ReadMesh, BinaryPlyWithOrderKept)
{
  Scratch_dir dir;
  write_binary_ply(dir / "m.ply", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 0}, {2, 1, 0}},
                   {{0, 1, 2}, {2, 3, 0}, {1, 5, 6, 2}});
  Mesh_read_report report;
  const auto f = face_points(read_mesh(dir / "m.ply", &report));
  EXPECT_FALSE(report.repaired);
  using V = Eigen::Vector3d;
  using T = std::array<V, 3>;
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], (T{V(0, 0, 0), V(1, 0, 0), V(1, 1, 0)}));
  EXPECT_EQ(f[1], (T{V(1, 1, 0), V(0, 1, 0), V(0, 0, 0)}));
  EXPECT_EQ(f[2], (T{V(1, 0, 0), V(2, 0, 0), V(2, 1, 0)}));
  EXPECT_EQ(f[3], (T{V(1, 0, 0), V(2, 1, 0), V(1, 1, 0)}));
}

TEST(ReadMesh, NonManifoldSoupIsRepairedKeepingFaceOrder)
{
  Scratch_dir dir;
  // Three triangles on edge (0, 1) (a non-manifold edge), then one with the
  // opposite orientation of its neighbour.
  write_binary_ply(dir / "m.ply", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {1, 1, 1}},
                   {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 2, 5}});
  Mesh_read_report report;
  const Mesh mesh = read_mesh(dir / "m.ply", &report);
  EXPECT_TRUE(report.repaired);
  EXPECT_TRUE(mesh.is_valid(false));
  ASSERT_EQ(mesh.number_of_faces(), 4u);
  const auto f = face_points(mesh);
  // Face i still has the vertices of triangle i (possibly in reversed order).
  const std::vector<std::array<Eigen::Vector3d, 3>> expected = {
    {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {{{1, 0, 0}, {0, 0, 0}, {0, -1, 0}}},
    {{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}}, {{{1, 0, 0}, {0, 1, 0}, {1, 1, 1}}}};
  for (std::size_t i = 0; i < 4; ++i)
    for (const Eigen::Vector3d& p : expected[i])
      EXPECT_TRUE(p == f[i][0] || p == f[i][1] || p == f[i][2]) << "face " << i;
  EXPECT_GT(report.duplicated_vertices + report.reversed_faces, 0u);
}

TEST(ReadMesh, RepeatedIndexFacesKeepTheirPlace)
{
  Scratch_dir dir;
  // Face 1 is (0, 2, 2), face 2 (4, 4, 4), face 3 (2, 1, 1): each keeps its index, on copies of the repeated vertex.
  write_binary_ply(dir / "degenerate.ply", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}},
                   {{0, 1, 2}, {0, 2, 2}, {4, 4, 4}, {2, 1, 1}});
  Mesh_read_report report;
  const Mesh mesh = read_mesh(dir / "degenerate.ply", &report);
  ASSERT_EQ(mesh.number_of_faces(), 4u);
  EXPECT_EQ(report.repeated_index_faces, 3u);
  EXPECT_EQ(report.copied_vertices, 4u);
  EXPECT_EQ(mesh.number_of_vertices(), 9u);
  const Triangle_arrays t = make_triangle_arrays(mesh);
  const std::vector<double> areas = compute_face_areas(t);
  EXPECT_GT(areas[0], 0.0);
  EXPECT_EQ(areas[1], 0.0);
  EXPECT_EQ(areas[2], 0.0);
  EXPECT_EQ(areas[3], 0.0);
  EXPECT_FALSE(report.repaired);
  // The first vertex of each face is the file's; the copies sit on the repeated vertex.
  EXPECT_EQ(t.triangles[1][0], 0u);
  EXPECT_EQ(t.triangles[1][1], 2u);
  EXPECT_EQ(t.points[t.triangles[1][2]], t.points[2]);
  EXPECT_EQ(t.triangles[3][0], 2u);
  EXPECT_EQ(t.triangles[3][1], 1u);
  EXPECT_EQ(t.points[t.triangles[3][2]], t.points[1]);
  for (std::size_t f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k) EXPECT_NE(t.triangles[f][k], t.triangles[f][(k + 1) % 3]) << f;
  // (0, 2, 2') and (2, 1, 1') still share an edge with face 0: they take its label through the smoothness.
  const halfedge_descriptor h = mesh.halfedge(vertex_descriptor(2), vertex_descriptor(0));
  ASSERT_TRUE(h.is_valid());
  EXPECT_FALSE(mesh.is_border(h));
  EXPECT_FALSE(mesh.is_border(mesh.opposite(h)));
}

TEST(ReadMesh, BadInputIsReportedWithTheFile)
{
  Scratch_dir dir;
  write_binary_ply(dir / "nan.ply", {{0, 0, 0}, {1, NAN, 0}, {1, 1, 0}}, {{0, 1, 2}});
  expect_input_error([&] { read_mesh(dir / "nan.ply"); }, {"nan.ply", "vertex 1", "not a finite number"});
  write_binary_ply(dir / "inf.ply", {{0, 0, 0}, {1, 0, 0}, {1, INFINITY, 0}}, {{0, 1, 2}});
  expect_input_error([&] { read_mesh(dir / "inf.ply"); }, {"inf.ply", "vertex 2"});
  write_binary_ply(dir / "range.ply", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  expect_input_error([&] { read_mesh(dir / "range.ply"); }, {"range.ply", "face 1", "vertex index 3 out of range"});
  write_text(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n");
  expect_input_error([&] { read_mesh(dir / "range.obj"); }, {"range.obj", "face 0", "out of range"});
  write_text(dir / "two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n2 0 1\n");
  expect_input_error([&] { read_mesh(dir / "two.off"); }, {"two.off", "face 0", "expected at least 3"});
  write_text(dir / "garbage.off", "OFF\n3 1 0\n0 0 zero\n1 0 0\n1 1 0\n3 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "garbage.off"); },
                     {"garbage.off:3", "vertex 0: expected three coordinates, found '0 0 zero'"});
  // Found by test/fuzz/fuzz_mesh: a face count of 6e116 made CGAL's OFF reader
  // cast it to size_t (undefined) and allocate gigabytes.
  write_text(dir / "count.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n666666666666666666663 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "count.off"); },
                     {"count.off:6", "face 0", "expected a vertex count N followed by N vertex indices"});
  write_text(dir / "short.off", "# comment\nOFF\n3 2 0\n0 0 0\n1 0 0 # x\n\n1 1 0\n3 0 1 2\n4 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "short.off"); }, {"short.off:9", "face 1", "expected 4 vertex indices", "'4 0 1 2'"});
  // Found by fuzz_mesh in the check above: a 47-digit face count in the header.
  write_text(dir / "header.off", "OFF\n5 31111111111111111111111111111111111111111111111 0\n0 0 0\n");
  expect_input_error([&] { read_mesh(dir / "header.off"); }, {"header.off:2", "field face count"});
  // Found by fuzz_mesh (CGAL 5.5 accepted the keyword and cast a face count of 3e105).
  write_text(dir / "keyword.off", "OFF$0 3\n31\n\n3222222222222222222222 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "keyword.off"); }, {"keyword.off:1", "expected an OFF header keyword"});
  write_text(dir / "truncated.off", "COFF\n1 2 0\n0 0 0\n");
  expect_input_error([&] { read_mesh(dir / "truncated.off"); }, {"truncated.off:3", "declares 1 vertices and 2 faces, but the file ends after 1 vertices and 0 faces"});
  // Found by fuzz_mesh: CGAL casts each index from a double, too (6e44, -1).
  write_text(dir / "index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 666666666666666666666666666666666666666666661 2\n");
  expect_input_error([&] { read_mesh(dir / "index.off"); }, {"index.off:6", "face 0", "is not a whole number in [0, 3)"});
  write_text(dir / "negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 -1 2\n");
  expect_input_error([&] { read_mesh(dir / "negative.off"); }, {"negative.off:6", "vertex index '-1'"});
  // Found by fuzz_mesh: counts larger than the file can hold made CGAL allocate 12 GB.
  write_text(dir / "many.off", "OFF\n511111111 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "many.off"); }, {"many.off:2", "(511111111 vertices, 1 faces) are more than a file of"});
  write_text(dir / "many.ply", "ply\nformat ascii 1.0\nelement vertex 511111111\nproperty float x\nend_header\n0\n");
  expect_input_error([&] { read_mesh(dir / "many.ply"); }, {"many.ply:3", "element vertex: count 511111111 is more"});
  // CGAL reads a count with operator>>: "+N" and "-1" (2^64 - 1) would pass a digits-only bound check; and a vertex
  // element without coordinates makes one point per item from no bytes at all (fourth fuzz_mesh finding: 100 million
  // points, out of memory, from a 100-byte file).
  for (const char* count : {"+99999999", "-1", "0x10", "12abc"}) {
    write_text(dir / "count.ply", std::string("ply\nformat ascii 1.0\nelement vertex ") + count + "\nend_header\n");
    expect_input_error([&] { read_mesh(dir / "count.ply"); },
                       {"count.ply:3", "element vertex: count '", "expected a non-negative decimal integer"});
  }
  write_text(dir / "nocoords.ply", "ply\nformat ascii 1.0\nelement vertex 90\nelement face 0\n"
                                   "property list uchar int vertex_indices\nend_header\n");
  expect_input_error([&] { read_mesh(dir / "nocoords.ply"); },
                     {"nocoords.ply:3", "element vertex: no property x", "expected the coordinates x, y and z"});
  write_text(dir / "noz.ply", "ply\nformat binary_little_endian 1.0\nelement vertices 2\nproperty float x\n"
                              "property float y\nproperty uchar red\nend_header\n");
  expect_input_error([&] { read_mesh(dir / "noz.ply"); }, {"noz.ply:3", "element vertices: no property z"});
  // Found by fuzz_mesh (seed 7): CGAL sized an ASCII PLY list by its count, gigabytes from a short file.
  write_text(dir / "list.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n"
                               "0 0 0\n1 0 0\n0 1 0\n1999999999 0 1 2\n");
  expect_input_error([&] { read_mesh(dir / "list.ply"); },
                     {"list.ply", "element 'face' item 0 of 1", "more than the rest of the file holds"});
  // Found by fuzz_mesh: CGAL read an STOFF vertex line's texture coordinates unchecked.
  write_text(dir / "texture.off", "STOFF\n4 0\n1 0 #0 01 0\n0 0 1\n 1 3");
  expect_input_error([&] { read_mesh(dir / "texture.off"); }, {"texture.off:5", "vertex 1: expected three coordinates"});
  // Found by fuzz_mesh: CGAL's reader of the 4D variant indexed unchecked, too.
  write_text(dir / "st4.off", "#OFF\nST4OFF\n1 1\n1:3 0 1\n");
  expect_input_error([&] { read_mesh(dir / "st4.off"); }, {"st4.off:2", "4D and n-dimensional OFF are not supported"});
  write_text(dir / "binary.off", "OFF BINARY\n");
  expect_input_error([&] { read_mesh(dir / "binary.off"); }, {"binary.off:1", "binary OFF is not supported"});
  write_text(dir / "colors.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2 255 0 0\n");
  EXPECT_EQ(read_mesh(dir / "colors.off").number_of_faces(), 1u);
  // Found by test/fuzz/fuzz_mesh: a property before any element crashed CGAL's reader.
  write_text(dir / "noelement.ply", "ply\nformat ascii 1.0\neleme444nt vertex 3\nproperty float x\nend_header\n");
  expect_input_error([&] { read_mesh(dir / "noelement.ply"); }, {"noelement.ply:3", "unknown PLY header keyword"});
  write_text(dir / "early.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nend_header\n0\n");
  expect_input_error([&] { read_mesh(dir / "early.ply"); }, {"early.ply:3", "'property' before any 'element'"});
  write_text(dir / "inttype.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty int32 x\nend_header\n0\n");
  expect_input_error([&] { read_mesh(dir / "inttype.ply"); }, {"inttype.ply:4", "field x: type int32"});
  write_text(dir / "badprop.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flo\nend_header\n0\n");
  expect_input_error([&] { read_mesh(dir / "badprop.ply"); }, {"badprop.ply:4", "expected 'property <type> <name>'"});
  write_text(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
  expect_input_error([&] { read_mesh(dir / "noend.ply"); }, {"noend.ply", "no 'end_header'"});
  write_text(dir / "m.stl", "solid\n");
  expect_input_error([&] { read_mesh(dir / "m.stl"); }, {"m.stl", "unknown mesh format"});
  expect_input_error([&] { read_mesh(dir / "none.ply"); }, {"none.ply", "missing"});
}

TEST(WriteMesh, LabeledPlyRoundTrip)
{
  Scratch_dir dir;
  const Mesh mesh = read_mesh(sml_test::tiny_scene() / "mesh.ply");
  const std::vector<Class_info> classes = read_classes(sml_test::tiny_scene() / "classes.txt");
  const std::vector<int> labels = {1, -1, 0, 1};
  const Eigen::Vector3d origin(1000, -2000, 0.5);
  write_labeled_ply(dir / "labeled.ply", mesh, origin, labels, classes);
  EXPECT_EQ(read_labels_file(dir / "labeled.ply", 4), labels);
  EXPECT_EQ(read_labels_file(dir / "labeled.ply", 0), labels);
  expect_input_error([&] { read_labels_file(dir / "labeled.ply", 5); }, {"labeled.ply", "expected 5 labels", "found 4"});

  const std::string bytes = sml_test::read_text(dir / "labeled.ply");
  EXPECT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(bytes.find("comment label 0 ground\ncomment label 1 wall\n"), std::string::npos);
  EXPECT_NE(bytes.find("property list uchar int vertex_indices\nproperty int label\nproperty uchar red\n"
                       "property uchar green\nproperty uchar blue\nend_header\n"),
            std::string::npos);
  // The mesh reads back with the origin added and the face order kept.
  const auto a = face_points(mesh), b = face_points(read_mesh(dir / "labeled.ply"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b[i][k], a[i][k] + origin);
  // Colours of the last face (label 1, wall 70 70 70) and of the void face (grey).
  const std::size_t body = bytes.find("end_header\n") + 11;
  const std::size_t face_size = 1 + 12 + 4 + 3;
  const std::size_t faces = body + 6 * 24;
  ASSERT_EQ(bytes.size(), faces + 4 * face_size);
  EXPECT_EQ(static_cast<unsigned char>(bytes[faces + 3 * face_size + 17]), 70);
  EXPECT_EQ(static_cast<unsigned char>(bytes[faces + 1 * face_size + 17]), 128);
  EXPECT_EQ(static_cast<unsigned char>(bytes[faces + 0 * face_size + 17]), 70);
  EXPECT_EQ(static_cast<unsigned char>(bytes[faces + 2 * face_size + 18]), 64);
}

TEST(WriteMesh, LabelsFromAsciiPlyAndText)
{
  Scratch_dir dir;
  write_text(dir / "l.ply", "ply\nformat ascii 1.0\ncomment label 0 a\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement face 2\n"
                            "property list uchar int vertex_indices\nproperty int label\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 4\n3 0 2 1 -1\n");
  EXPECT_EQ(read_labels_file(dir / "l.ply", 2), (std::vector<int>{4, -1}));
  write_text(dir / "nolabel.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nelement face 0\n"
                                  "property list uchar int vertex_indices\nend_header\n");
  expect_input_error([&] { read_labels_file(dir / "nolabel.ply", 0); }, {"nolabel.ply", "no 'label' property"});
  write_face_labels(dir / "labels.txt", {3, -1, 0, 7});
  EXPECT_EQ(sml_test::read_text(dir / "labels.txt"), "3\n-1\n0\n7\n");
  EXPECT_EQ(read_labels_file(dir / "labels.txt", 4), (std::vector<int>{3, -1, 0, 7}));
  write_text(dir / "bad.txt", "1\n2\n-3\n");
  expect_input_error([&] { read_labels_file(dir / "bad.txt", 3); }, {"bad.txt:3:", "out of range"});
  write_text(dir / "bad.txt", "1\n2 3\n");
  expect_input_error([&] { read_face_labels(dir / "bad.txt", 3); }, {"bad.txt:2:", "expected one integer"});
}

TEST(WriteMesh, MeshPlyRoundTripIsExact)
{
  Scratch_dir dir;
  const Mesh mesh = read_mesh(sml_test::tiny_scene() / "mesh.ply");
  write_mesh_ply(dir / "m.ply", mesh, Eigen::Vector3d(0.1, 0.2, 0.3));
  const auto a = face_points(mesh), b = face_points(read_mesh(dir / "m.ply"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b[i][k], a[i][k] + Eigen::Vector3d(0.1, 0.2, 0.3));
}

// A 1M-face binary PLY, read back with every face checked. Disabled by
// default (it writes ~30 MB and takes a few seconds); run with
// test_io --gtest_also_run_disabled_tests --gtest_filter='*Million*'.
TEST(ReadMesh, DISABLED_MillionFaceBinaryPly)
{
  Scratch_dir dir;
  const int n = 709; // (n-1)^2 * 2 = 1,002,528 faces of a grid
  Mesh grid;
  std::vector<vertex_descriptor> v;
  v.reserve(std::size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) v.push_back(grid.add_vertex(Point_3(x, y, std::sin(0.1 * x) * std::cos(0.1 * y))));
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const auto a = v[y * n + x], b = v[y * n + x + 1], c = v[(y + 1) * n + x + 1], d = v[(y + 1) * n + x];
      grid.add_face(a, b, c);
      grid.add_face(a, c, d);
    }
  ASSERT_GE(grid.number_of_faces(), 1000000u);
  write_mesh_ply(dir / "grid.ply", grid, Eigen::Vector3d(500000, 5000000, 0));
  const auto start = std::chrono::steady_clock::now();
  const Mesh mesh = read_mesh(dir / "grid.ply");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "read_mesh: " << mesh.number_of_faces() << " faces in " << seconds << " s\n";
  const Triangle_arrays a = make_triangle_arrays(grid), b = make_triangle_arrays(mesh);
  ASSERT_EQ(a.num_faces(), b.num_faces());
  for (std::size_t f = 0; f < a.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(b.points[b.triangles[f][k]], a.points[a.triangles[f][k]] + Eigen::Vector3d(500000, 5000000, 0));
}

} // namespace sml_mesh_io_test
