// SPDX-License-Identifier: GPL-3.0-or-later
#include "mrf/synthetic_mrf.h"

#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <iostream>
#include <cmath>
#include <limits>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_alpha_expansion_test {

namespace {

using namespace sml;

const Capacity_precision both_precisions[] = {Capacity_precision::single_precision,
                                              Capacity_precision::double_precision};

Alpha_expansion_options with_precision(Capacity_precision precision)
{
  Alpha_expansion_options options;
  options.capacity_precision = precision;
  return options;
}

TEST(AlphaExpansion, EnergyNeverIncreasesOverSweeps)
{
  for (const auto precision : both_precisions)
    for (unsigned seed = 1; seed <= 60; ++seed) {
      Potts_problem p = test::random_potts_problem(seed, 300, 900, 2 + seed % 5, 1.0, 0.2 + 0.05 * (seed % 13));
      std::vector<int> labels;
      const auto r = alpha_expansion(p, labels, with_precision(precision));
      ASSERT_FALSE(r.sweep_energies.empty());
      EXPECT_LE(r.sweep_energies.front(), r.initial_energy);
      for (std::size_t i = 1; i < r.sweep_energies.size(); ++i)
        EXPECT_LE(r.sweep_energies[i], r.sweep_energies[i - 1]) << "seed " << seed;
      EXPECT_EQ(r.energy, r.sweep_energies.back());
      EXPECT_NEAR(r.energy, potts_energy(p, labels), 1e-9 * std::abs(r.energy));
      EXPECT_EQ(r.initial_energy, potts_energy(p, argmin_unary_labels(p)));
      EXPECT_EQ(static_cast<int>(r.sweep_energies.size()), r.sweeps);
      EXPECT_LE(r.accepted_expansions, r.expansions);
    }
}

TEST(AlphaExpansion, NeverWorseThanItsStartingLabeling)
{
  // Starting from a labeling far from the argmin: the solver may only go down.
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Potts_problem p = test::random_potts_problem(seed, 200, 500, 4);
    std::vector<int> labels(p.num_nodes);
    for (std::size_t v = 0; v < labels.size(); ++v) labels[v] = int((v * 7 + seed) % 4);
    const double start = potts_energy(p, labels);
    const auto r = alpha_expansion(p, labels);
    EXPECT_EQ(r.initial_energy, start);
    EXPECT_LT(r.energy, start);
  }
}

double exhaustive_minimum(const Potts_problem& p)
{
  std::vector<int> labels(p.num_nodes, 0);
  double best = std::numeric_limits<double>::infinity();
  while (true) {
    best = std::min(best, potts_energy(p, labels));
    std::size_t i = 0;
    while (i < labels.size() && ++labels[i] == p.num_labels) labels[i++] = 0;
    if (i == labels.size()) break;
  }
  return best;
}

TEST(AlphaExpansion, WithinThePottsBoundOfTheExhaustiveOptimum)
{
  int equal = 0, total = 0;
  for (const auto precision : both_precisions)
    for (unsigned seed = 1; seed <= 150; ++seed) {
      const std::size_t n = 2 + seed % 7; // 2..8 nodes
      // Dense graphs with strong weights, so that the pairwise term matters
      // and alpha-expansion can miss the optimum.
      Potts_problem p = test::random_potts_problem(1000 + seed, n, n * (n - 1) / 2, 3, 1.0, 0.5 + 0.15 * (seed % 10));
      const double optimum = exhaustive_minimum(p);
      std::vector<int> labels;
      const auto r = alpha_expansion(p, labels, with_precision(precision));
      EXPECT_GE(r.energy, optimum - 1e-12);
      EXPECT_LE(r.energy, 2.0 * optimum + 1e-12) << "seed " << seed; // unaries >= 0: the 2x Potts bound
      equal += r.energy <= optimum + 1e-9;
      ++total;
    }
  // Measured: all 300 runs reach the optimum (alpha-expansion is rarely
  // suboptimal on graphs this small); the bound above is the guarantee.
  std::cout << equal << " of " << total << " runs reach the exhaustive optimum\n";
  EXPECT_GE(equal, total * 9 / 10);
}

TEST(AlphaExpansion, MatchesCgalOnRandomGraphs)
{
  for (unsigned seed = 1; seed <= 8; ++seed) {
    Potts_problem p = test::random_potts_problem(2000 + seed, 800, 2000, 3 + seed % 4, 1.0, 0.3);
    const double cgal = potts_energy(p, test::cgal_alpha_expansion(p, argmin_unary_labels(p)));
    for (const auto precision : both_precisions) {
      std::vector<int> labels;
      const auto r = alpha_expansion(p, labels, with_precision(precision));
      EXPECT_LE(r.energy, 1.001 * cgal) << "seed " << seed;
    }
  }
}

TEST(AlphaExpansion, MatchesCgalOnAMeshDual)
{
  const Mesh mesh = test::make_grid_mesh(100, 100); // 20000 faces
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Potts_problem p = mesh_potts_problem(mesh, compute_face_normals(tris), 0.2, 1.0);
  test::add_noisy_unaries(p, compute_face_centroids(tris), 4, 7);
  const double cgal = potts_energy(p, test::cgal_alpha_expansion(p, argmin_unary_labels(p)));
  for (const auto precision : both_precisions) {
    std::vector<int> labels;
    const auto r = alpha_expansion(p, labels, with_precision(precision));
    EXPECT_LE(r.energy, 1.001 * cgal);
    EXPECT_LT(r.energy, 0.9 * r.initial_energy); // the smoothing does something on this input
  }
}

