// SPDX-License-Identifier: GPL-3.0-or-later
// Unseen faces, per-face visibility figures, per-vertex labels and the plain
// vertex-coloured PLY (issue 18): `sml label --unseen void` labels -1 exactly
// the faces that no view with evidence sees; --face-visibility writes each
// face's view count (checked against rendering every view alone) and visible
// area (the data term's seen_area); --vertex-labels writes the area-weighted
// majority (checked against a brute force); --plain-ply writes only vertex
// x y z and colours and the faces' indices (read back with CGAL::IO::read_PLY);
// the default (--unseen neighbours) writes the same bytes as before. Every
// output is read back: labels.txt, labeled.ply, labeled.obj, labeled.glb,
// labeled_colors.ply, report.json, and what sml transfer and sml evaluate make
// of void labels. Needs the program built first (add_dependencies(test_pipeline sml_program)).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/data_term.h>
#include <sml/face_graph_labeling.h>
#include <sml/io/las_writer.h>
#include <sml/io/obj_export.h>
#include <sml/io/point_label_transfer.h>
#include <sml/io/scene_io.h>
#include <sml/io/vertex_labels.h>
#include <sml/label_faces.h>
#include <sml/visibility.h>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <CGAL/Surface_mesh/IO/PLY.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_unseen_faces_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;

/// The scene and the program's outputs, made once for the suite.
struct Suite_data
{
  fs::path root, scene, neighbours, neighbours_default, with_void;
};
Suite_data* data = nullptr;

class Unseen_faces : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    data = new Suite_data;
    data->root = fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("unseen." + std::to_string(::getpid()));
    fs::remove_all(data->root);
    fs::create_directories(data->root);
    data->scene = data->root / "scene";
    Run_result r = run_sml("-q synth --preset street --faces 5000 --views 4 --width 160 --height 120 --out " +
                             quoted(data->scene),
                           data->root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    data->neighbours_default = data->root / "default";
    data->neighbours = data->root / "neighbours";
    data->with_void = data->root / "void";
    r = run_sml("-q label --scene " + quoted(data->scene) + " --out " + quoted(data->neighbours_default), data->root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_sml("-q label --unseen neighbours --scene " + quoted(data->scene) + " --out " + quoted(data->neighbours),
                data->root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_sml("-q label --unseen void --face-visibility --vertex-labels --plain-ply --glb --scene " +
                  quoted(data->scene) + " --out " + quoted(data->with_void),
                data->root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    if (data) fs::remove_all(data->root, ec);
    delete data;
    data = nullptr;
  }
  static sml::Scene scene() { return sml::read_scene(data->scene); }
};

std::vector<int> read_labels(const fs::path& path) { return sml::read_face_labels(path, 0); }

nlohmann::json report_of(const fs::path& out) { return nlohmann::json::parse(read_text(out / "report.json")); }

/// Per face, the views with evidence that see it, counted by rendering each view alone.
std::vector<std::uint32_t> count_views_by_rendering(const sml::Scene& s, const sml::Labeling_report& report,
                                                    const sml::Visibility_options& options)
{
  const sml::Visibility_context context(sml::make_triangle_arrays(s.mesh));
  std::vector<std::uint32_t> count(s.mesh.number_of_faces(), 0);
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    const sml::View_coverage& c = report.views.at(v);
    if (!c.used || !c.evidence) continue;
    const sml::Camera& cam0 = s.views[v].camera;
    const sml::Camera cam = c.width == cam0.width && c.height == cam0.height ? cam0 : cam0.scaled_to(c.width, c.height);
    const sml::Face_id_buffer buffer = context.render(cam, s.views[v].pose, options);
    std::set<std::int32_t> seen;
    for (const std::int32_t f : buffer.face)
      if (f >= 0) seen.insert(f);
    for (const sml::Subpixel_face& sp : buffer.subpixel_faces)
      if (sp.area > 0.f) seen.insert(std::int32_t(sp.face));
    for (const std::int32_t f : seen) ++count[std::size_t(f)];
  }
  return count;
}

/// The brute force: every vertex scans every face (void ignored unless all are).
std::vector<int> brute_force_vertex_labels(std::size_t num_vertices,
                                           const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                           const std::vector<double>& areas, const std::vector<int>& labels)
{
  std::vector<int> out(num_vertices, -1);
  for (std::size_t v = 0; v < num_vertices; ++v) {
    std::map<int, double> weight;  // class -> summed area, in face order
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const auto& t = triangles[f];
      if ((t[0] == v || t[1] == v || t[2] == v) && labels[f] >= 0) weight[labels[f]] += areas[f];
    }
    int best = -1;
    for (const auto& [l, w] : weight)  // increasing class: strictly more to replace, so ties keep the smaller
      if (best < 0 || w > weight[best]) best = l;
    out[v] = best;
  }
  return out;
}

