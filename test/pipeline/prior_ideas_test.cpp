// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, the candidate priors: re-estimation rounds (Labeling_options::prior_rounds), the
// frequency and orientation parts of the per-cell local prior with their own weights
// (Local_prior_options::frequency_weight, orientation_weight) and the local_gravity prior (soft
// statistics, measured worse, were removed: the program refuses their option). Each is checked
// against what it says it does, its defaults against a run without it, and its bad values against
// the library's and the program's errors (exit 2). Needs the program built first
// (add_dependencies(test_pipeline sml_program)).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/data_term.h>
#include <sml/error.h>
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/priors/gravity_prior.h>
#include <sml/priors/local_normal_prior.h>
#include <sml/priors/prior_registry.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/task_arena.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <random>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_prior_ideas_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::run_sml;

struct Suite_data
{
  fs::path dir;
  sml::Scene scene;
  sml::Scene_labeling base;  ///< the default labeling
};
Suite_data* data = nullptr;

class Prior_ideas : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    data = new Suite_data;
    data->dir = fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("prior_ideas." + std::to_string(::getpid()));
    fs::remove_all(data->dir);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.seed = 3;
    o.faces = 8000;
    o.views = 4;
    o.width = 200;
    o.height = 150;
    o.difficulty = 1.6;  // a noisy classifier, so that re-estimation has something to change
    sml::synth::synthesize_scene(o, data->dir / "scene");
    data->scene = sml::read_scene(data->dir / "scene");
    data->base = sml::label_scene(data->scene);
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(data->dir, ec);
    delete data;
    data = nullptr;
  }
  static std::size_t differences(const std::vector<int>& a, const std::vector<int>& b)
  {
    EXPECT_EQ(a.size(), b.size());
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) n += a[i] != b[i] ? 1 : 0;
    return n;
  }
};

// ---- re-estimation -------------------------------------------------------------------------

TEST_F(Prior_ideas, one_round_is_the_default_bit_for_bit)
{
  sml::Labeling_options o;
  o.prior_rounds = 1;
  o.prior_rounds_settle = 0.5;  // read only from round 2 on
  const sml::Scene_labeling r = sml::label_scene(data->scene, o);
  EXPECT_EQ(r.labels, data->base.labels);
  EXPECT_EQ(r.report.total_energy, data->base.report.total_energy);
  ASSERT_EQ(data->base.report.rounds.size(), 1u);
  EXPECT_EQ(data->base.report.rounds[0].energy, data->base.report.fine.energy);
  // Round 1's changes are against the coarse labeling, which the fine solve starts from.
  EXPECT_GT(data->base.report.rounds[0].faces_changed, 0u);
}

// A prior that is local's, and records the labeling it is built from at every call.
struct Recording_prior
{
  std::shared_ptr<std::vector<std::vector<int>>> statistics = std::make_shared<std::vector<std::vector<int>>>();
  sml::Prior prior() const
  {
    auto seen = statistics;
    return sml::custom_prior(
      "recording_local",
      [seen](const sml::Prior_input& in) {
        seen->push_back(in.coarse_labels);
        sml::Labeling_report ignored;
        return sml::find_prior("local")->costs(in, ignored);
      },
      true, sml::default_energy_weights(sml::Prior("local")));
  }
};

TEST_F(Prior_ideas, rounds_rebuild_the_prior_from_the_last_labels_until_they_settle)
{
  // One round of the recording prior is the default local labeling.
  Recording_prior once;
  sml::Labeling_options o1;
  o1.prior = once.prior();
  const sml::Scene_labeling r1 = sml::label_scene(data->scene, o1);
  EXPECT_EQ(r1.labels, data->base.labels);
  ASSERT_EQ(once.statistics->size(), 1u);

  Recording_prior rec;
  sml::Labeling_options o;
  o.prior = rec.prior();
  o.prior_rounds = 8;
  const sml::Scene_labeling r = sml::label_scene(data->scene, o);
  const std::vector<sml::Prior_round>& rounds = r.report.rounds;
  ASSERT_GE(rounds.size(), 2u);
  ASSERT_LE(rounds.size(), 8u);
  ASSERT_EQ(rec.statistics->size(), rounds.size());  // one prior table per round
  // Round 1 is the default run; round k's prior is built from round k-1's labels.
  EXPECT_EQ((*rec.statistics)[0], (*once.statistics)[0]);
  EXPECT_EQ((*rec.statistics)[1], data->base.labels);
  EXPECT_EQ(rounds[0].energy, data->base.report.fine.energy);
  EXPECT_EQ(rounds[0].faces_changed, data->base.report.rounds[0].faces_changed);
  const std::size_t F = r.labels.size();
  for (std::size_t k = 1; k < rounds.size(); ++k) {
    const std::vector<int>& next = k + 1 < rounds.size() ? (*rec.statistics)[k + 1] : r.labels;
    EXPECT_EQ(rounds[k].faces_changed, differences((*rec.statistics)[k], next)) << "round " << k + 1;
    EXPECT_TRUE(std::isfinite(rounds[k].energy));
    // Rounds before the last changed at least 0.1% of the faces (else they would have stopped).
    if (k + 1 < rounds.size()) EXPECT_GE(double(rounds[k].faces_changed), 0.001 * double(F)) << "round " << k + 1;
  }
  // Stopped early only because the last round settled.
  if (rounds.size() < 8u) EXPECT_LT(double(rounds.back().faces_changed), 0.001 * double(F));
  EXPECT_EQ(r.report.total_energy, rounds.back().energy);
  // Deterministic, and the same on one thread.
  sml::Labeling_options again;
  again.prior_rounds = 8;
  const sml::Scene_labeling a = sml::label_scene(data->scene, again);
  EXPECT_EQ(a.labels, r.labels);
  tbb::task_arena one(1);
  one.execute([&] { EXPECT_EQ(sml::label_scene(data->scene, again).labels, r.labels); });
}

