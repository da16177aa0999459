// SPDX-License-Identifier: GPL-3.0-or-later
// Corrections by hand (issue 18): `sml label --fixed-labels FILE`, label_scene's
// fixed_labels. The round trip "label, correct 1% of the faces (at random,
// fixed seed, each to another class), relabel": every correction is kept, the
// relabel's energy under the new (hard) unaries is at most that of the old
// labels with the corrections pasted in, and the faces that changed are near
// the corrections (the fraction within k rings is measured and printed). Both
// file forms (text, labeled PLY), argmax, the named parameter, and every bad
// input (exit 3, nothing written). Needs the program (add_dependencies(test_pipeline sml_program)).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/face_graph_labeling.h>
#include <sml/io/fixed_labels.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <fstream>
#include <memory>
#include <random>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_fixed_labels_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;
using sml_test::write_text;

/// A small street (about 5000 faces, 2 views of 160x120) written once for the suite.
struct Street
{
  fs::path dir;
  sml::Scene scene;
  ~Street()
  {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const Street& street()
{
  static const std::unique_ptr<Street> s = [] {
    auto st = std::make_unique<Street>();
    st->dir = fs::path(SML_BINARY_DIR) / ("test_fixed_labels_scene." + std::to_string(::getpid()));
    fs::remove_all(st->dir);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.faces = 5000;
    o.views = 2;
    o.width = 160;
    o.height = 120;
    sml::synth::synthesize_scene(o, st->dir);
    st->scene = sml::read_scene(st->dir);
    return st;
  }();
  return *s;
}

/// 1% of the faces, chosen by a fixed seed, each set to a class other than `labels`'.
std::vector<int> corrections_of(const std::vector<int>& labels, int num_classes, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::vector<std::uint32_t> faces(labels.size());
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = std::uint32_t(f);
  std::shuffle(faces.begin(), faces.end(), rng);
  faces.resize(std::max<std::size_t>(1, labels.size() / 100));
  std::vector<int> fixed(labels.size(), -1);
  for (const std::uint32_t f : faces)
    fixed[f] = (labels[f] + 1 + int(rng() % std::uint32_t(num_classes - 1))) % num_classes;
  return fixed;
}

/// Ring distance of every face to the nearest fixed face across the adjacency (-1: not reached).
std::vector<int> rings_from(const std::vector<int>& fixed, const std::vector<std::array<std::uint32_t, 2>>& adjacency)
{
  const std::size_t F = fixed.size();
  std::vector<std::vector<std::uint32_t>> nbr(F);
  for (const auto& e : adjacency) {
    nbr[e[0]].push_back(e[1]);
    nbr[e[1]].push_back(e[0]);
  }
  std::vector<int> ring(F, -1);
  std::deque<std::uint32_t> queue;
  for (std::size_t f = 0; f < F; ++f)
    if (fixed[f] >= 0) {
      ring[f] = 0;
      queue.push_back(std::uint32_t(f));
    }
  while (!queue.empty()) {
    const std::uint32_t f = queue.front();
    queue.pop_front();
    for (const std::uint32_t h : nbr[f])
      if (ring[h] < 0) {
        ring[h] = ring[f] + 1;
        queue.push_back(h);
      }
  }
  return ring;
}

/// The faces that changed (not fixed) and, of them, those whose component in the
/// graph of changed faces touches a correction.
struct Change_figures
{
  std::size_t changed = 0, connected = 0;
  std::vector<std::size_t> within;  // within[k]: changed faces at most k rings from a correction
};

Change_figures change_figures(const std::vector<int>& before, const std::vector<int>& after,
                              const std::vector<int>& fixed, const std::vector<std::array<std::uint32_t, 2>>& adjacency,
                              int max_ring)
{
  const std::size_t F = before.size();
  const std::vector<int> ring = rings_from(fixed, adjacency);
  std::vector<std::vector<std::uint32_t>> nbr(F);
  for (const auto& e : adjacency) {
    nbr[e[0]].push_back(e[1]);
    nbr[e[1]].push_back(e[0]);
  }
  std::vector<char> changed(F, 0);
  for (std::size_t f = 0; f < F; ++f) changed[f] = fixed[f] < 0 && before[f] != after[f];
  // Flood from the corrections through changed faces.
  std::vector<char> reached(F, 0);
  std::deque<std::uint32_t> queue;
  for (std::size_t f = 0; f < F; ++f)
    if (fixed[f] >= 0) {
      reached[f] = 1;
      queue.push_back(std::uint32_t(f));
    }
  while (!queue.empty()) {
    const std::uint32_t f = queue.front();
    queue.pop_front();
    for (const std::uint32_t h : nbr[f])
      if (!reached[h] && changed[h]) {
        reached[h] = 1;
        queue.push_back(h);
      }
  }
  Change_figures c;
  c.within.assign(std::size_t(max_ring) + 1, 0);
  for (std::size_t f = 0; f < F; ++f) {
    if (!changed[f]) continue;
    ++c.changed;
    c.connected += reached[f] ? 1 : 0;
    for (int k = 0; k <= max_ring; ++k) c.within[std::size_t(k)] += ring[f] >= 0 && ring[f] <= k ? 1 : 0;
  }
  return c;
}

/// sml's solver, keeping a copy of the fine problem it was handed.
sml::Potts_solver recording_solver(std::shared_ptr<sml::Potts_problem> fine)
{
  const sml::Potts_solver inner = sml::potts_solver(sml::Sml_alpha_expansion_tag());
  return {"recording", [inner, fine](const sml::Potts_problem& p, std::vector<int>& labels,
                                     const sml::Alpha_expansion_options& options, sml::Solve_stage stage) {
            if (stage == sml::Solve_stage::fine) *fine = p;
            return inner.solve(p, labels, options, stage);
          }};
}

void round_trip(const sml::Prior& prior, double min_connected, double min_within_8)
{
  const Street& s = street();
  const int C = int(s.scene.num_classes());
  sml::Labeling_options o;
  o.prior = prior;
  const sml::Scene_labeling before = sml::label_scene(s.scene, o);
  const std::vector<int> fixed = corrections_of(before.labels, C, 20261217);
  const std::size_t n_fixed = sml::count_fixed_faces(fixed);
  ASSERT_GE(n_fixed, before.labels.size() / 100);

  auto fine = std::make_shared<sml::Potts_problem>();
  o.solver_backend = recording_solver(fine);
  const sml::Scene_labeling after = sml::label_scene(s.scene, o, fixed);
  ASSERT_EQ(after.labels.size(), before.labels.size());
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) ASSERT_EQ(after.labels[f], fixed[f]) << "face " << f << " lost its correction";

  // The hard unaries: 0 for the fixed class, more than the face's edges could save for the others.
  ASSERT_EQ(fine->num_nodes, fixed.size());
  std::vector<double> incident(fine->num_nodes, 0.0);
  for (std::size_t e = 0; e < fine->edges.size(); ++e) {
    incident[fine->edges[e][0]] += fine->weights[e];
    incident[fine->edges[e][1]] += fine->weights[e];
  }
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0)
      for (int l = 0; l < C; ++l)
        if (l == fixed[f]) ASSERT_EQ(fine->unary_cost(f, l), 0.0);
        else ASSERT_GT(fine->unary_cost(f, l), incident[f]);