/// A PLY's header lines, up to and including end_header.
std::string ply_header(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string header, line;
  while (std::getline(in, line)) {
    header += line + "\n";
    if (line == "end_header") break;
  }
  return header;
}

/// labeled.ply read back with CGAL (each PLY property becomes a property map).
sml::Mesh read_cgal_ply(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  sml::Mesh mesh;
  std::string comments;
  EXPECT_TRUE(CGAL::IO::read_PLY(in, mesh, comments, false)) << path;
  return mesh;
}

// ---------------------------------------------------------------- the library

TEST_F(Unseen_faces, VoidIsNeighboursWithTheUnseenFacesSetToMinusOne)
{
  const sml::Scene s = scene();
  const sml::Class_evidence evidence = sml::class_evidence_of_triangles(sml::make_triangle_arrays(s.mesh), s.views, s.classes);
  for (const sml::Labeling_method method : {sml::Labeling_method::mrf, sml::Labeling_method::argmax}) {
    sml::Labeling_options o;
    o.method = method;
    const sml::Scene_labeling neighbours = sml::label_scene(s, o);
    o.unseen = sml::Unseen_faces::void_label;
    const sml::Scene_labeling with_void = sml::label_scene(s, o);
    ASSERT_EQ(with_void.labels.size(), s.mesh.number_of_faces());
    std::size_t minus_one = 0;
    for (std::size_t f = 0; f < with_void.labels.size(); ++f) {
      const bool seen = evidence.seen_area[f] > 0.f;
      ASSERT_EQ(with_void.labels[f], seen ? neighbours.labels[f] : -1) << "face " << f;
      ASSERT_GE(neighbours.labels[f], 0) << "neighbours labels every face";
      minus_one += with_void.labels[f] < 0 ? 1 : 0;
    }
    EXPECT_EQ(minus_one, with_void.report.unseen_faces);
    EXPECT_GT(minus_one, 0u) << "the scene should have faces no view sees";
    EXPECT_LT(minus_one, s.mesh.number_of_faces());
    // The solve is the same: so are its energies.
    EXPECT_EQ(with_void.report.total_energy, neighbours.report.total_energy);
  }
}

TEST_F(Unseen_faces, ViewCountsAreTheViewsRenderedAloneAndAreasTheDataTermsSeenArea)
{
  const sml::Scene s = scene();
  sml::Labeling_options o;
  const sml::Scene_labeling plain = sml::label_scene(s, o);
  EXPECT_TRUE(plain.view_count.empty()) << "nothing counted when not asked";
  EXPECT_TRUE(plain.visible_area.empty());
  o.face_visibility = true;
  sml::Scene_labeling one, two;
  tbb::task_arena(1).execute([&] { one = sml::label_scene(s, o); });
  tbb::task_arena(2).execute([&] { two = sml::label_scene(s, o); });
  ASSERT_EQ(one.view_count.size(), s.mesh.number_of_faces());
  ASSERT_EQ(one.visible_area.size(), s.mesh.number_of_faces());
  EXPECT_EQ(one.view_count, two.view_count) << "the same for any thread count";
  EXPECT_EQ(one.visible_area, two.visible_area);
  EXPECT_EQ(one.labels, plain.labels) << "counting changes no label";

  const std::vector<std::uint32_t> independent = count_views_by_rendering(s, one.report, o.data.visibility);
  std::size_t zero = 0, several = 0;
  for (std::size_t f = 0; f < independent.size(); ++f) {
    ASSERT_EQ(one.view_count[f], independent[f]) << "face " << f;
    zero += independent[f] == 0 ? 1 : 0;
    several += independent[f] > 1 ? 1 : 0;
  }
  EXPECT_EQ(zero, one.report.unseen_faces);
  EXPECT_GT(several, 0u) << "two views should share faces";

  const sml::Class_evidence evidence = sml::class_evidence_of_triangles(sml::make_triangle_arrays(s.mesh), s.views, s.classes);
  ASSERT_EQ(one.visible_area.size(), evidence.seen_area.size());
  for (std::size_t f = 0; f < evidence.seen_area.size(); ++f) {
    ASSERT_EQ(one.visible_area[f], evidence.seen_area[f]) << "face " << f;
    ASSERT_EQ(one.view_count[f] == 0, !(one.visible_area[f] > 0.f)) << "face " << f;
  }
}

