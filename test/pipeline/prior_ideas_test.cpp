// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, the candidate priors: re-estimation rounds (Labeling_options::prior_rounds), the
// frequency and orientation parts of the per-cell local prior with their own weights
// (Local_prior_options::frequency_weight, orientation_weight), soft statistics
// (Local_prior_options::counting) and the local_gravity prior. Each is checked against what it
// says it does, its defaults against a run without it, and its bad values against the library's
// and the program's errors (exit 2). Needs the program built first (add_dependencies(test_pipeline
// sml_program)).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/error.h>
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

// ---- soft statistics -----------------------------------------------------------------------

TEST_F(Prior_ideas, soft_histograms_of_one_hot_weights_are_the_hard_ones)
{
  const int C = 3;
  const Random_faces faces(30000, C, 11);
  sml::Local_prior_options o;
  o.cell_fraction = 0.3;
  std::vector<float> one_hot(faces.labels.size() * C, 0.f);
  for (std::size_t f = 0; f < faces.labels.size(); ++f) one_hot[f * C + std::size_t(faces.labels[f])] = 1.f;
  const sml::Local_normal_histograms hard =
    sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, C, o);
  const sml::Local_normal_histograms soft =
    sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, one_hot, C, o);
  ASSERT_EQ(soft.counts.size(), hard.counts.size());
  for (std::size_t i = 0; i < hard.counts.size(); ++i) ASSERT_EQ(soft.counts[i], hard.counts[i] << 31) << i;
  EXPECT_EQ(soft.face_cell, hard.face_cell);
  // Half the weight on a second class: that class's counts are half as large, exactly, on any thread count.
  std::vector<float> halves = one_hot;
  for (std::size_t f = 0; f < faces.labels.size(); ++f) {
    halves[f * C + std::size_t(faces.labels[f])] = 0.5f;
    halves[f * C + std::size_t((faces.labels[f] + 1) % C)] = 0.5f;
  }
  const sml::Local_normal_histograms h2 =
    sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, halves, C, o);
  tbb::task_arena one(1);
  one.execute([&] {
    EXPECT_EQ(sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, halves, C, o).counts, h2.counts);
  });
  std::uint64_t total = 0;
  for (const std::uint64_t c : h2.counts) total += c;
  std::uint64_t hard_total = 0;
  for (const std::uint64_t c : hard.counts) hard_total += c;
  EXPECT_EQ(total, hard_total << 31);  // each face still adds 1 in all
  // Weights out of [0, 1] or of the wrong size are refused.
  std::vector<float> bad = one_hot;
  bad[5] = 1.5f;
  EXPECT_THROW(sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, bad, C, o),
               std::invalid_argument);
  bad[5] = std::nanf("");
  EXPECT_THROW(sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, bad, C, o),
               std::invalid_argument);
  bad.pop_back();
  EXPECT_THROW(sml::build_soft_local_normal_histograms(faces.normals, faces.centroids, bad, C, o),
               std::invalid_argument);
}

TEST_F(Prior_ideas, class_weights_are_the_softmaxes_they_say)
{
  // Four faces in a path 0-1-2-3, three classes.
  const std::vector<float> costs = {0.f, 1.f, 2.f,  3.f, 0.f, 0.f,  0.5f, 0.5f, 0.5f,  9.f, 9.f, 0.f};
  const std::vector<float> p = sml::posterior_class_weights(costs, 3);
  for (std::size_t f = 0; f < 4; ++f) {
    double z = 0;
    for (int l = 0; l < 3; ++l) z += std::exp(-double(costs[f * 3 + l]));
    for (int l = 0; l < 3; ++l) EXPECT_NEAR(p[f * 3 + l], std::exp(-double(costs[f * 3 + l])) / z, 1e-6);
  }
  const std::vector<int> labels = {0, 1, 1, 2};
  const std::vector<std::array<std::uint32_t, 2>> edges = {{{0, 1}}, {{1, 2}}, {{2, 3}}, {{3, 3}}};
  const double s = 0.7;
  const std::vector<float> q = sml::conditional_class_weights(costs, labels, edges, 3, s);
  const std::vector<std::vector<int>> neighbours = {{1}, {0, 2}, {1, 3}, {2}};  // the self-pair counts nothing
  for (std::size_t f = 0; f < 4; ++f) {
    double e[3], z = 0;
    for (int l = 0; l < 3; ++l) {
      e[l] = costs[f * 3 + l];
      for (const int g : neighbours[f]) e[l] += labels[std::size_t(g)] != l ? s : 0.0;
      z += std::exp(-e[l]);
    }
    for (int l = 0; l < 3; ++l) EXPECT_NEAR(q[f * 3 + l], std::exp(-e[l]) / z, 1e-6) << f << " " << l;
  }
  EXPECT_THROW(sml::conditional_class_weights(costs, {0, 1, 3, 0}, edges, 3, s), std::invalid_argument);
  EXPECT_THROW(sml::conditional_class_weights(costs, labels, {{{0, 7}}}, 3, s), std::invalid_argument);
  EXPECT_THROW(sml::posterior_class_weights({1.f, 2.f}, 3), std::invalid_argument);
}

TEST_F(Prior_ideas, soft_counting_changes_the_prior_and_stays_deterministic)
{
  for (const auto counting : {sml::Histogram_counting::posterior, sml::Histogram_counting::conditional}) {
    sml::Labeling_options o;
    o.local.counting = counting;
    const sml::Scene_labeling r = sml::label_scene(data->scene, o);
    EXPECT_NE(r.report.total_energy, data->base.report.total_energy);
    tbb::task_arena one(1);
    one.execute([&] { EXPECT_EQ(sml::label_scene(data->scene, o).labels, r.labels); });
  }
  // The oracle reads the ground truth, whatever the counting.
  sml::Labeling_options hard, soft;
  hard.histograms_from = soft.histograms_from = sml::Histogram_source::ground_truth;
  soft.local.counting = sml::Histogram_counting::conditional;
  EXPECT_EQ(sml::label_scene(data->scene, soft).labels, sml::label_scene(data->scene, hard).labels);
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
                      " --prior-rounds 1 --frequency-weight 1 --orientation-weight 1 --histogram-counting hard",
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
                       Bad{"--histogram-counting soft", "--histogram-counting"}}) {
    const fs::path out = data->dir / "bad";
    const sml_test::Run_result bad =
      run_sml("label --scene " + quoted(scene) + " --out " + quoted(out) + " " + b.option, data->dir);
    EXPECT_EQ(bad.exit_code, 2) << b.option << ": " << bad.output;
    EXPECT_NE(bad.output.find(b.named), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(out / "labels.txt")) << b.option;
  }
}

} // namespace

} // namespace sml_prior_ideas_test