  // The energy says so: the relabel is no worse than the old labels with the corrections pasted in.
  std::vector<int> pasted = before.labels;
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) pasted[f] = fixed[f];
  const double e_pasted = sml::potts_energy(*fine, pasted), e_after = sml::potts_energy(*fine, after.labels);
  EXPECT_DOUBLE_EQ(e_after, after.report.fine.energy);
  EXPECT_LE(e_after, e_pasted);
  // The report's terms still add up to the total (the fixed faces add 0 to data and prior).
  const sml::Energy_weights& w = after.report.weights;
  EXPECT_NEAR(after.report.data_energy + w.mu1 * after.report.prior_energy + w.mu2 * after.report.disc_energy +
                w.mu3 * after.report.smooth_energy,
              after.report.total_energy, 1e-6 * std::abs(after.report.total_energy) + 1e-3);

  // Where the labels changed.
  const auto adjacency = sml::mesh_face_adjacency(s.scene.mesh);
  const Change_figures c = change_figures(before.labels, after.labels, fixed, adjacency, 8);
  std::printf("[fixed labels, prior %s] %zu faces, %zu corrected; %zu other faces changed, %zu (%.1f%%) connected to "
              "a correction through changed faces; within k rings:",
              prior.name().c_str(), fixed.size(), n_fixed, c.changed, c.connected,
              c.changed ? 100.0 * double(c.connected) / double(c.changed) : 100.0);
  for (const int k : {1, 2, 4, 8})
    std::printf(" k=%d %.1f%%", k, c.changed ? 100.0 * double(c.within[std::size_t(k)]) / double(c.changed) : 100.0);
  std::printf("; energy %.3f, pasted %.3f\n", e_after, e_pasted);
  if (c.changed > 0) {
    EXPECT_GE(double(c.connected) / double(c.changed), min_connected);
    EXPECT_GE(double(c.within[8]) / double(c.changed), min_within_8);
  }
  // Deterministic: the same corrections give the same labels.
  o.solver_backend = sml::Potts_solver();
  EXPECT_EQ(sml::label_scene(s.scene, o, fixed).labels, after.labels);
}