TEST_F(Prior_ideas, a_settle_fraction_of_one_stops_after_the_second_round)
{
  sml::Labeling_options o;
  o.prior_rounds = 5;
  o.prior_rounds_settle = 1.0;
  const sml::Scene_labeling r = sml::label_scene(data->scene, o);
  ASSERT_EQ(r.report.rounds.size(), 2u);
  EXPECT_LT(r.report.rounds[1].faces_changed, r.labels.size());
}

TEST_F(Prior_ideas, priors_that_read_no_labeling_solve_once)
{
  for (const char* name : {"gravity", "none"}) {
    sml::Labeling_options o;
    o.prior = name;
    const sml::Scene_labeling once = sml::label_scene(data->scene, o);
    o.prior_rounds = 4;
    const sml::Scene_labeling r = sml::label_scene(data->scene, o);
    EXPECT_EQ(r.report.rounds.size(), 1u) << name;
    EXPECT_EQ(r.labels, once.labels) << name;
  }
  sml::Labeling_options oracle;
  oracle.histograms_from = sml::Histogram_source::ground_truth;
  oracle.prior_rounds = 4;
  EXPECT_EQ(sml::label_scene(data->scene, oracle).report.rounds.size(), 1u);
}

TEST_F(Prior_ideas, bad_round_options_are_option_errors)
{
  for (const int rounds : {0, -1, 1001}) {
    sml::Labeling_options o;
    o.prior_rounds = rounds;
    try {
      sml::label_scene(data->scene, o);
      ADD_FAILURE() << rounds << " rounds accepted";
    } catch (const sml::Option_error& e) {
      EXPECT_EQ(e.parameter(), "prior_rounds");
    }
  }
  for (const double settle : {-0.1, 1.5, std::nan("")}) {
    sml::Labeling_options o;
    o.prior_rounds_settle = settle;
    try {
      sml::label_scene(data->scene, o);
      ADD_FAILURE() << "settle " << settle << " accepted";
    } catch (const sml::Option_error& e) {
      EXPECT_EQ(e.parameter(), "prior_rounds_settle");
    }
  }
}

// ---- frequency and orientation parts -------------------------------------------------------

struct Random_faces
{
  std::vector<Eigen::Vector3d> normals, centroids;
  std::vector<int> labels;
  Random_faces(std::size_t F, int C, unsigned seed)
  {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    std::uniform_int_distribution<int> l(0, C - 1);
    for (std::size_t f = 0; f < F; ++f) {
      normals.emplace_back(n(rng), n(rng), n(rng));
      centroids.emplace_back(u(rng), u(rng), u(rng));
      labels.push_back(l(rng));
    }
  }
};

