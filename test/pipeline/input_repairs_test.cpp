// SPDX-License-Identifier: GPL-3.0-or-later
// The sml program on a mesh that needs repairs, and the report telling the
// truth (issue 17): labeled.ply and labeled.obj keep the input's vertices and
// faces, report.json and the log count the repairs, `--strict` refuses them
// (exit 3, nothing written); with --method argmax the energies are null; a
// view whose likelihoods are all zero or unknown sees no face (faces_unseen).
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "io/ply_soup_reader.h"
#include "sml_program_runner.h"

#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_input_repairs_test {

namespace {

namespace fs = std::filesystem;
using sml_test::Mesh_soup;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;
using sml_test::write_text;

void write_ascii_ply(const fs::path& path, const Mesh_soup& soup)
{
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << soup.points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << soup.faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  char line[128];
  for (const auto& p : soup.points) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    out << line;
  }
  for (const auto& f : soup.faces) {
    out << f.size();
    for (const auto v : f) out << ' ' << v;
    out << '\n';
  }
}

/// Adds to a manifold mesh: two fins on the edge (a, b) of face 0 (a non-manifold
/// edge), a bow-tie (two triangles meeting at one vertex), a pair of triangles
/// of opposite orientation, and a face (a, a, b).
Mesh_soup with_troubles(Mesh_soup soup)
{
  const std::int64_t a = soup.faces[0][0], b = soup.faces[0][1];
  const auto add = [&](double dx, double dy, double dz) {
    const auto& p = soup.points[std::size_t(a)];
    soup.points.push_back({{p[0] + dx, p[1] + dy, p[2] + dz}});
    return std::int64_t(soup.points.size() - 1);
  };
  const std::int64_t d = add(0.1, 0.2, 0.5), e = add(-0.1, 0.3, 0.6);
  soup.faces.push_back({a, b, d});
  soup.faces.push_back({b, a, e});
  const std::int64_t p = add(0, 0, 2), q = add(1, 0, 2), r = add(1, 1, 2), s = add(-1, 0, 2), t = add(-1, -1, 2);
  soup.faces.push_back({p, q, r});
  soup.faces.push_back({p, s, t});
  const std::int64_t u = add(0, 0, 4), v = add(1, 0, 4), w = add(0, 1, 4), x = add(0, -1, 4);
  soup.faces.push_back({u, v, w});
  soup.faces.push_back({u, v, x});
  soup.faces.push_back({a, a, b});
  return soup;
}

/// The coordinates are written with the recentring origin added back: equal
/// to the file's, up to the rounding of (x - origin) + origin where |x - origin| > |x|.
void expect_same_mesh(const Mesh_soup& written, const Mesh_soup& file, const std::string& what)
{
  ASSERT_EQ(written.points.size(), file.points.size()) << what << ": vertex count";
  std::size_t exact = 0;
  for (std::size_t i = 0; i < file.points.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(written.points[i][k], file.points[i][k], 1e-12 * (1.0 + std::abs(file.points[i][k])))
        << what << ": vertex " << i;
    exact += written.points[i] == file.points[i] ? 1 : 0;
  }
  ASSERT_EQ(written.faces.size(), file.faces.size()) << what << ": face count";
  for (std::size_t f = 0; f < file.faces.size(); ++f) ASSERT_EQ(written.faces[f], file.faces[f]) << what << ": face " << f;
  std::cout << "[ " << what << " ] " << exact << " of " << file.points.size() << " vertices bit for bit" << std::endl;
}

class Input_repairs : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("repairs." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    const Run_result r = run_sml("-q synth --preset street --faces 5000 --views 2 --width 160 --height 120 --out " +
                                   quoted(scene()), *root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }
  static fs::path scene() { return *root / "scene"; }
  /// A copy of the scene to change.
  fs::path copy_scene(const std::string& name) const
  {
    const fs::path dir = m_dir / name;
    fs::copy(scene(), dir, fs::copy_options::recursive);
    return dir;
  }
  static nlohmann::json report_of(const fs::path& out) { return nlohmann::json::parse(read_text(out / "report.json")); }

  static fs::path* root;
  sml_test::Scratch_dir m_dir;
};
fs::path* Input_repairs::root = nullptr;