TEST(Fixed_labels, Round_trip_keeps_every_correction_and_lowers_the_energy_prior_none)
{
  // Without a prior only the pairwise terms carry a correction to other faces:
  // every face that changed is joined to a correction by faces that changed.
  // They spread far (measured: 1367 faces for 50 corrections, 5.3% within 1
  // ring, 35.6% within 4, 73.4% within 8) because 4010 of the 5002 faces are
  // unseen: their data cost is uniform, so a correction relabels the unseen
  // region around it, as the smoothness term says it should.
  round_trip(sml::Prior("none"), 0.99, 0.6);
}

TEST(Fixed_labels, Round_trip_keeps_every_correction_and_lowers_the_energy_local_prior)
{
  // The local prior's histograms count the corrections (in the coarse labeling):
  // a correction also moves faces of its lattice cell that it does not touch
  // (measured: 95.5% of the changed faces joined to a correction, 70.3% within 8 rings).
  round_trip(sml::Prior("local"), 0.9, 0.6);
}

TEST(Fixed_labels, Tiled_solves_keep_every_correction)
{
  // The tiled solves read the fixed faces' hard rows from the terms
  // (internal::Potts_terms::set_hard_rows), region by region: every correction
  // stays, whatever tile a face falls in, with one thread or two.
  const Street& s = street();
  const int C = int(s.scene.num_classes());
  sml::Labeling_options o;
  o.tiling.tile_size = 1;
  o.tiling.halo = 1;
  const sml::Scene_labeling before = sml::label_scene(s.scene, o);
  ASSERT_TRUE(before.report.fine_tiling.tiled);
  ASSERT_GE(before.report.fine_tiling.tiles, 2u);
  const std::vector<int> fixed = corrections_of(before.labels, C, 20261225);
  ASSERT_GE(sml::count_fixed_faces(fixed), before.labels.size() / 100);
  const sml::Scene_labeling after = sml::label_scene(s.scene, o, fixed);
  std::size_t moved = 0;
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) {
      ASSERT_EQ(after.labels[f], fixed[f]) << "face " << f << " lost its correction";
      moved += before.labels[f] != fixed[f] ? 1 : 0;
    }
  EXPECT_GT(moved, 0u);  // the corrections are not the labels the run gave anyway
  // The tiled energy counts a fixed face's hard row (0 for its class, prior
  // included), as the report's terms do: they add up to it.
  const sml::Energy_weights& w = after.report.weights;
  EXPECT_NEAR(after.report.data_energy + w.mu1 * after.report.prior_energy + w.mu2 * after.report.disc_energy +
                w.mu3 * after.report.smooth_energy,
              after.report.total_energy, 1e-6 * std::abs(after.report.total_energy) + 1e-3);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(sml::label_scene(s.scene, o, fixed).labels, after.labels);
}

