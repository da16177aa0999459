// SPDX-License-Identifier: GPL-3.0-or-later
// Labels do not depend on the frame of the files (issue 17): a synthesized
// scene rotated as a whole, mesh and poses together (X' = Q X + b, R' = R Q^T,
// t' = t - R Q^T b), by the 90-degree rotations of COLMAP's y-down and
// Strecha's z-down frames and by random rotations (fixed seeds), is labelled
// by the real `sml` program with every prior, the per-class local histograms
// and argmax; at most 0.2% of the facets may change label, and the mean IoU
// of `sml evaluate` may move by at most 0.002. The up direction comes from the
// cameras (no --up), so it turns with the scene, as the priors' frame does.
//
// SML_FRAME_TEST_PROGRAM=PATH runs another build of sml (e.g. an older one, to
// measure what it changed); the table of changes is printed either way.
#include "sml_program_runner.h"

#include <sml/io/scene_io.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_frame_invariance_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;

struct Frame_change
{
  std::string name;
  Eigen::Matrix3d Q;
  Eigen::Vector3d b;
};

/// The program under test: the build's, or SML_FRAME_TEST_PROGRAM.
std::string program()
{
  const char* other = std::getenv("SML_FRAME_TEST_PROGRAM");
  return other && *other ? std::string(other) : sml_test::sml_program().string();
}

sml_test::Run_result run(const std::string& arguments, const fs::path& scratch)
{
  const fs::path log = scratch / "run.log";
  const std::string command = "'" + program() + "' " + arguments + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  sml_test::Run_result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = sml_test::read_text(log);
  return r;
}

/// A uniformly random rotation from a seed (a normalised Gaussian quaternion).
Eigen::Matrix3d random_rotation(unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  return q.normalized().toRotationMatrix();
}

/// Writes `to`: the scene `from` with its mesh and poses in the frame X' = Q X + b.
void write_rotated_scene(const fs::path& from, const fs::path& to, const Frame_change& c)
{
  fs::create_directories(to);
  for (const auto& entry : fs::directory_iterator(from)) {
    const std::string name = entry.path().filename().string();
    if (name == "mesh.ply" || name == "sparse") continue;
    fs::copy(entry.path(), to / name, fs::copy_options::recursive);
  }
  // The mesh: the file's vertices (recentred coordinates plus the origin), in face order.
  const sml::Scene scene = sml::read_scene(from);
  std::ofstream ply(to / "mesh.ply");
  ply << "ply\nformat ascii 1.0\nelement vertex " << scene.mesh.number_of_vertices()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << scene.mesh.number_of_faces()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  char text[512];
  for (const auto v : scene.mesh.vertices()) {
    const auto& p = scene.mesh.point(v);
    const Eigen::Vector3d X = c.Q * (Eigen::Vector3d(p.x(), p.y(), p.z()) + scene.origin) + c.b;
    std::snprintf(text, sizeof text, "%.17g %.17g %.17g\n", X.x(), X.y(), X.z());
    ply << text;
  }
  for (const auto f : scene.mesh.faces()) {
    ply << "3";
    for (const auto v : scene.mesh.vertices_around_face(scene.mesh.halfedge(f))) ply << " " << v.idx();
    ply << "\n";
  }
  ply.close();
  // The poses: images.txt rewritten, cameras.txt copied.
  fs::create_directories(to / "sparse");
  for (const auto& entry : fs::directory_iterator(from / "sparse"))
    if (entry.path().filename() != "images.txt") fs::copy(entry.path(), to / "sparse" / entry.path().filename());
  std::ifstream in(from / "sparse" / "images.txt");
  std::ofstream out(to / "sparse" / "images.txt");
  std::string line;
  bool image_line = true;
  while (std::getline(in, line)) {
    if (line.empty() && !image_line) { out << "\n"; image_line = true; continue; }
    if (!line.empty() && line[0] == '#') { out << line << "\n"; continue; }
    if (!image_line) { out << line << "\n"; image_line = true; continue; }
    std::istringstream s(line);
    long id;
    double qw, qx, qy, qz, tx, ty, tz;
    long camera;
    std::string name;
    s >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> camera >> name;
    ASSERT_FALSE(s.fail()) << line;
    const Eigen::Matrix3d R = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    const Eigen::Matrix3d R2 = R * c.Q.transpose();
    const Eigen::Vector3d t2 = Eigen::Vector3d(tx, ty, tz) - R2 * c.b;
    const Eigen::Quaterniond q2(R2);
    std::snprintf(text, sizeof text, "%ld %.17g %.17g %.17g %.17g %.17g %.17g %.17g %ld ", id, q2.w(), q2.x(), q2.y(),
                  q2.z(), t2.x(), t2.y(), t2.z(), camera);
    out << text << name << "\n";
    image_line = false;
  }
}

