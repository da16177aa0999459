// SPDX-License-Identifier: GPL-3.0-or-later
// The checklists of doc/architecture.md, each proven from this file without
// touching the library: a prior of our own (registered, or passed as a table
// or a callable), an input format of our own (a Likelihood_source) and the
// in-memory sources, and a solver of our own (a Potts_solver), each run
// through the one pipeline by label_scene.
#include <sml/error.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/likelihood_source.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/priors/prior_registry.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <unistd.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_extension_points_test {

namespace {

namespace fs = std::filesystem;

class Extension_points : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    dir = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("extension." + std::to_string(::getpid())));
    fs::remove_all(*dir);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.seed = 5;
    o.faces = 8000;
    o.views = 3;
    o.width = 160;
    o.height = 120;
    sml::synth::synthesize_scene(o, *dir);
    scene = new sml::Scene(sml::read_scene(*dir));
    reference = new sml::Scene_labeling(sml::label_scene(*scene));
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*dir, ec);
    delete reference;
    delete scene;
    delete dir;
  }
  static std::size_t faces() { return scene->mesh.number_of_faces(); }
  static int classes() { return scene->num_classes(); }

  static fs::path* dir;
  static sml::Scene* scene;
  static sml::Scene_labeling* reference;
};
fs::path* Extension_points::dir = nullptr;
sml::Scene* Extension_points::scene = nullptr;
sml::Scene_labeling* Extension_points::reference = nullptr;

// --- How to add a prior ----------------------------------------------------

/// A toy prior: every class but `favourite` costs 1.
std::vector<float> favour(std::size_t faces, int classes, int favourite)
{
  std::vector<float> costs(faces * std::size_t(classes), 1.f);
  for (std::size_t f = 0; f < faces; ++f) costs[f * classes + favourite] = 0.f;
  return costs;
}

TEST_F(Extension_points, a_registered_prior_is_chosen_by_name_with_its_own_weights)
{
  std::atomic<int> calls{0};
  std::size_t coarse_size = 0;
  sml::Prior_entry e;
  e.name = "toy_favour_wall";
  e.description = "every class but wall costs 1 (a test prior)";
  e.default_weights = {50.0, 0.2, 1.0};
  e.needs_coarse = [](const sml::Labeling_options&) { return true; };
  e.costs = [&](const sml::Prior_input& in, sml::Labeling_report&) {
    ++calls;
    coarse_size = in.coarse_labels.size();
    return favour(in.num_faces(), in.num_classes(), 1);
  };
  if (!sml::find_prior(e.name)) sml::register_prior(e);
  EXPECT_THROW(sml::register_prior(e), std::invalid_argument);  // names are unique
  bool listed = false;
  for (const sml::Prior_entry* p : sml::registered_priors()) listed |= p->name == e.name;
  EXPECT_TRUE(listed);

  sml::Labeling_options o;
  o.prior = "toy_favour_wall";
  const sml::Scene_labeling r = sml::label_scene(*scene, o);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(coarse_size, faces());  // it asked for the coarse labeling and got one
  EXPECT_EQ(r.report.weights.mu1, 50.0);
  std::size_t wall = 0;
  for (int l : r.labels) wall += l == 1;
  EXPECT_EQ(wall, faces());  // a prior of weight 50 wins everywhere
  EXPECT_GT(r.report.prior_energy, -1.0);
  EXPECT_EQ(r.report.prior_energy, 0.0);
}