TEST(Fixed_labels, Argmax_keeps_them_and_every_face_fixed_gives_them_back)
{
  const Street& s = street();
  sml::Labeling_options o;
  o.method = sml::Labeling_method::argmax;
  const sml::Scene_labeling before = sml::label_scene(s.scene, o);
  const std::vector<int> fixed = corrections_of(before.labels, int(s.scene.num_classes()), 7);
  const sml::Scene_labeling after = sml::label_scene(s.scene, o, fixed);
  for (std::size_t f = 0; f < fixed.size(); ++f) {
    if (fixed[f] >= 0) ASSERT_EQ(after.labels[f], fixed[f]);
  }
  // Every face fixed (the MRF has nothing left to choose): the labels are the file's.
  sml::Labeling_options mrf;
  std::vector<int> all = corrections_of(before.labels, int(s.scene.num_classes()), 8);
  for (std::size_t f = 0; f < all.size(); ++f)
    if (all[f] < 0) all[f] = int(f % s.scene.num_classes());
  EXPECT_EQ(sml::label_scene(s.scene, mrf, all).labels, all);
}

TEST(Fixed_labels, Named_parameter_of_label_faces_and_bad_vectors)
{
  const Street& s = street();
  sml::Labeling_options o;
  o.prior = sml::Prior("none");
  const sml::Scene_labeling before = sml::label_scene(s.scene, o);
  const std::vector<int> fixed = corrections_of(before.labels, int(s.scene.num_classes()), 3);
  sml::Mesh mesh = s.scene.mesh;
  auto labels = mesh.add_property_map<sml::face_descriptor, int>("f:test_label", -1).first;
  sml::label_faces(mesh, s.scene.views, s.scene.classes, labels,
                   sml::parameters::fixed_labels(fixed, sml::parameters::prior(sml::Prior("none"))));
  const std::vector<int> expected = sml::label_scene(s.scene, o, fixed).labels;
  for (const sml::face_descriptor f : mesh.faces()) ASSERT_EQ(labels[f], expected[f.idx()]);

  EXPECT_THROW(sml::label_scene(s.scene, o, std::vector<int>(3, 0)), std::invalid_argument);
  std::vector<int> bad(fixed.size(), -1);
  bad[5] = int(s.scene.num_classes());
  EXPECT_THROW(sml::label_scene(s.scene, o, bad), std::invalid_argument);
}

// ---- the program and the two file forms ----

std::vector<int> read_labels(const fs::path& p) { return sml::read_face_labels(p, 0); }

/// `sml label` of the street into `out`, with extra arguments.
Run_result label(const fs::path& out, const std::string& extra, const fs::path& scratch)
{
  return run_sml("-q label --scene " + quoted(street().dir) + " --out " + quoted(out) + " " + extra, scratch);
}

class Fixed_labels_program : public ::testing::Test
{
protected:
  sml_test::Scratch_dir scratch;
};

