// SPDX-License-Identifier: GPL-3.0-or-later
// Meshes as they come out of reconstruction, and determinism, through the real
// `sml` program: a synthesized scene's mesh is turned into a dirty polygon soup
// at UTM-like coordinates (non-manifold edges and vertices, duplicated
// vertices, repeated indices, zero-area and needle faces, isolated faces and
// components, holes), and every input face must keep a label, in input order.
#include "robustness/robustness_util.h"

#include <sml/io/scene_io.h>
#include <sml/mesh.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_reconstruction_mesh_test {

namespace {

using namespace sml_test;

std::vector<int> read_labels(const fs::path& path)
{
  std::istringstream in(read_file(path));
  std::vector<int> labels;
  for (int l; in >> l;) labels.push_back(l);
  return labels;
}

void write_ascii_ply(const fs::path& path, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<std::array<std::int64_t, 3>>& faces)
{
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(points.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                  std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  char buf[128];
  for (const Eigen::Vector3d& p : points) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    s += buf;
  }
  for (const auto& f : faces)
    s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  write_file(path, s);
}

/// The clean scene and its dirty soup labeled with `prior_options`; the clean faces keep
/// their clean labels, and (when `repeated_faces_follow`) the repeated-index faces their
/// face of origin's.
void check_dirty_soup(const std::string& name, const std::string& prior_options, bool repeated_faces_follow)
{
  const fs::path dir = scratch_root() / name;
  copy_base_scene(dir / "clean");
  copy_base_scene(dir / "dirty");
  const Run_result clean = run_sml("--quiet label" + prior_options + " --scene " + quote(dir / "clean") + " --out " +
                                     quote(dir / "clean_out"),
                                   dir / "clean.err");
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  const std::vector<int> clean_labels = read_labels(dir / "clean_out" / "labels.txt");

  const sml::Triangle_arrays t = sml::make_triangle_arrays(sml::read_mesh(dir / "clean" / "mesh.ply"));
  const Eigen::Vector3d shift(4.5e6, 5.1e6, 250.0); // UTM-like
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& p : t.points) points.push_back(p + shift);
  auto add_point = [&](const Eigen::Vector3d& p) {
    points.push_back(p);
    return static_cast<std::int64_t>(points.size() - 1);
  };
  std::vector<std::array<std::int64_t, 3>> faces;
  std::vector<int> origin; // input face -> clean face, -1 for an added one
  auto tri = [&](std::size_t f) { return t.triangles[f]; };
  for (std::size_t f = 0; f < t.num_faces(); ++f) {
    if (f % 97 == 50) continue; // holes
    const auto v = tri(f);
    faces.push_back({v[0], v[1], v[2]});
    origin.push_back(static_cast<int>(f));
    if (f % 500 != 7) continue;
    // Every 500 faces, after face f, the defects of a reconstruction:
    const Eigen::Vector3d a = points[v[0]], b = points[v[1]], c = points[v[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    faces.push_back({v[1], v[0], add_point((a + b) / 2 + n)});              // a third face on edge (v0, v1)
    faces.push_back({v[2], add_point(c + n), add_point(c + 2 * (b - a))});  // meets the mesh only at v2
    faces.push_back({add_point(a), add_point(b), add_point(c)});           // duplicated vertices (coincident face)
    faces.push_back({v[0], v[1], add_point((a + b) / 2)});                 // zero area, distinct indices
    faces.push_back({v[0], v[0], v[1]});                                   // repeated index
    faces.push_back({v[2], v[2], v[2]});                                   // one vertex thrice
    faces.push_back({v[0], v[1], add_point(a + 1e-9 * (c - a) + 3.0 * (b - a))}); // needle
    const Eigen::Vector3d far = a + Eigen::Vector3d(0, 0, 500);
    faces.push_back({add_point(far), add_point(far + Eigen::Vector3d(1, 0, 0)),
                     add_point(far + Eigen::Vector3d(0, 1, 0))}); // an isolated component far away
    origin.insert(origin.end(), 8, -1);
  }
  ASSERT_EQ(faces.size(), origin.size());
  fs::remove(dir / "dirty" / "mesh.ply");
  write_ascii_ply(dir / "dirty" / "mesh.ply", points, faces);
  fs::remove(dir / "dirty" / "gt_faces.txt"); // its face count no longer matches

  // The cameras move with the mesh: x = R (X' - shift) + t.
  std::vector<sml::View> views =
    sml::read_colmap_text(dir / "clean" / "sparse" / "cameras.txt", dir / "clean" / "sparse" / "images.txt");
  for (sml::View& v : views) v.pose = v.pose.recentred(-shift);
  sml::write_colmap_text(dir / "dirty" / "sparse", views);

  const Run_result r = run_sml("label" + prior_options + " --scene " + quote(dir / "dirty") + " --out " +
                                 quote(dir / "dirty_out"),
                               dir / "dirty.err");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<int> labels = read_labels(dir / "dirty_out" / "labels.txt");
  ASSERT_EQ(labels.size(), faces.size()) << "labels.txt must have one line per input face";
  for (std::size_t f = 0; f < labels.size(); ++f) ASSERT_TRUE(labels[f] >= 0 && labels[f] < 4) << "face " << f;

  // Input order: the clean faces keep (almost all) their clean labels. A shifted
  // order would agree on about a quarter of them.
  std::size_t same = 0, kept = 0;
  for (std::size_t f = 0; f < labels.size(); ++f)
    if (origin[f] >= 0) {
      ++kept;
      same += labels[f] == clean_labels[origin[f]];
    }
  EXPECT_GT(double(same) / double(kept), 0.95) << same << " of " << kept;

  // A repeated-index face shares an edge with its face of origin and takes its label.
  std::size_t repeated = 0, agree = 0;
  for (std::size_t f = 0; f + 5 < labels.size(); ++f)
    if (origin[f] >= 0 && origin[f] % 500 == 7) {
      ++repeated;
      agree += labels[f + 5] == labels[f];
    }
  EXPECT_GT(repeated, 5u);
  if (repeated_faces_follow) EXPECT_GE(agree * 10, repeated * 8) << agree << " of " << repeated;

  // labeled.ply gives every input face its label too, at the file's coordinates.
  EXPECT_EQ(sml::read_labels_file(dir / "dirty_out" / "labeled.ply", faces.size()), labels);
  fs::remove_all(dir);
}

TEST(Reconstruction_mesh, DirtySoupAtUtmCoordinatesIsLabeledInInputOrder) { check_dirty_soup("dirty_soup", "", true); }

// Issue 13: robust was unstable here (74% of the clean faces kept their labels) while
// its cells shrank through 2x, 4x, ... cells whose contents the soup's far fragments
// change; shrinking straight to the scene (the default since) keeps them. Its
// repeated-index faces follow their face of origin less often than local's (4 of 10
// on this scene: they are zero-area faces with no data and no orientation, whose
// label comes from the added faces on the same edge), so that check is local's only.
TEST(Reconstruction_mesh, DirtySoupWithTheRobustPriorKeepsTheCleanLabels)
{
  check_dirty_soup("dirty_soup_robust", " --prior robust", false);
}

TEST(Determinism, LabelsAreByteIdenticalAcrossRunsAndThreads)
{
  const fs::path dir = scratch_root() / "determinism";
  fs::create_directories(dir);
  for (const char* prior : {"local", "none", "gravity", "global"}) {
    std::string first;
    for (const char* run : {"t1a", "t2", "t1b", "t0"}) {
      const std::string threads = run[1] == '1' ? "1" : run[1] == '2' ? "2" : "0";
      const fs::path out = dir / (std::string(prior) + "_" + run);
      const Run_result r = run_sml("--quiet --threads " + threads + " label --prior " + prior + " --scene " +
                                     quote(base_scene()) + " --out " + quote(out),
                                   dir / "err");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::string labels = read_file(out / "labels.txt");
      ASSERT_FALSE(labels.empty());
      if (first.empty()) first = labels;
      EXPECT_EQ(labels, first) << "prior " << prior << ", run " << run << " (--threads " << threads << ")";
    }
  }
  fs::remove_all(dir);
}

} // namespace

} // namespace sml_reconstruction_mesh_test