std::vector<int> read_labels(const fs::path& file)
{
  std::ifstream in(file);
  std::vector<int> labels;
  int l;
  while (in >> l) labels.push_back(l);
  return labels;
}

struct Result
{
  std::vector<int> labels;
  double mean_iou = 0.0;
};

Result label_and_evaluate(const fs::path& scene, const fs::path& out, const std::string& options,
                          const fs::path& scratch)
{
  Result r;
  const sml_test::Run_result label =
    run("-q label --scene " + quoted(scene) + " --out " + quoted(out) + " " + options, scratch);
  EXPECT_EQ(label.exit_code, 0) << label.output;
  r.labels = read_labels(out / "labels.txt");
  const sml_test::Run_result evaluate = run("-q evaluate --scene " + quoted(scene) + " --labels " +
                                              quoted(out / "labels.txt") + " --no-images --out " + quoted(out / "eval"),
                                            scratch);
  EXPECT_EQ(evaluate.exit_code, 0) << evaluate.output;
  const nlohmann::json e = nlohmann::json::parse(sml_test::read_text(out / "eval" / "evaluation.json"), nullptr, false);
  const nlohmann::json* m = e.is_object() && e.contains("mean_iou") ? &e["mean_iou"] : nullptr;
  EXPECT_TRUE(m && m->is_number()) << e.dump().substr(0, 400);
  if (m && m->is_number()) r.mean_iou = m->get<double>();
  return r;
}

TEST(Frame_invariance, EveryPriorGivesTheSameLabelsInARotatedFrame)
{
  const fs::path dir = fs::temp_directory_path() / ("sml_frame_invariance_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path original = dir / "scene";
  const sml_test::Run_result synth =
    run("-q synth --preset street --faces 20000 --views 4 --width 320 --height 240 --out " + quoted(original), dir);
  ASSERT_EQ(synth.exit_code, 0) << synth.output;

  const Eigen::Vector3d b(1234.5, -678.25, 91.125);
  std::vector<Frame_change> changes = {
    // COLMAP-like y-down: up (0, 0, 1) becomes (0, -1, 0).
    {"y-down", Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(), b},
    // Strecha-like z-down: up becomes (0, 0, -1).
    {"z-down", Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(), -b},
    {"random-1", random_rotation(1), b},
    {"random-2", random_rotation(2), Eigen::Vector3d(-31.0, 7.5, 402.0)},
  };
  struct Variant
  {
    std::string name, options;
  };
  const std::vector<Variant> variants = {
    {"none", "--prior none"},           {"local", "--prior local"},
    {"local-per-class", "--prior local --normalization per-class"},
    {"gravity", "--prior gravity"},     {"global", "--prior global"},
    {"robust", "--prior robust"},       {"argmax", "--method argmax"}};

  std::vector<fs::path> scenes;
  for (const Frame_change& c : changes) {
    scenes.push_back(dir / ("scene_" + c.name));
    write_rotated_scene(original, scenes.back(), c);
  }
  std::printf("%-16s", "prior");
  for (const Frame_change& c : changes) std::printf(" %20s", c.name.c_str());
  std::printf("   (changed facets %%, mean IoU difference)\n");
  for (const Variant& v : variants) {
    const Result reference = label_and_evaluate(original, dir / ("out_" + v.name), v.options, dir);
    ASSERT_FALSE(reference.labels.empty());
    std::printf("%-16s", v.name.c_str());
    for (std::size_t k = 0; k < changes.size(); ++k) {
      const Result r = label_and_evaluate(scenes[k], dir / ("out_" + v.name + "_" + changes[k].name), v.options, dir);
      ASSERT_EQ(r.labels.size(), reference.labels.size()) << v.name << " " << changes[k].name;
      std::size_t changed = 0;
      for (std::size_t f = 0; f < r.labels.size(); ++f) changed += r.labels[f] != reference.labels[f] ? 1 : 0;
      const double fraction = double(changed) / double(r.labels.size());
      const double d_iou = r.mean_iou - reference.mean_iou;
      std::printf(" %8.3f%% %+10.4f", 100.0 * fraction, d_iou);
      EXPECT_LE(fraction, 0.002) << v.name << ", frame " << changes[k].name << ": " << changed << " of "
                                 << r.labels.size() << " facets changed label";
      EXPECT_LE(std::abs(d_iou), 0.002) << v.name << ", frame " << changes[k].name << ": mean IoU "
                                        << reference.mean_iou << " -> " << r.mean_iou;
    }
    std::printf("   mean IoU %.4f\n", reference.mean_iou);
  }
  std::fflush(stdout);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

} // namespace

} // namespace sml_frame_invariance_test