TEST_F(Prior_ideas, the_two_parts_are_weighted_as_documented)
{
  const int C = 4;
  const Random_faces faces(20000, C, 7);
  sml::Local_prior_options o;
  o.cell_fraction = 0.5;
  o.epsilon = 1e-30;  // no floor within the range of these costs
  const auto costs = [&](double wf, double wo, sml::Histogram_normalization norm) {
    sml::Local_prior_options w = o;
    w.frequency_weight = wf;
    w.orientation_weight = wo;
    w.normalization = norm;
    return sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, C, w);
  };
  using N = sml::Histogram_normalization;
  const std::vector<float> both = costs(1, 1, N::per_cell), freq = costs(1, 0, N::per_cell),
                           orient = costs(0, 1, N::per_cell), mixed = costs(2, 0.5, N::per_cell);
  // The defaults are the weights 1 and 1; per_class is the orientation part alone, bit for bit.
  EXPECT_EQ(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, C, o), both);
  EXPECT_EQ(costs(0, 1, N::per_class), orient);
  EXPECT_EQ(costs(5, 1, N::per_class), orient);  // per_class has no frequency part
  std::size_t checked = 0;
  for (std::size_t i = 0; i < both.size(); ++i) {
    if (!(both[i] < 60.f)) continue;  // a class absent from the cell: the floor for every weight
    EXPECT_NEAR(both[i], freq[i] + orient[i], 1e-4) << i;
    EXPECT_NEAR(mixed[i], 2 * freq[i] + 0.5 * orient[i], 1e-4) << i;
    ++checked;
  }
  EXPECT_GT(checked, both.size() / 2);
  // The frequency part alone is -log(n_kl / n_k): the same for every face of a cell and class.
  const sml::Local_normal_histograms h =
    sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, C, o);
  for (std::size_t f = 0; f < 200; ++f) {
    double cell_total = 0;
    for (int l = 0; l < C; ++l) cell_total += double(h.class_total(h.face_cell[f], l));
    for (int l = 0; l < C; ++l)
      EXPECT_NEAR(freq[f * C + l], std::log(cell_total / double(h.class_total(h.face_cell[f], l))), 1e-5);
  }
}

TEST_F(Prior_ideas, bad_part_weights_are_option_errors)
{
  const Random_faces faces(100, 3, 1);
  for (const double w : {-1.0, std::nan(""), HUGE_VAL})
    for (const bool frequency : {true, false}) {
      sml::Local_prior_options o;
      (frequency ? o.frequency_weight : o.orientation_weight) = w;
      try {
        sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 3, o);
        ADD_FAILURE() << w << " accepted";
      } catch (const sml::Option_error& e) {
        EXPECT_EQ(e.parameter(), frequency ? "frequency_weight" : "orientation_weight");
      }
    }
}

// ---- local_gravity -------------------------------------------------------------------------

TEST_F(Prior_ideas, local_gravity_is_local_plus_twice_gravity)
{
  auto checked = std::make_shared<int>(0);
  sml::Labeling_options o;
  o.prior = sml::custom_prior(
    "check",
    [checked](const sml::Prior_input& in) {
      sml::Labeling_report ignored;
      const std::vector<float> local = sml::find_prior("local")->costs(in, ignored);
      const std::vector<float> gravity = sml::find_prior("gravity")->costs(in, ignored);
      const std::vector<float> both = sml::find_prior("local_gravity")->costs(in, ignored);
      EXPECT_EQ(both.size(), local.size());
      for (std::size_t i = 0; i < both.size() && i < local.size(); ++i) EXPECT_EQ(both[i], local[i] + 2.0f * gravity[i]);
      ++*checked;
      return local;
    },
    true);
  sml::label_scene(data->scene, o);
  EXPECT_EQ(*checked, 1);
  const sml::Prior_entry* e = sml::find_prior("local_gravity");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->default_weights.mu1, 0.2);
  sml::Labeling_options lg;
  lg.prior = "local_gravity";
  EXPECT_NE(sml::label_scene(data->scene, lg).report.total_energy, data->base.report.total_energy);
}

// ---- the program ---------------------------------------------------------------------------