TEST_F(Fixed_labels_program, Text_and_ply_forms_keep_the_corrections_and_agree)
{
  const Street& s = street();
  const Run_result first = label(scratch / "first", "", scratch.path());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::vector<int> before = read_labels(scratch / "first" / "labels.txt");
  const std::vector<int> fixed = corrections_of(before, int(s.scene.num_classes()), 11);

  // Text: by name and by index, comments, blank lines, a repeat with the same class.
  std::string text = "# corrections\n\n";
  bool by_name = true;
  int first_face = -1;
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) {
      text += std::to_string(f) + "\t" +
              (by_name ? s.scene.classes[std::size_t(fixed[f])].name : std::to_string(fixed[f])) + "  # fix\n";
      by_name = !by_name;
      if (first_face < 0) first_face = int(f);
    }
  text += std::to_string(first_face) + " " + std::to_string(fixed[std::size_t(first_face)]) + "\n";
  write_text(scratch / "fixed.txt", text);
  const Run_result r = label(scratch / "text", "--fixed-labels " + quoted(scratch / "fixed.txt"), scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<int> from_text = read_labels(scratch / "text" / "labels.txt");
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) ASSERT_EQ(from_text[f], fixed[f]) << "face " << f;
  std::ifstream report_file(scratch / "text" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["result"]["fixed_faces"], sml::count_fixed_faces(fixed));
  EXPECT_EQ(report["inputs"]["fixed_labels"]["faces"], sml::count_fixed_faces(fixed));
  EXPECT_NE(from_text, before);

  // PLY: the corrections as a labeled PLY, -1 elsewhere (as sml writes it).
  sml::write_labeled_ply(scratch / "fixed.ply", s.scene.mesh, s.scene.origin, fixed, s.scene.classes);
  const Run_result p = label(scratch / "ply", "--fixed-labels " + quoted(scratch / "fixed.ply"), scratch.path());
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_EQ(read_labels(scratch / "ply" / "labels.txt"), from_text);

  // A whole labeled.ply of sml's: every face fixed, the labels come back as they were.
  const Run_result whole =
    label(scratch / "whole", "--fixed-labels " + quoted(scratch / "first" / "labeled.ply"), scratch.path());
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  EXPECT_EQ(read_labels(scratch / "whole" / "labels.txt"), before);

  // argmax keeps them too.
  const Run_result a = label(scratch / "argmax", "--method argmax --fixed-labels " + quoted(scratch / "fixed.txt"),
                             scratch.path());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::vector<int> from_argmax = read_labels(scratch / "argmax" / "labels.txt");
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] >= 0) ASSERT_EQ(from_argmax[f], fixed[f]) << "face " << f;
}

/// Runs `sml label --fixed-labels file`; expects exit 3, every part in the message, nothing written.
void expect_refused(const fs::path& file, const std::vector<std::string>& parts, const fs::path& scratch)
{
  const fs::path out = scratch / ("out_" + file.filename().string());
  const Run_result r = label(out, "--fixed-labels " + quoted(file), scratch);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string& part : parts) EXPECT_NE(r.output.find(part), std::string::npos) << part << " in\n" << r.output;
  EXPECT_FALSE(fs::exists(out / "labels.txt"));
  EXPECT_FALSE(fs::exists(out / "labeled.ply"));
  EXPECT_FALSE(fs::exists(out / "report.json"));
}