TEST_F(Extension_points, an_unknown_prior_is_refused_before_any_work)
{
  sml::Labeling_options o;
  o.prior = "no_such_prior";
  std::atomic<int> views{0};
  o.data.progress = [&](std::size_t, std::size_t) { ++views; };
  try {
    sml::label_scene(*scene, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_prior"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("local"), std::string::npos) << "lists the registered priors: " << e.what();
  }
  EXPECT_EQ(views.load(), 0);
}

TEST_F(Extension_points, a_custom_table_and_a_custom_callable_are_priors_too)
{
  sml::Labeling_options o;
  o.prior = sml::custom_prior("table", favour(faces(), classes(), 2), {50.0, 0.2, 1.0});
  const sml::Scene_labeling r = sml::label_scene(*scene, o);
  for (int l : r.labels) ASSERT_EQ(l, 2);
  EXPECT_THROW(
    {
      o.prior = sml::custom_prior("short table", std::vector<float>(7, 0.f));
      sml::label_scene(*scene, o);
    },
    std::invalid_argument);

  // The paper's prior rebuilt by a callable on the coarse labeling gives the built-in's labels.
  o.prior = sml::custom_prior(
    "my local",
    [](const sml::Prior_input& in) {
      sml::Local_prior_options local = in.options.local;
      local.frame = sml::prior_frame(in);  // the scene's frame, as the built-in
      return sml::local_normal_prior(in.geometry.normals, in.geometry.centroids, in.coarse_labels, in.num_classes(),
                                     local);
    },
    true, sml::default_energy_weights(sml::Prior("local")));
  EXPECT_EQ(sml::label_scene(*scene, o).labels, reference->labels);
}

// --- How to add an input format --------------------------------------------

/// A toy format: likelihoods/<stem>.txt with "W H C" then W*H*C scores.
class Text_likelihood_source : public sml::Likelihood_source
{
public:
  std::optional<sml::Likelihood_image> load(std::size_t index, const sml::View& view, int num_classes) const override
  {
    std::ifstream in(origin(index, view));
    int w = 0, h = 0, c = 0;
    if (!(in >> w >> h >> c) || c != num_classes) throw sml::Input_error(origin(index, view), "bad header");
    std::vector<float> scores(std::size_t(w) * h * c);
    for (float& s : scores) in >> s;
    return sml::Likelihood_image::from_float32(w, h, c, std::move(scores));
  }
  std::filesystem::path origin(std::size_t, const sml::View& view) const override
  {
    return fs::path(view.likelihood_path).replace_extension(".txt");
  }
};

TEST_F(Extension_points, a_source_of_our_own_and_the_memory_sources_give_the_files_labels)
{
  std::vector<sml::Likelihood_image> images;
  for (const sml::View& v : scene->views) {
    images.push_back(sml::read_likelihood_image(v.likelihood_path, classes()));
    const sml::Likelihood_image& im = images.back();
    std::ofstream out(fs::path(v.likelihood_path).replace_extension(".txt"));
    out.precision(9);
    out << im.width() << " " << im.height() << " " << im.num_classes() << "\n";
    for (int y = 0; y < im.height(); ++y)
      for (int x = 0; x < im.width(); ++x)
        for (int c = 0; c < im.num_classes(); ++c) out << im.score(x, y, c) << " ";
  }
  sml::Labeling_options o;
  o.data.likelihoods = std::make_shared<Text_likelihood_source>();
  const sml::Scene_labeling text = sml::label_scene(*scene, o);
  EXPECT_EQ(text.labels, reference->labels);
  // The text holds the scores as float32 where the files may be uint8 or
  // float16: sums in another precision, the same posteriors to float rounding.
  ASSERT_EQ(text.posteriors.size(), reference->posteriors.size());
  for (std::size_t i = 0; i < text.posteriors.size(); ++i)
    ASSERT_NEAR(text.posteriors[i], reference->posteriors[i], 1e-5) << "entry " << i;

  o.data.likelihoods = std::make_shared<sml::Memory_likelihood_source>(images);
  EXPECT_EQ(sml::label_scene(*scene, o).labels, reference->labels);

  std::atomic<int> calls{0};
  o.data.likelihoods = std::make_shared<sml::Memory_likelihood_source>(
    [&](std::size_t i) -> std::optional<sml::Likelihood_image> {
      ++calls;
      return images[i];
    },
    "callback");
  EXPECT_EQ(sml::label_scene(*scene, o).labels, reference->labels);
  EXPECT_EQ(calls.load(), int(scene->views.size()));  // once per view

  // A source's errors name what it says.
  o.data.likelihoods = std::make_shared<sml::Memory_likelihood_source>(
    [&](std::size_t) -> std::optional<sml::Likelihood_image> {
      return sml::Likelihood_image::from_float32(4, 3, classes() + 1, std::vector<float>(12 * (classes() + 1), 1.f));
    },
    "network");
  try {
    sml::label_scene(*scene, o);
    FAIL() << "no exception";
  } catch (const sml::Input_error& e) {
    EXPECT_NE(std::string(e.what()).find("network: view "), std::string::npos) << e.what();
  }
}

// --- How to add a solver ----------------------------------------------------

/// Iterated conditional modes: each node takes its best label given its neighbours, until nothing changes.
sml::Alpha_expansion_result icm(const sml::Potts_problem& p, std::vector<int>& labels)
{
  if (labels.empty()) labels = sml::argmin_unary_labels(p);
  sml::Alpha_expansion_result r;
  r.initial_energy = sml::potts_energy(p, labels);
  std::vector<std::vector<std::pair<std::uint32_t, double>>> nbr(p.num_nodes);
  for (std::size_t e = 0; e < p.edges.size(); ++e) {
    nbr[p.edges[e][0]].push_back({p.edges[e][1], p.weights[e]});
    nbr[p.edges[e][1]].push_back({p.edges[e][0], p.weights[e]});
  }
  for (bool changed = true; changed && r.sweeps < 50; ++r.sweeps) {
    changed = false;
    for (std::size_t v = 0; v < p.num_nodes; ++v) {
      int best = labels[v];
      double best_cost = 0;
      for (int l = 0; l < p.num_labels; ++l) {
        double c = p.unary_cost(v, l);
        for (const auto& [u, w] : nbr[v]) c += labels[u] != l ? w : 0.0;
        if (l == 0 || c < best_cost) best = l, best_cost = c;
      }
      changed |= best != labels[v];
      labels[v] = best;
    }
  }
  r.energy = sml::potts_energy(p, labels);
  return r;
}

TEST_F(Extension_points, a_solver_of_our_own_solves_both_problems_through_the_seam)
{
  std::vector<sml::Solve_stage> stages;
  sml::Labeling_options o;
  o.solver_backend = {"icm", [&](const sml::Potts_problem& p, std::vector<int>& labels,
                                 const sml::Alpha_expansion_options&, sml::Solve_stage stage) {
                        stages.push_back(stage);
                        return icm(p, labels);
                      }};
  const sml::Scene_labeling r = sml::label_scene(*scene, o);
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(stages[0], sml::Solve_stage::coarse);
  EXPECT_EQ(stages[1], sml::Solve_stage::fine);
  // ICM stops in a local minimum that alpha-expansion's larger moves escape.
  EXPECT_GT(r.report.fine.energy, reference->report.fine.energy);
  EXPECT_NE(r.labels, reference->labels);
}

TEST_F(Extension_points, cgal_alpha_expansion_is_a_reference_backend_of_the_same_seam)
{
  // Both solvers on the pipeline's own problems, from the same starts: a
  // solver that hands each problem to CGAL's backend, then to sml's.
  const sml::Potts_solver cgal = sml::potts_solver(sml::Cgal_alpha_expansion_tag());
  const sml::Potts_solver ours = sml::potts_solver(sml::Sml_alpha_expansion_tag());
  EXPECT_EQ(cgal.name, "cgal");
  EXPECT_EQ(ours.name, "sml");
  std::vector<std::pair<double, double>> energies;  // (cgal, sml) per stage
  sml::Labeling_options o;
  o.solver_backend = {"both", [&](const sml::Potts_problem& p, std::vector<int>& labels,
                                  const sml::Alpha_expansion_options& so, sml::Solve_stage stage) {
                        std::vector<int> start = labels;
                        const double e_cgal = cgal.solve(p, start, so, stage).energy;
                        EXPECT_EQ(sml::potts_energy(p, start), e_cgal);
                        const sml::Alpha_expansion_result r = ours.solve(p, labels, so, stage);
                        energies.push_back({e_cgal, r.energy});
                        return r;
                      }};
  EXPECT_EQ(sml::label_scene(*scene, o).labels, reference->labels);
  ASSERT_EQ(energies.size(), 2u);
  RecordProperty("coarse_cgal_over_sml", std::to_string(energies[0].first / energies[0].second));
  RecordProperty("fine_cgal_over_sml", std::to_string(energies[1].first / energies[1].second));
  for (const auto& [e_cgal, e_sml] : energies) {
    // Measured on this scene: equal to 6 digits, coarse and fine (CGAL sweeps
    // until no move helps; sml stops at a relative gain of 1e-6 or 20 sweeps).
    EXPECT_NEAR(e_cgal, e_sml, 5e-3 * e_sml);
  }

  // And chosen through the option, it labels the scene.
  o.solver_backend = cgal;
  const sml::Scene_labeling r = sml::label_scene(*scene, o);
  EXPECT_EQ(r.labels.size(), faces());
  EXPECT_NEAR(r.report.fine.energy, reference->report.fine.energy, 0.02 * reference->report.fine.energy);
}

} // namespace

} // namespace sml_extension_points_test