TEST_F(Unseen_faces, AViewWithoutEvidenceCountsNoFace)
{
  sml::Scene s = scene();
  ASSERT_GE(s.views.size(), 2u);
  // The second view's scores all zero: it adds neither area nor a count.
  const int C = s.num_classes();
  auto source = std::make_shared<sml::Memory_likelihood_source>(
    [&s, C](std::size_t v) -> std::optional<sml::Likelihood_image> {
      sml::Likelihood_image image = sml::read_likelihood_image(s.views[v].likelihood_path, C);
      if (v == 1)
        image = sml::Likelihood_image::from_float32(
          image.width(), image.height(), C, std::vector<float>(std::size_t(image.width()) * image.height() * C, 0.f));
      return image;
    });
  sml::Labeling_options o;
  o.face_visibility = true;
  o.data.likelihoods = source;
  const sml::Scene_labeling r = sml::label_scene(s, o);
  ASSERT_FALSE(r.report.views.at(1).evidence);
  const std::vector<std::uint32_t> independent = count_views_by_rendering(s, r.report, o.data.visibility);
  EXPECT_EQ(r.view_count, independent);
  // Counted as if it had evidence, the second view would add faces: it is left out, not empty.
  sml::Labeling_report as_if = r.report;
  as_if.views.at(1).evidence = true;
  const std::vector<std::uint32_t> with_second = count_views_by_rendering(s, as_if, o.data.visibility);
  std::size_t more = 0;
  for (std::size_t f = 0; f < with_second.size(); ++f) {
    ASSERT_GE(with_second[f], r.view_count[f]);
    ASSERT_LE(with_second[f], r.view_count[f] + 1);
    more += with_second[f] > r.view_count[f] ? 1 : 0;
  }
  EXPECT_GT(more, 0u) << "the second view sees faces";
}

TEST_F(Unseen_faces, CgalNamedParametersGiveTheLabelsCountsAreasAndVertexLabelsOfLabelScene)
{
  const sml::Scene s = scene();
  sml::Labeling_options o;
  o.unseen = sml::Unseen_faces::void_label;
  o.face_visibility = true;
  const sml::Scene_labeling expected = sml::label_scene(s, o);

  sml::Mesh mesh = s.mesh;
  auto labels = mesh.add_property_map<sml::face_descriptor, int>("f:test_label", -2).first;
  auto counts = mesh.add_property_map<sml::face_descriptor, std::uint32_t>("f:test_count", 99).first;
  auto areas = mesh.add_property_map<sml::face_descriptor, float>("f:test_area", -1.f).first;
  auto vertex_labels = mesh.add_property_map<sml::vertex_descriptor, int>("v:test_label", -2).first;
  namespace np = sml::parameters;
  sml::label_faces(mesh, s.views, s.classes, labels,
                   np::unseen(sml::Unseen_faces::void_label,
                              np::face_view_count_map(counts, np::face_visible_area_map(areas, np::vertex_label_map(vertex_labels)))));
  for (const sml::face_descriptor f : mesh.faces()) {
    ASSERT_EQ(labels[f], expected.labels[f.idx()]) << "face " << f.idx();
    ASSERT_EQ(counts[f], expected.view_count[f.idx()]) << "face " << f.idx();
    ASSERT_EQ(areas[f], expected.visible_area[f.idx()]) << "face " << f.idx();
  }
  const std::vector<int> vl = sml::input_vertex_labels(s.mesh, expected.labels);
  for (const sml::vertex_descriptor v : mesh.vertices()) ASSERT_EQ(vertex_labels[v], vl[v.idx()]) << "vertex " << v.idx();
  // Without the maps nothing is counted: the report is the same, the labels too.
  auto plain = mesh.add_property_map<sml::face_descriptor, int>("f:test_plain", -2).first;
  sml::label_faces(mesh, s.views, s.classes, plain, np::unseen(sml::Unseen_faces::void_label));
  for (const sml::face_descriptor f : mesh.faces()) ASSERT_EQ(plain[f], labels[f]);
}