TEST_F(Prior_ideas, program_options_report_and_bad_values)
{
  const fs::path scene = data->dir / "scene";
  const fs::path plain = data->dir / "plain", rounds = data->dir / "rounds", explicit_defaults = data->dir / "defaults";
  ASSERT_EQ(run_sml("label --scene " + quoted(scene) + " --out " + quoted(plain), data->dir).exit_code, 0);
  ASSERT_EQ(run_sml("label --scene " + quoted(scene) + " --out " + quoted(explicit_defaults) +
                      " --prior-rounds 1 --frequency-weight 1 --orientation-weight 1",
                    data->dir)
              .exit_code,
            0);
  EXPECT_EQ(sml_test::read_text(plain / "labels.txt"), sml_test::read_text(explicit_defaults / "labels.txt"));
  const sml_test::Run_result r =
    run_sml("label --scene " + quoted(scene) + " --out " + quoted(rounds) + " --prior-rounds 6", data->dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(rounds / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& list = report["result"]["prior_rounds"];
  ASSERT_TRUE(list.is_array());
  ASSERT_GE(list.size(), 2u);
  EXPECT_EQ(report["parameters"]["prior_rounds"], 6);
  for (std::size_t k = 0; k < list.size(); ++k) {
    EXPECT_TRUE(list[k]["energy"].is_number());
    EXPECT_TRUE(list[k]["faces_changed"].is_number_unsigned());
    EXPECT_NE(r.output.find("prior round " + std::to_string(k + 1) + " of at most 6: energy "), std::string::npos)
      << r.output;
  }
  EXPECT_EQ(report["result"]["energy"]["total"], list.back()["energy"]);
  struct Bad { const char* option; const char* named; };
  for (const Bad& b : {Bad{"--prior-rounds 0", "--prior-rounds"}, Bad{"--prior-rounds 1001", "--prior-rounds"},
                       Bad{"--prior-rounds-settle 2", "--prior-rounds-settle"},
                       Bad{"--frequency-weight -1", "--frequency-weight"},
                       Bad{"--orientation-weight nan", "--orientation-weight"},
                       // soft statistics were removed (doc/results.md): the option is unknown
                       Bad{"--histogram-counting hard", "--histogram-counting"}}) {
    const fs::path out = data->dir / "bad";
    const sml_test::Run_result bad =
      run_sml("label --scene " + quoted(scene) + " --out " + quoted(out) + " " + b.option, data->dir);
    EXPECT_EQ(bad.exit_code, 2) << b.option << ": " << bad.output;
    EXPECT_NE(bad.output.find(b.named), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(out / "labels.txt")) << b.option;
  }
}

// ---- the named parameters of the property-map API ----------------------------------------

struct Face_graph_run
{
  std::vector<int> labels;
  std::size_t rounds = 0;
};

/// label_faces on a copy of the suite's mesh with the named parameters `np`.
template <typename NamedParameters>
Face_graph_run label_faces_with(const NamedParameters& np)
{
  sml::Mesh mesh = data->scene.mesh;
  auto map = mesh.add_property_map<sml::face_descriptor, int>("f:prior_ideas_label", -1).first;
  const sml::Labeling_report report = sml::label_faces(mesh, data->scene.views, data->scene.classes, map, np);
  Face_graph_run run;
  run.rounds = report.rounds.size();
  run.labels.resize(mesh.number_of_faces());
  for (const sml::face_descriptor f : mesh.faces()) run.labels[f.idx()] = map[f];
  return run;
}

/// The program's labels.txt on the suite's scene with `flags`.
std::vector<int> program_labels(const std::string& name, const std::string& flags)
{
  const fs::path out = data->dir / name;
  const sml_test::Run_result r =
    run_sml("-q label --scene " + quoted(data->dir / "scene") + " --out " + quoted(out) + " " + flags, data->dir);
  EXPECT_EQ(r.exit_code, 0) << flags << ": " << r.output;
  return r.exit_code == 0 ? sml::read_face_labels(out / "labels.txt", 0) : std::vector<int>();
}

TEST_F(Prior_ideas, named_parameters_give_the_programs_labels)
{
  namespace np = sml::parameters;
  const std::vector<int> plain = program_labels("np_default", "");
  ASSERT_EQ(label_faces_with(np::default_values()).labels, plain);
  struct Case
  {
    const char* flags;
    Face_graph_run run;
  };
  const Case cases[] = {
    {"--prior-rounds 4 --prior-rounds-settle 0", label_faces_with(np::prior_rounds(4, np::prior_rounds_settle(0.0)))},
    {"--prior-rounds 4 --prior-rounds-settle 1", label_faces_with(np::prior_rounds(4, np::prior_rounds_settle(1.0)))},
    {"--frequency-weight 2", label_faces_with(np::frequency_weight(2.0))},
    {"--orientation-weight 0.5", label_faces_with(np::orientation_weight(0.5))},
    {"--prior local_gravity", label_faces_with(np::prior(sml::Prior("local_gravity")))}};
  for (const Case& c : cases) {
    const std::vector<int> expected = program_labels("np", c.flags);
    EXPECT_NE(expected, plain) << c.flags << " changes the default's labels on this scene";
    EXPECT_EQ(c.run.labels, expected) << c.flags;
  }
  // Both are read: settle 0 runs every round, settle 1 stops after the second (the default 0.001 stops
  // after the third on this scene).
  EXPECT_EQ(cases[0].run.rounds, 4u);
  EXPECT_EQ(cases[1].run.rounds, 2u);
  // Through label_faces_from_costs too (the same options, the data costs given).
  sml::Mesh mesh = data->scene.mesh;
  auto map = mesh.add_property_map<sml::face_descriptor, int>("f:prior_ideas_costs", -1).first;
  // The data costs the pipeline makes from the posteriors (run_labeling), bit for bit.
  const std::vector<float> costs =
    sml::data_costs_from_posteriors(data->base.posteriors, sml::Labeling_options().data_epsilon);
  sml::label_faces_from_costs(mesh, costs, data->scene.classes, map,
                              np::prior_rounds(4, np::prior_rounds_settle(0.0)));
  std::vector<int> from_costs(mesh.number_of_faces());
  for (const sml::face_descriptor f : mesh.faces()) from_costs[f.idx()] = map[f];
  EXPECT_EQ(from_costs, cases[0].run.labels);
}

} // namespace

} // namespace sml_prior_ideas_test