TEST_F(Input_repairs, labeled_ply_and_obj_keep_the_input_mesh_and_the_report_counts_the_repairs)
{
  const fs::path dir = copy_scene("troubled");
  const Mesh_soup clean = sml_test::read_ply_soup(dir / "mesh.ply");
  const Mesh_soup file = with_troubles(clean);
  write_ascii_ply(dir / "mesh.ply", file);
  fs::remove(dir / "gt_faces.txt");  // one label per face of the old mesh
  const fs::path out = m_dir / "out";
  const Run_result r = run_sml("label --scene " + quoted(dir) + " --out " + quoted(out), m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("repaired for labeling, outputs keep the file's mesh: 1 non-manifold edge"), std::string::npos)
    << r.output;

  expect_same_mesh(sml_test::read_ply_soup(out / "labeled.ply"), file, "labeled.ply");
  expect_same_mesh(sml_test::read_obj_soup(out / "labeled.obj"), file, "labeled.obj");
  EXPECT_EQ(sml::read_labels_file(out / "labeled.ply", file.faces.size()),
            sml::read_face_labels(out / "labels.txt", file.faces.size()));

  const nlohmann::json repairs = report_of(out)["input_repairs"];
  EXPECT_EQ(repairs["repaired"], true);
  EXPECT_EQ(repairs["file_vertices"], file.points.size());
  EXPECT_EQ(repairs["faces"], file.faces.size());
  EXPECT_EQ(repairs["non_manifold_edges"], 1);
  EXPECT_EQ(repairs["first_non_manifold_edge"],
            nlohmann::json::array({std::min(file.faces[0][0], file.faces[0][1]), std::max(file.faces[0][0], file.faces[0][1])}));
  EXPECT_GE(repairs["non_manifold_vertices"].get<int>(), 1);  // the bow-tie's (and the split edge's ends)
  EXPECT_GE(repairs["vertices_duplicated"].get<int>(), 1);
  EXPECT_EQ(repairs["faces_reversed"], 1);
  EXPECT_EQ(repairs["repeated_index_faces"], 1);
  EXPECT_EQ(repairs["first_repeated_index_face"], file.faces.size() - 1);
  EXPECT_EQ(repairs["vertices_copied"], 1);
  EXPECT_EQ(repairs["internal_vertices"].get<std::size_t>(),
            file.points.size() + repairs["vertices_duplicated"].get<std::size_t>() + 1);
}

TEST_F(Input_repairs, strict_exits_3_naming_the_repairs_and_writes_nothing)
{
  const fs::path dir = copy_scene("troubled");
  write_ascii_ply(dir / "mesh.ply", with_troubles(sml_test::read_ply_soup(dir / "mesh.ply")));
  fs::remove(dir / "gt_faces.txt");
  const fs::path out = m_dir / "out";
  const Run_result r = run_sml("label --strict --scene " + quoted(dir) + " --out " + quoted(out), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const char* part : {"mesh.ply", "strict reading refuses to repair it", "1 non-manifold edge", "first: vertices",
                           "1 face reversed", "1 face with a repeated vertex index (first: face"})
    EXPECT_NE(r.output.find(part), std::string::npos) << "'" << part << "' not in: " << r.output;
  if (fs::exists(out))
    for (const auto& entry : fs::recursive_directory_iterator(out)) ADD_FAILURE() << "written: " << entry.path();
}

TEST_F(Input_repairs, a_clean_mesh_reports_no_repair_and_strict_accepts_it)
{
  const fs::path out = m_dir / "out";
  const Run_result r = run_sml("label --strict --method argmax --scene " + quoted(scene()) + " --out " + quoted(out),
                               m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("repaired"), std::string::npos) << r.output;
  const nlohmann::json report = report_of(out);
  EXPECT_EQ(report["input_repairs"]["repaired"], false);
  EXPECT_EQ(report["input_repairs"]["internal_vertices"], report["input_repairs"]["file_vertices"]);
  expect_same_mesh(sml_test::read_ply_soup(out / "labeled.ply"), sml_test::read_ply_soup(scene() / "mesh.ply"),
                   "synthesized labeled.ply");
}