TEST(Vertex_labels, AreaWeightedMajoritySmallestClassOnTiesVoidIgnoredUnlessAll)
{
  // Vertex 0 is shared by faces of class 2 (area 1 + 1), class 1 (area 3) and a void face (area 10).
  // Vertex 1: class 1 and class 0, equal areas: the smaller class, 0. Vertex 2: only void faces: -1.
  // Vertex 3: used by no face: -1. Vertex 4: faces of zero area only (classes 3 and 1): a tie, class 1.
  // Vertex 5: a face that lists it twice counts once.
  const std::vector<std::array<std::uint32_t, 3>> t{{{0, 6, 7}}, {{0, 7, 8}}, {{0, 8, 9}}, {{0, 9, 2}},
                                                    {{1, 6, 10}}, {{1, 10, 11}}, {{2, 10, 11}}, {{4, 5, 6}},
                                                    {{4, 7, 8}}, {{5, 5, 9}}, {{5, 9, 10}}};
  const std::vector<double> areas{1, 1, 3, 10, 2, 2, 5, 0, 0, 4, 3};
  const std::vector<int> labels{2, 2, 1, -1, 1, 0, -1, 3, 1, 2, 0};
  const std::vector<int> v = sml::vertex_labels_from_faces(12, t, areas, labels);
  ASSERT_EQ(v.size(), 12u);
  EXPECT_EQ(v[0], 1);
  EXPECT_EQ(v[1], 0);
  EXPECT_EQ(v[2], -1);
  EXPECT_EQ(v[3], -1);
  EXPECT_EQ(v[4], 1);
  EXPECT_EQ(v[5], 2) << "face 9 (area 4) against face 10 (area 3)";
  EXPECT_EQ(v, brute_force_vertex_labels(12, t, areas, labels));
  // With area 2, face 9 wins only if counted twice (4 > 3): it must lose (2 < 3).
  std::vector<double> a2 = areas;
  a2[9] = 2;
  EXPECT_EQ(sml::vertex_labels_from_faces(12, t, a2, labels)[5], 0) << "a face listing the vertex twice counts once";
  EXPECT_THROW(sml::vertex_labels_from_faces(11, t, areas, labels), std::invalid_argument);
  EXPECT_THROW(sml::vertex_labels_from_faces(12, t, areas, std::vector<int>(10, 0)), std::invalid_argument);
  std::vector<int> bad = labels;
  bad[0] = -2;
  EXPECT_THROW(sml::vertex_labels_from_faces(12, t, areas, bad), std::invalid_argument);
}

// ---------------------------------------------------------------- the program's outputs

TEST_F(Unseen_faces, NeighboursIsTheDefaultAndWritesTheFilesOfBefore)
{
  for (const char* file : {"labels.txt", "labeled.ply", "labeled.obj", "labeled.mtl"})
    EXPECT_EQ(read_text(data->neighbours / file), read_text(data->neighbours_default / file)) << file;
  EXPECT_FALSE(fs::exists(data->neighbours / "labeled_colors.ply"));
  const sml::Scene s = scene();
  std::string expected = "ply\nformat binary_little_endian 1.0\ncomment written by sml\n";
  for (const sml::Class_info& c : s.classes) expected += "comment label " + std::to_string(c.index) + " " + c.name + "\n";
  expected += "element vertex " + std::to_string(s.mesh.number_of_vertices()) +
              "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
              std::to_string(s.mesh.number_of_faces()) +
              "\nproperty list uchar int vertex_indices\nproperty int label\nproperty uchar red\nproperty uchar "
              "green\nproperty uchar blue\nproperty list uchar float label_probabilities\nend_header\n";
  EXPECT_EQ(ply_header(data->neighbours / "labeled.ply"), expected) << "no new property unless asked";
  // The library's labels, every face labeled.
  const std::vector<int> labels = read_labels(data->neighbours / "labels.txt");
  EXPECT_EQ(labels, sml::label_scene(s).labels);
  const nlohmann::json report = report_of(data->neighbours_default);
  EXPECT_EQ(report["parameters"]["unseen"], "neighbours");
  EXPECT_EQ(report["parameters"]["face_visibility"], false);
}

