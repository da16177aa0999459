// SPDX-License-Identifier: GPL-3.0-or-later
// A Potts problem read from its tables (internal/potts_terms.h): the problem
// it makes is the one the pipeline built before (unaries double(data + s
// prior), weights mu3 + mu2 disc, hard rows 0 / 1 + 2 W), bit for bit, and a
// tiled solve on the terms is the tiled solve on that problem, bit for bit.
#include "mrf/synthetic_mrf.h"

#include <sml/internal/potts_terms.h>
#include <sml/mesh.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/mrf/tiled_solve.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_potts_terms_test {

namespace {

using namespace sml;
using internal::Potts_terms;

struct Tables
{
  std::size_t nodes = 0;
  int labels = 4;
  std::vector<std::array<std::uint32_t, 2>> edges;
  std::vector<double> disc;
  std::vector<float> data, prior;
  std::vector<Cell_coordinates> cells;
  std::vector<std::uint32_t> fixed;
  std::vector<int> fixed_classes;
};

// A grid height field's edges and discontinuity factors, random float data
// and prior tables, lattice cells of 0.1 and every 37th face fixed.
Tables grid_tables(unsigned seed)
{
  const Mesh mesh = test::make_grid_mesh(40, 30);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Tables t;
  t.nodes = tris.num_faces();
  t.edges = mesh_face_adjacency(mesh);
  t.disc = potts_edge_weights(t.edges, compute_face_normals(tris), 1.0, 0.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> cost(0.f, 3.f);
  t.data.resize(t.nodes * std::size_t(t.labels));
  t.prior.resize(t.data.size());
  for (float& c : t.data) c = cost(rng);
  for (float& c : t.prior) c = cost(rng);
  for (const auto& c : compute_face_centroids(tris))
    t.cells.push_back({std::int32_t(std::floor(c.x() / 0.1)), std::int32_t(std::floor(c.y() / 0.1)), 0});
  for (std::uint32_t f = 5; f < t.nodes; f += 37) {
    t.fixed.push_back(f);
    t.fixed_classes.push_back(int(f % 4));
  }
  return t;
}

// The problem as run_labeling built it before the terms (make_problem, the fine
// unaries, make_hard): the reference the terms must reproduce.
Potts_problem problem_by_hand(const Tables& t, bool with_prior, float mu1, double mu2, double mu3, bool hard)
{
  Potts_problem p;
  p.num_nodes = t.nodes;
  p.num_labels = t.labels;
  p.unary.assign(t.data.begin(), t.data.end());
  if (with_prior)
    for (std::size_t i = 0; i < p.unary.size(); ++i) p.unary[i] = double(t.data[i] + mu1 * t.prior[i]);
  p.edges = t.edges;
  p.weights.resize(t.disc.size());
  for (std::size_t e = 0; e < t.disc.size(); ++e) p.weights[e] = mu3 + mu2 * t.disc[e];
  if (hard) {
    std::vector<double> incident(p.num_nodes, 0.0);
    for (std::size_t e = 0; e < p.edges.size(); ++e)
      if (p.edges[e][0] != p.edges[e][1]) {
        incident[p.edges[e][0]] += p.weights[e];
        incident[p.edges[e][1]] += p.weights[e];
      }
    for (std::size_t i = 0; i < t.fixed.size(); ++i)
      for (int l = 0; l < t.labels; ++l)
        p.unary[t.fixed[i] * 4 + std::size_t(l)] = l == t.fixed_classes[i] ? 0.0 : 1.0 + 2.0 * incident[t.fixed[i]];
  }
  return p;
}

Potts_terms terms_of(const Tables& t, bool with_prior, float mu1, double mu2, double mu3, bool hard)
{
  Potts_terms terms(t.nodes, t.labels, t.edges, t.data.data(), with_prior ? t.prior.data() : nullptr, mu1, t.disc, mu2,
                    mu3);
  if (hard) terms.set_hard_rows(t.fixed, t.fixed_classes);
  return terms;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b)
{
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof x) == 0;
         });
}