TEST(AlphaExpansion, DeterministicWhateverTheThreadCount)
{
  const Mesh mesh = test::make_grid_mesh(60, 60);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Potts_problem p = mesh_potts_problem(mesh, compute_face_normals(tris), 0.2, 1.0);
  test::add_noisy_unaries(p, compute_face_centroids(tris), 4, 3);
  std::vector<int> a, b, c;
  Alpha_expansion_result ra, rb, rc;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    ra = alpha_expansion(p, a);
  }
  rb = alpha_expansion(p, b);
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    rc = alpha_expansion(p, c);
  }
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_EQ(ra.sweep_energies, rb.sweep_energies);
  EXPECT_EQ(ra.sweep_energies, rc.sweep_energies);
}

TEST(AlphaExpansion, SolvesAChainExactly)
{
  // A chain of 10 nodes, 2 labels: the left half prefers 0 a little, the
  // right half prefers 1 a little, node 2 prefers 1 strongly. With weight 1
  // the optimum is one cut in the middle: labels 0^5 1^5.
  Potts_problem p;
  p.num_nodes = 10;
  p.num_labels = 2;
  for (std::size_t v = 0; v < 10; ++v) {
    const double d = v < 5 ? 0.3 : -0.3;
    p.unary.push_back(v == 2 ? 0.9 : 0.5 - d);
    p.unary.push_back(v == 2 ? 0.1 : 0.5 + d);
    if (v + 1 < 10) {
      p.edges.push_back({std::uint32_t(v), std::uint32_t(v + 1)});
      p.weights.push_back(1.0);
    }
  }
  std::vector<int> labels;
  const auto r = alpha_expansion(p, labels);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(r.energy, exhaustive_minimum(p));
}

TEST(AlphaExpansion, ZeroWeightsGiveTheArgmin)
{
  Potts_problem p = test::random_potts_problem(5, 500, 1500, 5, 1.0, 0.0);
  std::vector<int> labels;
  const auto r = alpha_expansion(p, labels);
  EXPECT_EQ(labels, argmin_unary_labels(p));
  EXPECT_EQ(r.energy, r.initial_energy);
}

TEST(AlphaExpansion, SelfLoopsAndParallelEdges)
{
  Potts_problem p = test::random_potts_problem(9, 6, 10, 3);
  const double base = alpha_expansion(p, *std::make_unique<std::vector<int>>()).energy;
  Potts_problem q = p;
  q.edges.push_back({2, 2}); // never costs anything
  q.weights.push_back(100.0);
  std::vector<int> lp, lq;
  EXPECT_DOUBLE_EQ(alpha_expansion(q, lq).energy, base);
  // Doubling every edge as two parallel halves changes nothing.
  Potts_problem h = p;
  h.edges.insert(h.edges.end(), p.edges.begin(), p.edges.end());
  h.weights.insert(h.weights.end(), p.weights.begin(), p.weights.end());
  for (double& w : h.weights) w *= 0.5;
  std::vector<int> lh;
  alpha_expansion(p, lp);
  alpha_expansion(h, lh);
  EXPECT_EQ(lp, lh);
}

TEST(AlphaExpansion, DegenerateSizes)
{
  Potts_problem empty;
  std::vector<int> labels;
  EXPECT_EQ(alpha_expansion(empty, labels).energy, 0.0);
  EXPECT_TRUE(labels.empty());

  Potts_problem single = test::random_potts_problem(1, 5, 4, 1);
  const auto r = alpha_expansion(single, labels);
  EXPECT_EQ(labels, std::vector<int>(5, 0));
  EXPECT_DOUBLE_EQ(r.energy, potts_energy(single, labels));
}

TEST(AlphaExpansion, RejectsInconsistentInput)
{
  Potts_problem p = test::random_potts_problem(1, 4, 3, 2);
  std::vector<int> labels;
  Potts_problem bad = p;
  bad.unary.pop_back();
  EXPECT_THROW(alpha_expansion(bad, labels), std::invalid_argument);
  bad = p;
  bad.weights[0] = -1.0;
  EXPECT_THROW(alpha_expansion(bad, labels), std::invalid_argument);
  bad = p;
  bad.edges[0][1] = 4;
  EXPECT_THROW(alpha_expansion(bad, labels), std::invalid_argument);
  bad = p;
  bad.unary[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(alpha_expansion(bad, labels), std::invalid_argument);
  labels = {0, 1, 2, 0};
  EXPECT_THROW(alpha_expansion(p, labels), std::invalid_argument);
  labels = {0, 1};
  EXPECT_THROW(alpha_expansion(p, labels), std::invalid_argument);
  EXPECT_THROW(potts_energy(p, labels), std::invalid_argument);
}

TEST(AlphaExpansion, ToleranceAndSweepLimit)
{
  const Mesh mesh = test::make_grid_mesh(50, 50);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Potts_problem p = mesh_potts_problem(mesh, compute_face_normals(tris), 0.2, 1.0);
  test::add_noisy_unaries(p, compute_face_centroids(tris), 4, 11);
  Alpha_expansion_options one;
  one.max_sweeps = 1;
  std::vector<int> labels;
  const auto r1 = alpha_expansion(p, labels, one);
  EXPECT_EQ(r1.sweeps, 1);
  EXPECT_EQ(r1.expansions, 4);
  Alpha_expansion_options loose;
  loose.relative_tolerance = 10.0; // no sweep can gain 10 x the energy: stop after the first
  labels.clear();
  EXPECT_EQ(alpha_expansion(p, labels, loose).sweeps, 1);
  labels.clear();
  const auto full = alpha_expansion(p, labels);
  EXPECT_LE(full.energy, r1.energy);
}

} // namespace

} // namespace sml_alpha_expansion_test
