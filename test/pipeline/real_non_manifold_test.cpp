// SPDX-License-Identifier: GPL-3.0-or-later
// A real non-manifold mesh through the sml program (issue 17): Strecha's
// fountain-P11, the cameras of test/data/real_fountain and the mesh of
// test/data/real_fountain_soup (CGAL's scale-space reconstruction of COLMAP's
// points, kept as it came out: thousands of edges of more than two faces; its
// README). labeled.ply and labeled.obj must give back the file's vertices
// (positions, order) and faces (order, indices), report.json's input_repairs
// must count the non-manifold edges the test counts in the file itself, and
// --strict must refuse the mesh with exit 3 and write nothing. The likelihoods
// are synthesized label images (a ground strip at the bottom, wall and other
// in vertical bands), so the test needs no network.
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "io/ply_soup_reader.h"
#include "sml_program_runner.h"

#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_real_non_manifold_test {

namespace {

namespace fs = std::filesystem;
using sml_test::Mesh_soup;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;

fs::path data() { return fs::path(SML_TEST_DATA_DIR); }

/// Edges of more than two faces in the file's triangles, and the first one in face order.
std::size_t count_non_manifold_edges(const Mesh_soup& soup)
{
  std::map<std::pair<std::int64_t, std::int64_t>, int> faces_of_edge;
  for (const auto& f : soup.faces)
    for (std::size_t k = 0; k < f.size(); ++k) {
      const std::int64_t a = f[k], b = f[(k + 1) % f.size()];
      ++faces_of_edge[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t n = 0;
  for (const auto& e : faces_of_edge) n += e.second > 2 ? 1 : 0;
  return n;
}

class Real_non_manifold : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("real_soup." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(scene() / "likelihoods");
    fs::copy(data() / "real_fountain" / "classes.txt", scene() / "classes.txt");
    fs::copy(data() / "real_fountain" / "sparse", scene() / "sparse", fs::copy_options::recursive);
    fs::copy(data() / "real_fountain_soup" / "mesh.ply", scene() / "mesh.ply");
    sml::Scene_read_options options;
    options.require_likelihoods = false;
    const sml::Scene s = sml::read_scene(scene(), options);
    ASSERT_EQ(s.views.size(), 11u);
    ASSERT_EQ(s.num_classes(), 4);
    // Label images at 1/16 of the cameras' 3072x2048 (a uniform factor: the intrinsics are scaled).
    for (std::size_t v = 0; v < s.views.size(); ++v) {
      const int w = s.views[v].camera.width / 16, h = s.views[v].camera.height / 16;
      std::vector<std::uint8_t> labels(std::size_t(w) * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          labels[std::size_t(y) * w + x] = y > 3 * h / 4 ? 0 : ((x / 24 + int(v)) % 4 == 1 ? 3 : 1);
      sml::write_label_png(scene() / "likelihoods" / (s.views[v].stem + ".png"), w, h, labels);
    }
    file = new Mesh_soup(sml_test::read_ply_soup(scene() / "mesh.ply"));
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
    delete file;
  }
  static fs::path scene() { return *root / "scene"; }

  static fs::path* root;
  static Mesh_soup* file;
  sml_test::Scratch_dir m_dir;
};
fs::path* Real_non_manifold::root = nullptr;
Mesh_soup* Real_non_manifold::file = nullptr;

TEST_F(Real_non_manifold, labeled_ply_and_obj_are_the_files_mesh_and_the_report_counts_its_non_manifold_edges)
{
  const std::size_t non_manifold = count_non_manifold_edges(*file);
  ASSERT_GT(non_manifold, 100u) << "the mesh of test/data/real_fountain_soup is meant to be non-manifold";
  const fs::path out = m_dir / "out";
  const Run_result r = run_sml("label --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string said = "repaired for labeling, outputs keep the file's mesh: " + std::to_string(non_manifold) +
                           " non-manifold edges (of more than two faces) split";
  EXPECT_NE(r.output.find(said), std::string::npos) << "'" << said << "' not in: " << r.output;

  for (const char* name : {"labeled.ply", "labeled.obj"}) {
    const Mesh_soup written = std::string(name) == "labeled.ply" ? sml_test::read_ply_soup(out / name)
                                                                  : sml_test::read_obj_soup(out / name);
    ASSERT_EQ(written.points.size(), file->points.size()) << name << ": vertex count";
    // Bit for bit: this mesh's coordinates are small next to its integer recentring origin, so (X - origin) +
    // origin is not X for about a third of them, and the writers write the file's own coordinates.
    for (std::size_t i = 0; i < file->points.size(); ++i)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(written.points[i][k], file->points[i][k]) << name << ": vertex " << i << ", coordinate " << k;
    ASSERT_EQ(written.faces.size(), file->faces.size()) << name << ": face count";
    for (std::size_t f = 0; f < file->faces.size(); ++f) ASSERT_EQ(written.faces[f], file->faces[f]) << name << ": face " << f;
  }
  const std::vector<int> labels = sml::read_face_labels(out / "labels.txt", file->faces.size());
  EXPECT_EQ(sml::read_labels_file(out / "labeled.ply", file->faces.size()), labels);
  // The synthesized evidence has ground and wall everywhere: both are found.
  for (int c : {0, 1}) EXPECT_GT(std::count(labels.begin(), labels.end(), c), 100) << "class " << c;

  const nlohmann::json repairs = nlohmann::json::parse(read_text(out / "report.json"))["input_repairs"];
  EXPECT_EQ(repairs["repaired"], true);
  EXPECT_EQ(repairs["file_vertices"], file->points.size());
  EXPECT_EQ(repairs["faces"], file->faces.size());
  EXPECT_EQ(repairs["non_manifold_edges"], non_manifold);
  EXPECT_GT(repairs["vertices_duplicated"].get<std::size_t>(), 0u);
  EXPECT_EQ(repairs["internal_vertices"].get<std::size_t>(),
            file->points.size() + repairs["vertices_duplicated"].get<std::size_t>() +
              repairs["vertices_copied"].get<std::size_t>());
}

TEST_F(Real_non_manifold, strict_exits_3_naming_the_non_manifold_edges_and_writes_nothing)
{
  const std::size_t non_manifold = count_non_manifold_edges(*file);
  const fs::path out = m_dir / "out";
  const Run_result r = run_sml("label --strict --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string part : {std::string("mesh.ply"), std::string("strict reading refuses to repair it"),
                                 std::to_string(non_manifold) + " non-manifold edges"})
    EXPECT_NE(r.output.find(part), std::string::npos) << "'" << part << "' not in: " << r.output;
  if (fs::exists(out))
    for (const auto& entry : fs::recursive_directory_iterator(out)) ADD_FAILURE() << "written: " << entry.path();
}

} // namespace

} // namespace sml_real_non_manifold_test