TEST(PottsTerms, MakeTheProblemThePipelineBuiltBitForBit)
{
  const Tables t = grid_tables(3);
  for (const bool with_prior : {false, true})
    for (const bool hard : {false, true}) {
      const Potts_problem expected = problem_by_hand(t, with_prior, 0.7f, 0.3, 1.1, hard);
      const Potts_terms terms = terms_of(t, with_prior, 0.7f, 0.3, 1.1, hard);
      const Potts_problem made = terms.problem();
      EXPECT_TRUE(same_bits(made.unary, expected.unary)) << with_prior << hard;
      EXPECT_TRUE(same_bits(made.weights, expected.weights)) << with_prior << hard;
      EXPECT_EQ(made.edges, expected.edges);
      for (std::size_t v = 0; v < t.nodes; v += 7)
        for (int l = 0; l < t.labels; ++l) ASSERT_EQ(terms.unary_cost(v, l), expected.unary_cost(v, l)) << v;
      EXPECT_EQ(terms.argmin_labels(), argmin_unary_labels(expected));
      std::vector<int> labels = argmin_unary_labels(expected);
      for (std::size_t v = 0; v < labels.size(); v += 3) labels[v] = int(v % 4);
      EXPECT_EQ(terms.energy(labels), potts_energy(expected, labels)) << with_prior << hard;
    }
}

TEST(PottsTerms, TiledSolveOnTheTermsIsTheSolveOnTheirProblem)
{
  const Tables t = grid_tables(5);
  const Tile_plan plan = make_tile_plan(t.cells, 3);
  ASSERT_GT(plan.num_tiles(), 3u);
  const Potts_solver solver = potts_solver(Sml_alpha_expansion_tag());
  for (const bool hard : {false, true})
    for (const int halo : {0, 1}) {
      const Potts_problem problem = problem_by_hand(t, true, 0.7f, 0.3, 1.1, hard);
      std::vector<int> from_problem, from_terms;
      Tiled_solve_report rp, rt;
      const Alpha_expansion_result a =
        tiled_solve(problem, from_problem, plan, {3, halo, 4}, solver, {}, Solve_stage::fine, &rp);
      const Alpha_expansion_result b = internal::tiled_solve(terms_of(t, true, 0.7f, 0.3, 1.1, hard), from_terms, plan,
                                                             {3, halo, 4}, solver, {}, Solve_stage::fine, &rt);
      EXPECT_EQ(from_terms, from_problem) << "halo " << halo << " hard " << hard;
      EXPECT_EQ(b.energy, a.energy);
      EXPECT_EQ(b.initial_energy, a.initial_energy);
      EXPECT_EQ(b.expansions, a.expansions);
      ASSERT_EQ(rt.steps.size(), rp.steps.size());
      for (std::size_t s = 0; s < rt.steps.size(); ++s) {
        EXPECT_EQ(rt.steps[s].energy, rp.steps[s].energy) << rt.steps[s].name;
        EXPECT_EQ(rt.steps[s].nodes, rp.steps[s].nodes) << rt.steps[s].name;
      }
      if (hard)
        for (std::size_t i = 0; i < t.fixed.size(); ++i) EXPECT_EQ(from_terms[t.fixed[i]], t.fixed_classes[i]);
    }
}

TEST(PottsTerms, ChecksAsValidatePottsProblem)
{
  Tables t = grid_tables(7);
  t.data[4 * 10 + 2] = std::numeric_limits<float>::quiet_NaN();
  const Potts_terms terms = terms_of(t, true, 0.7f, 0.3, 1.1, false);
  std::string expected, got;
  try {
    validate_potts_problem(problem_by_hand(t, true, 0.7f, 0.3, 1.1, false));
  } catch (const std::invalid_argument& e) {
    expected = e.what();
  }
  try {
    terms.validate();
  } catch (const std::invalid_argument& e) {
    got = e.what();
  }
  EXPECT_EQ(expected, "Potts problem: unary cost 42 is not finite");
  EXPECT_EQ(got, expected);
  // A negative weight (mu3 < 0) and a label out of range are refused too.
  t.data[42] = 1.f;
  EXPECT_THROW(terms_of(t, false, 0.f, 0.0, -1.0, false).validate(), std::invalid_argument);
  EXPECT_THROW(terms_of(t, false, 0.f, 0.0, 1.0, false).validate(std::vector<int>(t.nodes, 4)), std::invalid_argument);
  EXPECT_NO_THROW(terms_of(t, false, 0.f, 0.0, 1.0, false).validate(std::vector<int>(t.nodes, 3)));
  // Fixed nodes must be increasing and in range.
  Potts_terms bad = terms_of(t, false, 0.f, 0.0, 1.0, false);
  EXPECT_THROW(bad.set_hard_rows({3, 2}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(bad.set_hard_rows({std::uint32_t(t.nodes)}, {0}), std::invalid_argument);
}

} // namespace

} // namespace sml_potts_terms_test