TEST_F(Unseen_faces, VoidOutputsReadBack)
{
  const sml::Scene s = scene();
  const std::size_t F = s.mesh.number_of_faces(), C = s.classes.size();
  const std::vector<int> neighbours = read_labels(data->neighbours / "labels.txt");
  const std::vector<int> labels = read_labels(data->with_void / "labels.txt");
  const nlohmann::json report = report_of(data->with_void);
  EXPECT_EQ(report["parameters"]["unseen"], "void");
  EXPECT_EQ(report["parameters"]["face_visibility"], true);
  ASSERT_EQ(labels.size(), F);

  // labeled.ply through CGAL: labels, colours, view counts, areas, vertex labels and colours.
  sml::Mesh ply = read_cgal_ply(data->with_void / "labeled.ply");
  ASSERT_EQ(ply.number_of_faces(), F);
  const auto [label_map, has_label] = ply.property_map<sml::face_descriptor, int>("f:label");
  const auto [colour_map, has_colour] = ply.property_map<sml::face_descriptor, CGAL::IO::Color>("f:color");
  const auto [count_map, has_count] = ply.property_map<sml::face_descriptor, std::uint32_t>("f:view_count");
  const auto [area_map, has_area] = ply.property_map<sml::face_descriptor, float>("f:visible_area");
  ASSERT_TRUE(has_label && has_colour && has_count && has_area);

  // The report's unseen faces, by an independent count: -1 exactly there, the neighbours' labels elsewhere.
  sml::Labeling_options o;
  o.face_visibility = true;
  const sml::Scene_labeling library = sml::label_scene(s, o);
  const std::vector<std::uint32_t> independent = count_views_by_rendering(s, library.report, o.data.visibility);
  std::size_t voided = 0;
  for (const sml::face_descriptor f : ply.faces()) {
    const std::size_t i = f.idx();
    ASSERT_EQ(labels[i], independent[i] == 0 ? -1 : neighbours[i]) << "face " << i;
    ASSERT_EQ(label_map[f], labels[i]) << "face " << i;
    const std::array<std::uint8_t, 3> rgb = labels[i] >= 0 ? s.classes[std::size_t(labels[i])].rgb
                                                          : std::array<std::uint8_t, 3>{{128, 128, 128}};
    ASSERT_EQ(colour_map[f].red(), rgb[0]) << "face " << i;
    ASSERT_EQ(colour_map[f].green(), rgb[1]);
    ASSERT_EQ(colour_map[f].blue(), rgb[2]);
    ASSERT_EQ(count_map[f], independent[i]) << "face " << i;
    ASSERT_EQ(area_map[f], library.visible_area[i]) << "face " << i;
    voided += labels[i] < 0 ? 1 : 0;
  }
  EXPECT_EQ(voided, report["result"]["faces_unseen"].get<std::size_t>());
  EXPECT_GT(voided, 0u);

  // Vertex labels: the brute-force majority over the file's faces, weighted by the pipeline's areas.
  const auto [vlabel_map, has_vlabel] = ply.property_map<sml::vertex_descriptor, int>("v:label");
  const auto [vcolour_map, has_vcolour] = ply.property_map<sml::vertex_descriptor, CGAL::IO::Color>("v:color");
  ASSERT_TRUE(has_vlabel && has_vcolour);
  const sml::Triangle_arrays arrays = sml::make_triangle_arrays(s.mesh);
  const std::vector<int> expected =
    brute_force_vertex_labels(arrays.points.size(), arrays.triangles, sml::compute_face_areas(arrays), labels);
  ASSERT_EQ(ply.number_of_vertices(), expected.size());
  std::size_t void_vertices = 0;
  for (const sml::vertex_descriptor v : ply.vertices()) {
    ASSERT_EQ(vlabel_map[v], expected[v.idx()]) << "vertex " << v.idx();
    const std::array<std::uint8_t, 3> rgb = expected[v.idx()] >= 0 ? s.classes[std::size_t(expected[v.idx()])].rgb
                                                                  : std::array<std::uint8_t, 3>{{128, 128, 128}};
    ASSERT_EQ(vcolour_map[v].red(), rgb[0]);
    ASSERT_EQ(vcolour_map[v].green(), rgb[1]);
    ASSERT_EQ(vcolour_map[v].blue(), rgb[2]);
    void_vertices += expected[v.idx()] < 0 ? 1 : 0;
  }
  EXPECT_LT(void_vertices, voided) << "a vertex is void only when all its faces are";

  // labeled.obj: the faces of -1 in the `unlabeled` material, the others in their class's.
  {
    std::istringstream obj(read_text(data->with_void / "labeled.obj"));
    std::string line, material;
    std::size_t face = 0;
    while (std::getline(obj, line)) {
      if (line.rfind("usemtl ", 0) == 0) material = line.substr(7);
      if (line.rfind("f ", 0) != 0) continue;
      ASSERT_LT(face, F);
      const std::string want = labels[face] < 0 ? "unlabeled" : sml::obj_material_name(s.classes[std::size_t(labels[face])]);
      ASSERT_EQ(material, want) << "face " << face;
      ++face;
    }
    EXPECT_EQ(face, F);
  }

  // labeled.glb: the feature ID of a void face is the number of classes, EXT_mesh_features' nullFeatureId.
  {
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string error, warning;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, (data->with_void / "labeled.glb").string())) << error;
    const tinygltf::Primitive& p = model.meshes.at(0).primitives.at(0);
    const tinygltf::Value& set = p.extensions.at("EXT_mesh_features").Get("featureIds").Get(0);
    ASSERT_TRUE(set.Has("nullFeatureId"));
    EXPECT_EQ(set.Get("nullFeatureId").GetNumberAsInt(), int(C));
    const tinygltf::Accessor& a = model.accessors.at(std::size_t(p.attributes.at("_FEATURE_ID_0")));
    const tinygltf::BufferView& bv = model.bufferViews.at(std::size_t(a.bufferView));
    const unsigned char* bytes = model.buffers.at(std::size_t(bv.buffer)).data.data() + bv.byteOffset + a.byteOffset;
    ASSERT_EQ(a.count, 3 * F);
    for (std::size_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k) {
        float id;
        std::memcpy(&id, bytes + 4 * (3 * f + std::size_t(k)), 4);
        ASSERT_EQ(id, labels[f] < 0 ? float(C) : float(labels[f])) << "face " << f;
      }
  }

  // labeled_colors.ply: vertex x y z and colours, face indices, nothing else; the same vertex colours.
  {
    const fs::path plain = data->with_void / "labeled_colors.ply";
    const std::string header = ply_header(plain);
    EXPECT_EQ(header, "ply\nformat binary_little_endian 1.0\ncomment written by sml: vertex colours are the classes\n"
                      "element vertex " + std::to_string(s.mesh.number_of_vertices()) +
                        "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty "
                        "uchar green\nproperty uchar blue\nelement face " + std::to_string(F) +
                        "\nproperty list uchar int vertex_indices\nend_header\n");
    sml::Mesh m = read_cgal_ply(plain);
    ASSERT_EQ(m.number_of_vertices(), ply.number_of_vertices());
    ASSERT_EQ(m.number_of_faces(), F);
    // CGAL adds a map "v:NAME" / "f:NAME" for every property it does not know: none here.
    std::vector<std::string> vprops = m.properties<sml::vertex_descriptor>(), fprops = m.properties<sml::face_descriptor>();
    std::sort(vprops.begin(), vprops.end());
    std::sort(fprops.begin(), fprops.end());
    EXPECT_EQ(vprops, (std::vector<std::string>{"v:color", "v:connectivity", "v:point", "v:removed"}));
    EXPECT_EQ(fprops, (std::vector<std::string>{"f:connectivity", "f:removed"}));
    const auto [colours, has] = m.property_map<sml::vertex_descriptor, CGAL::IO::Color>("v:color");
    ASSERT_TRUE(has);
    for (const sml::vertex_descriptor v : m.vertices()) {
      ASSERT_EQ(colours[v], vcolour_map[v]) << "vertex " << v.idx();
      ASSERT_EQ(m.point(v), ply.point(v)) << "vertex " << v.idx();
    }
    for (const sml::face_descriptor f : m.faces()) {
      std::vector<std::size_t> a, b;
      for (const auto v : vertices_around_face(m.halfedge(f), m)) a.push_back(v.idx());
      for (const auto v : vertices_around_face(ply.halfedge(f), ply)) b.push_back(v.idx());
      ASSERT_EQ(a, b) << "face " << f.idx();
    }
  }
  EXPECT_EQ(report["outputs"]["labeled_colors_ply"], (data->with_void / "labeled_colors.ply").string());
}