TEST_F(Fixed_labels_program, Bad_files_exit_3_naming_file_and_line_and_write_nothing)
{
  const Street& s = street();
  const std::size_t F = s.scene.mesh.number_of_faces();
  const std::string name0 = s.scene.classes[0].name, name1 = s.scene.classes[1].name;
  write_text(scratch / "one_token.txt", "# ok\n3 " + name0 + "\n12\n");
  expect_refused(scratch / "one_token.txt", {"one_token.txt:3:", "expected 'FACE CLASS'", "'12'"}, scratch.path());
  write_text(scratch / "three_tokens.txt", "3 " + name0 + " extra\n");
  expect_refused(scratch / "three_tokens.txt", {"three_tokens.txt:1:", "expected 'FACE CLASS'"}, scratch.path());
  write_text(scratch / "not_a_face.txt", "x " + name0 + "\n");
  expect_refused(scratch / "not_a_face.txt", {"not_a_face.txt:1:", "expected 'FACE CLASS'", "'x " + name0 + "'"},
                 scratch.path());
  write_text(scratch / "unknown_class.txt", "3 unicorn\n");
  expect_refused(scratch / "unknown_class.txt", {"unknown_class.txt:1:", "unknown class 'unicorn'", name0},
                 scratch.path());
  write_text(scratch / "class_index.txt", "3 " + std::to_string(s.scene.num_classes()) + "\n");
  expect_refused(scratch / "class_index.txt", {"class_index.txt:1:", "unknown class"}, scratch.path());
  write_text(scratch / "out_of_range.txt", "1 " + name0 + "\n" + std::to_string(F) + " " + name0 + "\n");
  expect_refused(scratch / "out_of_range.txt",
                 {"out_of_range.txt:2:", "face " + std::to_string(F) + " out of range",
                  "has " + std::to_string(F) + " faces"},
                 scratch.path());
  write_text(scratch / "negative.txt", "-1 " + name0 + "\n");
  expect_refused(scratch / "negative.txt", {"negative.txt:1:", "face -1 out of range"}, scratch.path());
  write_text(scratch / "twice.txt", "7 " + name0 + "\n8 " + name0 + "\n7 " + name1 + "\n");
  expect_refused(scratch / "twice.txt",
                 {"twice.txt:3:", "face 7 is given class '" + name1 + "' here and class '" + name0 + "' on line 1"},
                 scratch.path());
  expect_refused(scratch / "missing.txt", {"missing.txt", "missing"}, scratch.path());

  // A labeled PLY of another mesh.
  {
    sml::synth::Synth_options o;
    o.faces = 1000;
    o.views = 1;
    o.width = 32;
    o.height = 24;
    sml::synth::synthesize_scene(o, scratch / "other");
    const sml::Scene other = sml::read_scene(scratch / "other");
    sml::write_labeled_ply(scratch / "other.ply", other.mesh, other.origin,
                           std::vector<int>(other.mesh.number_of_faces(), 0), other.classes);
    expect_refused(scratch / "other.ply",
                   {"other.ply", "a fixed-labels file for another mesh",
                    "it has " + std::to_string(other.mesh.number_of_faces()) + " faces",
                    "has " + std::to_string(F) + " faces"},
                   scratch.path());
  }
  // A labeled PLY of this mesh whose classes are not the scene's.
  {
    std::vector<sml::Class_info> renamed = s.scene.classes;
    renamed[1].name = "not_" + renamed[1].name;
    sml::write_labeled_ply(scratch / "renamed.ply", s.scene.mesh, s.scene.origin, std::vector<int>(F, -1), renamed);
    expect_refused(scratch / "renamed.ply", {"renamed.ply", "other classes", "'not_" + name1 + "'"}, scratch.path());
  }
}

TEST(Fixed_labels, Reader_forms_and_messages)
{
  sml_test::Scratch_dir scratch;
  const std::vector<sml::Class_info> classes = {{0, "ground", {}, {}}, {1, "wall", {}, {}}, {2, "3", {}, {}}};
  write_text(scratch / "f.txt", "0 wall\n2 0\n4 3   # the class named '3', not index 3\n\n# end\n");
  const std::vector<int> fixed = sml::read_fixed_labels(scratch / "f.txt", {5, 0, "m.ply"}, classes);
  EXPECT_EQ(fixed, (std::vector<int>{1, -1, 0, -1, 2}));
  EXPECT_EQ(sml::count_fixed_faces(fixed), 3u);
  sml_test::expect_input_error([&] { sml::read_fixed_labels(scratch / "f.txt", {4, 0, "m.ply"}, classes); },
                               {"f.txt:3:", "face 4 out of range, m.ply has 4 faces (0..3)"});
  write_text(scratch / "empty.txt", "# nothing fixed\n");
  EXPECT_EQ(sml::read_fixed_labels(scratch / "empty.txt", {3, 0, ""}, classes), (std::vector<int>(3, -1)));
}

} // namespace

} // namespace sml_fixed_labels_test
