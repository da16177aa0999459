// SPDX-License-Identifier: GPL-3.0-or-later
// The labeling end to end on a small synthesized street (about 30k faces, 6
// views of 320x240, written with synthesize_scene and read back): argmax is
// above chance and below perfect, the MRF beats argmax by the margin measured
// (the regression test of issue 3), every prior runs, the energies are
// consistent, the oracle runs, label_faces fills a property map, and the
// labels do not depend on the thread count.
#include "io/io_test_util.h"

#include <sml/data_term.h>
#include <sml/evaluation.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/priors/local_normal_prior.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <memory>
#include <random>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_label_scene_test {

namespace {

namespace fs = std::filesystem;

/// The scene, its argmax and default-MRF labelings, made once for the suite.
struct Street
{
  fs::path dir;
  sml::Scene scene;
  std::unique_ptr<sml::Visibility_context> context;
  sml::Scene_labeling argmax, mrf;

  double mean_iou(const std::vector<int>& labels) const
  {
    return sml::evaluate_labels(scene, *context, labels).pixels.mean_iou;
  }
};

class Labeling_street : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    s = new Street;
    s->dir = fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("street." + std::to_string(::getpid()));
    fs::remove_all(s->dir);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.seed = 1;
    o.faces = 30000;
    o.views = 6;
    o.width = 320;
    o.height = 240;
    sml::synth::synthesize_scene(o, s->dir);
    s->scene = sml::read_scene(s->dir);
    s->context = std::make_unique<sml::Visibility_context>(s->scene.mesh);
    sml::Labeling_options argmax;
    argmax.method = sml::Labeling_method::argmax;
    s->argmax = sml::label_scene(s->scene, argmax);
    s->mrf = sml::label_scene(s->scene);
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(s->dir, ec);
    delete s;
    s = nullptr;
  }

  static void expect_valid_labels(const std::vector<int>& labels)
  {
    ASSERT_EQ(labels.size(), s->scene.mesh.number_of_faces());
    for (int l : labels) {
      ASSERT_GE(l, 0);
      ASSERT_LT(l, s->scene.num_classes());
    }
  }

  static Street* s;
};
Street* Labeling_street::s = nullptr;

TEST_F(Labeling_street, argmax_is_clearly_above_chance_and_clearly_below_perfect)
{
  expect_valid_labels(s->argmax.labels);
  // Chance: uniformly random labels (measured 0.129 mean IoU).
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, s->scene.num_classes() - 1);
  std::vector<int> random(s->argmax.labels.size());
  for (int& l : random) l = pick(rng);
  const double chance = s->mean_iou(random), argmax = s->mean_iou(s->argmax.labels);
  RecordProperty("chance_mean_iou", std::to_string(chance));
  RecordProperty("argmax_mean_iou", std::to_string(argmax));
  // Measured: argmax 0.491 on this scene (0.44 to 0.51 over seeds 1-5, 5 or 6 views).
  EXPECT_GT(argmax, chance + 0.2) << "chance " << chance;
  EXPECT_GT(argmax, 0.38);
  EXPECT_LT(argmax, 0.62);
  EXPECT_GT(s->argmax.report.unseen_faces, 0u);  // the street extends beyond the views
}

TEST_F(Labeling_street, mrf_with_the_local_prior_beats_argmax)
{
  expect_valid_labels(s->mrf.labels);
  const double argmax = s->mean_iou(s->argmax.labels), mrf = s->mean_iou(s->mrf.labels);
  RecordProperty("mrf_mean_iou", std::to_string(mrf));
  // Measured on this scene: mrf 0.920 against argmax 0.491, a margin of 0.429
  // (0.30 to 0.43 over seeds 1-5 with 6 views); pinned at half of it.
  EXPECT_GE(mrf - argmax, 0.21) << "mrf " << mrf << " argmax " << argmax;
  EXPECT_LT(mrf, 0.99);  // not a trivial scene
}

TEST_F(Labeling_street, every_prior_runs_and_returns_valid_labels)
{
  const double argmax = s->mean_iou(s->argmax.labels);
  for (sml::Prior_kind prior :
       {sml::Prior_kind::none, sml::Prior_kind::local, sml::Prior_kind::gravity, sml::Prior_kind::global,
        sml::Prior_kind::robust}) {
    SCOPED_TRACE(sml::prior_name(prior));
    sml::Labeling_options o;
    o.prior = prior;
    const sml::Scene_labeling r = sml::label_scene(s->scene, o);
    expect_valid_labels(r.labels);
    const sml::Energy_weights w = sml::default_energy_weights(prior);
    EXPECT_EQ(r.report.weights.mu1, w.mu1);
    EXPECT_EQ(r.report.weights.mu2, w.mu2);
    EXPECT_EQ(r.report.weights.mu3, w.mu3);
    EXPECT_GT(r.report.fine.sweeps, 0);
    const double iou = s->mean_iou(r.labels);
    RecordProperty(std::string(sml::prior_name(prior)) + "_mean_iou", std::to_string(iou));
    // Every prior smooths the noisy argmax. Measured mean IoU: none 0.847,
    // local 0.920, gravity 0.962, global 0.755 (argmax 0.491).
    EXPECT_GT(iou, argmax + 0.1);
  }
}