TEST_F(Unseen_faces, TransferGivesPointsOnVoidFacesAsprsUnclassified)
{
  const sml::Scene s = scene();
  const std::vector<int> labels = read_labels(data->with_void / "labels.txt");
  // A point at every face's centroid (the file's coordinates).
  const sml::Triangle_arrays arrays = sml::make_triangle_arrays(s.mesh);
  const std::vector<Eigen::Vector3d> centroids = sml::compute_face_centroids(arrays);
  const fs::path cloud = data->root / "centroids.ply";
  {
    std::ofstream out(cloud);
    out << "ply\nformat ascii 1.0\nelement vertex " << centroids.size()
        << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
    out.precision(17);
    for (const Eigen::Vector3d& c : centroids) out << c.x() + s.origin.x() << ' ' << c.y() + s.origin.y() << ' ' << c.z() + s.origin.z() << '\n';
  }
  const fs::path las = data->root / "cloud.las";
  const Run_result r = run_sml("-q transfer --scene " + quoted(data->scene) + " --labels " +
                                 quoted(data->with_void / "labels.txt") + " --points " + quoted(cloud) + " --out " +
                                 quoted(las),
                               data->root);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Which facet each point takes, by the library's transfer on the same inputs.
  const sml::Point_labels expected =
    sml::transfer_face_labels_to_points(s.mesh, labels, centroids, 2.0 * sml::mean_edge_length(s.mesh));
  const std::string b = read_text(las);
  ASSERT_GE(b.size(), 375u);
  std::uint32_t offset;
  std::uint16_t length;
  std::uint64_t count;
  std::memcpy(&offset, b.data() + 96, 4);
  std::memcpy(&length, b.data() + 105, 2);
  std::memcpy(&count, b.data() + 247, 8);
  ASSERT_EQ(count, centroids.size());
  const std::vector<std::uint8_t> codes = sml::asprs_class_codes(s.classes, {});
  std::size_t unclassified = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t code = std::uint8_t(b[offset + i * length + 16]);
    const int l = expected.labels[i];
    ASSERT_EQ(code, l < 0 ? 1 : codes[std::size_t(l)]) << "point " << i;
    unclassified += l < 0 ? 1 : 0;
  }
  EXPECT_GT(unclassified, 0u) << "points on void faces are unclassified (ASPRS 1)";
}