TEST_F(Input_repairs, argmax_has_no_energy_null_not_zero)
{
  const fs::path argmax = m_dir / "argmax", mrf = m_dir / "mrf";
  ASSERT_EQ(run_sml("-q label --method argmax --scene " + quoted(scene()) + " --out " + quoted(argmax), m_dir.path()).exit_code, 0);
  ASSERT_EQ(run_sml("-q label --scene " + quoted(scene()) + " --out " + quoted(mrf), m_dir.path()).exit_code, 0);
  const nlohmann::json a = report_of(argmax)["result"], m = report_of(mrf)["result"];
  for (const char* term : {"total", "data", "prior", "disc", "smooth"}) {
    ASSERT_TRUE(a["energy"].contains(term)) << term;
    EXPECT_TRUE(a["energy"][term].is_null()) << term << ": " << a["energy"][term];
    EXPECT_TRUE(m["energy"][term].is_number()) << term;
  }
  for (const char* solve : {"coarse", "fine"}) {
    EXPECT_TRUE(a[solve]["energy"].is_null()) << solve;
    EXPECT_TRUE(a[solve]["initial_energy"].is_null()) << solve;
  }
  EXPECT_GT(m["energy"]["total"].get<double>(), 0.0);
  EXPECT_GT(m["fine"]["energy"].get<double>(), 0.0);
}

/// faces_unseen of `sml label --method argmax` on `dir`, and the report's result.
nlohmann::json argmax_result(const fs::path& dir, const fs::path& out, const fs::path& scratch)
{
  const Run_result r = run_sml("label --method argmax --scene " + quoted(dir) + " --out " + quoted(out), scratch);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  report["result"]["log"] = r.output;
  report["result"]["warnings"] = report["warnings"];
  return report["result"];
}

TEST_F(Input_repairs, a_view_whose_likelihoods_are_all_zero_or_unknown_sees_no_face)
{
  const sml::Scene s = sml::read_scene(scene());
  ASSERT_EQ(s.views.size(), 2u);
  const nlohmann::json both = argmax_result(scene(), m_dir / "both", m_dir.path());
  EXPECT_EQ(both["views"][1]["evidence"], true);

  // The first view alone: images.txt without the second image.
  const fs::path one = copy_scene("one");
  {
    std::ifstream in(scene() / "sparse" / "images.txt");
    std::string text, line;
    int data_lines = 0;
    while (std::getline(in, line))
      if (!line.empty() && line[0] == '#') text += line + "\n";
      else if (data_lines++ < 2) text += line + "\n";
    write_text(one / "sparse" / "images.txt", text);
  }
  const nlohmann::json first = argmax_result(one, m_dir / "one_out", m_dir.path());
  ASSERT_EQ(first["views"].size(), 1u);
  const std::size_t unseen_by_first = first["faces_unseen"];
  ASSERT_GT(unseen_by_first, both["faces_unseen"].get<std::size_t>()) << "the second view sees faces the first does not";

  // The second view's scores all zero (.npy of zeros).
  const fs::path zeros = copy_scene("zeros");
  const fs::path npy = zeros / "likelihoods" / fs::relative(s.views[1].likelihood_path, scene() / "likelihoods");
  ASSERT_EQ(npy.extension(), ".npy");
  {
    const sml::Likelihood_image image = sml::read_likelihood_image(npy, s.num_classes());
    const std::vector<float> nothing(std::size_t(image.width()) * image.height() * s.num_classes(), 0.f);
    sml::write_npy_float32(npy, image.height(), image.width(), s.num_classes(), nothing.data());
  }
  const nlohmann::json z = argmax_result(zeros, m_dir / "zeros_out", m_dir.path());
  EXPECT_EQ(z["faces_unseen"].get<std::size_t>(), unseen_by_first);
  EXPECT_EQ(z["views"][1]["used"], true);
  EXPECT_EQ(z["views"][1]["evidence"], false);
  EXPECT_GT(z["views"][1]["visible_faces"].get<std::size_t>(), 0u);  // it is geometrically visible
  EXPECT_NE(z["log"].get<std::string>().find("has no class evidence"), std::string::npos) << z["log"];

  // The second view a hard-label PNG of "unknown" (255) everywhere.
  const fs::path unknown = copy_scene("unknown");
  {
    const fs::path u_npy = unknown / "likelihoods" / fs::relative(s.views[1].likelihood_path, scene() / "likelihoods");
    const sml::Likelihood_image image = sml::read_likelihood_image(u_npy, s.num_classes());
    fs::path png = u_npy;
    png.replace_extension(".png");
    fs::remove(u_npy);
    sml::write_label_png(png, image.width(), image.height(),
                         std::vector<std::uint8_t>(std::size_t(image.width()) * image.height(), 255));
  }
  const nlohmann::json u = argmax_result(unknown, m_dir / "unknown_out", m_dir.path());
  EXPECT_EQ(u["faces_unseen"].get<std::size_t>(), unseen_by_first);
  EXPECT_EQ(u["views"][1]["evidence"], false);
}

} // namespace

} // namespace sml_input_repairs_test