TEST_F(Labeling_street, energies_decrease_and_beat_the_argmax_labels_on_the_same_problem)
{
  const sml::Labeling_report& r = s->mrf.report;
  ASSERT_FALSE(r.fine.sweep_energies.empty());
  for (std::size_t i = 1; i < r.fine.sweep_energies.size(); ++i)
    EXPECT_LE(r.fine.sweep_energies[i], r.fine.sweep_energies[i - 1]) << "sweep " << i;
  for (std::size_t i = 1; i < r.coarse.sweep_energies.size(); ++i)
    EXPECT_LE(r.coarse.sweep_energies[i], r.coarse.sweep_energies[i - 1]) << "coarse sweep " << i;
  EXPECT_LE(r.fine.energy, r.fine.initial_energy);

  // The fine problem, rebuilt from the documented stages: data costs, coarse
  // labeling (data + Potts), local histograms of it, then data + mu1 prior and
  // the discontinuity-aware Potts weights.
  const sml::Labeling_options o;
  const int C = s->scene.num_classes();
  const sml::Class_evidence ev = sml::accumulate_class_evidence(s->scene, *s->context);
  const std::vector<float> costs = sml::data_costs(ev, o.data_epsilon);
  const sml::Face_geometry g = sml::compute_face_geometry(s->scene.mesh, s->context->triangles());
  sml::Potts_problem coarse;
  coarse.num_nodes = g.normals.size();
  coarse.num_labels = C;
  coarse.unary.assign(costs.begin(), costs.end());
  coarse.edges = g.adjacency;
  coarse.weights = sml::potts_edge_weights(g.adjacency, g.normals, 0.0, o.coarse_smoothness);
  std::vector<int> coarse_labels;
  sml::alpha_expansion(coarse, coarse_labels, o.solver);
  ASSERT_EQ(o.prior, sml::Prior_kind::local);  // the default: the paper's local histograms
  sml::Local_prior_options local = o.local;
  local.frame = r.frame;  // the scene frame the pipeline computed (report.json's result.frame)
  const std::vector<float> prior = sml::local_normal_prior(g.normals, g.centroids, coarse_labels, C, local);
  sml::Potts_problem fine = coarse;
  for (std::size_t i = 0; i < fine.unary.size(); ++i) fine.unary[i] = costs[i] + float(r.weights.mu1) * prior[i];
  fine.weights = sml::potts_edge_weights(g.adjacency, g.normals, r.weights.mu2, r.weights.mu3);

  const double fine_energy = sml::potts_energy(fine, s->mrf.labels);
  EXPECT_NEAR(fine_energy, r.fine.energy, 1e-9 * std::abs(fine_energy));
  EXPECT_NEAR(r.total_energy,
              r.data_energy + r.weights.mu1 * r.prior_energy + r.weights.mu2 * r.disc_energy +
                r.weights.mu3 * r.smooth_energy,
              1e-6 * std::abs(r.total_energy));
  const double argmax_energy = sml::potts_energy(fine, s->argmax.labels);
  EXPECT_LT(r.fine.energy, argmax_energy);
}

TEST_F(Labeling_street, histograms_from_ground_truth_run_as_an_oracle)
{
  sml::Labeling_options o;
  o.prior = sml::Prior_kind::local;  // the oracle is the paper's prior with ground-truth histograms
  o.histograms_from = sml::Histogram_source::ground_truth;
  const sml::Scene_labeling oracle = sml::label_scene(s->scene, o);
  expect_valid_labels(oracle.labels);
  EXPECT_GT(oracle.report.local.counted_faces, 0u);
  const double iou = s->mean_iou(oracle.labels);
  RecordProperty("oracle_mean_iou", std::to_string(iou));  // measured 0.938
  EXPECT_GT(iou, s->mean_iou(s->argmax.labels) + 0.1);
  // Without ground-truth faces the oracle is refused.
  EXPECT_THROW(sml::label_views(s->scene.mesh, s->scene.views, s->scene.classes, o), std::invalid_argument);
}

TEST_F(Labeling_street, label_faces_fills_a_face_property_map_with_the_scene_labels)
{
  sml::Mesh mesh = s->scene.mesh;
  auto label_map = mesh.add_property_map<sml::face_descriptor, int>("f:label", -1).first;
  const sml::Labeling_report report = sml::label_faces(mesh, s->scene.views, s->scene.classes, label_map);
  EXPECT_EQ(report.faces, mesh.number_of_faces());
  EXPECT_DOUBLE_EQ(report.fine.energy, s->mrf.report.fine.energy);
  const auto found = mesh.property_map<sml::face_descriptor, int>("f:label");
  ASSERT_TRUE(found.second);
  std::size_t differ = 0;
  for (sml::face_descriptor f : mesh.faces())
    if (found.first[f] != s->mrf.labels[f.idx()]) ++differ;
  EXPECT_EQ(differ, 0u);
}

TEST_F(Labeling_street, same_labels_with_one_and_two_threads)
{
  auto run = [](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return sml::label_scene(s->scene);
  };
  const sml::Scene_labeling one = run(1), two = run(2);
  EXPECT_EQ(one.labels, two.labels);
  EXPECT_EQ(one.report.fine.sweep_energies, two.report.fine.sweep_energies);
  EXPECT_EQ(one.posteriors, two.posteriors);
  EXPECT_EQ(one.labels, s->mrf.labels);
}

} // namespace

} // namespace sml_label_scene_test