TEST_F(Unseen_faces, EvaluateScoresAVoidFaceAsWrong)
{
  const sml::Scene s = scene();
  ASSERT_FALSE(s.gt_faces.empty()) << "the synthesized scene has gt_faces.txt";
  const std::vector<int> labels = read_labels(data->with_void / "labels.txt");
  const fs::path out = data->root / "evaluation";
  const Run_result r = run_sml("-q evaluate --no-images --scene " + quoted(data->scene) + " --labels " +
                                 quoted(data->with_void / "labels.txt") + " --out " + quoted(out),
                               data->root);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json e = nlohmann::json::parse(read_text(out / "evaluation.json"));
  // Per face: each void face with a ground-truth class is in the "unlabeled" column of its class.
  std::vector<std::uint64_t> unlabeled(s.classes.size(), 0);
  std::uint64_t correct = 0, scored = 0;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const int g = s.gt_faces[f];
    if (g < 0) continue;
    ++scored;
    if (labels[f] < 0) ++unlabeled[std::size_t(g)];
    correct += labels[f] == g ? 1 : 0;
  }
  const nlohmann::json& faces = e.at("faces");
  EXPECT_EQ(faces.at("confusion_matrix").at("unlabeled").get<std::vector<std::uint64_t>>(), unlabeled);
  EXPECT_EQ(faces.at("total").get<std::uint64_t>(), scored);
  EXPECT_EQ(faces.at("correct").get<std::uint64_t>(), correct);
  EXPECT_DOUBLE_EQ(faces.at("accuracy").get<double>(), double(correct) / double(scored)) << "a void face is wrong";
}

TEST_F(Unseen_faces, BadOptionsAreUsageErrors)
{
  const Run_result r = run_sml("label --unseen nothing --scene " + quoted(data->scene) + " --out " +
                                 quoted(data->root / "bad"),
                               data->root);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--unseen"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(data->root / "bad" / "labels.txt"));
}

} // namespace

} // namespace sml_unseen_faces_test
