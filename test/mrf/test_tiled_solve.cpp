// SPDX-License-Identifier: GPL-3.0-or-later
// The tiled solve (mrf/tiled_solve.h) on a grid mesh with noisy unaries: one
// tile is the untiled solve bit for bit, the energy never rises from step to
// step, the labels do not depend on the thread count, the subproblem of a
// region is exact (its energy changes are the whole labeling's), the strips
// of one batch never touch.
#include "mrf/synthetic_mrf.h"

#include <sml/mesh.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/mrf/tiled_solve.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <iostream>
#include <random>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_tiled_solve_test {

namespace {

using namespace sml;

struct Grid_problem
{
  Potts_problem problem;
  std::vector<Eigen::Vector3d> centroids;
};

// A 2 * nx * ny face height field on [0,1]^2 with noisy unaries and the
// discontinuity-weighted Potts term of the pipeline (mu3 = 1, mu2 = 0.2).
Grid_problem grid_problem(std::size_t nx, std::size_t ny, int labels, unsigned seed)
{
  const Mesh mesh = test::make_grid_mesh(nx, ny);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Grid_problem g;
  g.problem.num_nodes = tris.num_faces();
  g.centroids = compute_face_centroids(tris);
  test::add_noisy_unaries(g.problem, g.centroids, labels, seed);
  g.problem.edges = mesh_face_adjacency(mesh);
  g.problem.weights = potts_edge_weights(g.problem.edges, compute_face_normals(tris), 0.2, 1.0);
  return g;
}

// Cells of edge `cell` over the centroids (x, y), one layer in z.
std::vector<Cell_coordinates> cells_of(const std::vector<Eigen::Vector3d>& centroids, double cell)
{
  std::vector<Cell_coordinates> cells;
  for (const auto& c : centroids)
    cells.push_back({std::int32_t(std::floor(c.x() / cell)), std::int32_t(std::floor(c.y() / cell)), 0});
  return cells;
}

TEST(TiledSolve, OneTileIsTheUntiledSolveBitForBit)
{
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Grid_problem g = grid_problem(60, 50, 4, seed);
    std::vector<int> untiled;
    const Alpha_expansion_result u = alpha_expansion(g.problem, untiled);
    // Cells of 0.1: a tile of 16 cells per side holds the whole [0,1]^2.
    const Tile_plan plan = make_tile_plan(cells_of(g.centroids, 0.1), 16);
    ASSERT_EQ(plan.num_tiles(), 1u);
    for (const int halo : {0, 1, 3}) {
      std::vector<int> tiled;
      Tiled_solve_report report;
      const Alpha_expansion_result t = tiled_solve(g.problem, tiled, plan, {16, halo, 8}, potts_solver(Sml_alpha_expansion_tag()),
                                                   Alpha_expansion_options(), Solve_stage::fine, &report);
      EXPECT_EQ(tiled, untiled) << "seed " << seed << " halo " << halo;
      EXPECT_EQ(t.energy, u.energy);                  // bit for bit, not within a tolerance
      EXPECT_EQ(t.initial_energy, u.initial_energy);
      EXPECT_EQ(t.sweeps, u.sweeps);
      EXPECT_EQ(report.tiles, 1u);
      EXPECT_EQ(report.seam_strips, 0u);
      ASSERT_EQ(report.steps.size(), 1u);
      EXPECT_TRUE(report.steps[0].accepted);
    }
  }
}

TEST(TiledSolve, EnergyNeverRisesAndStaysCloseToUntiled)
{
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 4; ++seed)
    for (const int tile_size : {1, 2, 3})
      for (const int halo : {0, 1, 2}) {
        const Grid_problem g = grid_problem(80, 60, 3 + int(seed % 3), seed);
        std::vector<int> untiled;
        const double e_untiled = alpha_expansion(g.problem, untiled).energy;
        const Tile_plan plan = make_tile_plan(cells_of(g.centroids, 0.125), tile_size);
        std::vector<int> tiled;
        Tiled_solve_report report;
        const Alpha_expansion_result t = tiled_solve(g.problem, tiled, plan, {tile_size, halo, 8},
                                                     potts_solver(Sml_alpha_expansion_tag()), Alpha_expansion_options(),
                                                     Solve_stage::fine, &report);
        const std::string what = "seed " + std::to_string(seed) + " tile " + std::to_string(tile_size) + " halo " +
                                 std::to_string(halo);
        ASSERT_GT(report.tiles, 1u) << what;
        ASSERT_GT(report.seam_strips, 0u) << what;
        double previous = report.initial_energy;
        for (const Tiled_solve_step& s : report.steps) {
          EXPECT_LE(s.energy, previous) << what << " step " << s.name;
          previous = s.energy;
        }
        EXPECT_EQ(t.energy, previous);
        EXPECT_EQ(t.energy, potts_energy(g.problem, tiled)) << what;
        // Seams repair the tiles' boundaries: within 0.1% of the untiled energy.
        EXPECT_LE(t.energy / e_untiled, 1.001) << what;
        worst = std::max(worst, t.energy / e_untiled);
      }
  std::cout << "largest tiled / untiled energy: " << worst << std::endl;
}

TEST(TiledSolve, LabelsDoNotDependOnTheThreadCount)
{
  const Grid_problem g = grid_problem(90, 70, 4, 7);
  const Tile_plan plan = make_tile_plan(cells_of(g.centroids, 0.1), 2);
  std::vector<int> reference;
  double reference_energy = 0.0;
  for (const int threads : {1, 2, 4}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::vector<int> labels;
    const double e = tiled_solve(g.problem, labels, plan, {2, 1, 8}, potts_solver(Sml_alpha_expansion_tag()),
                                 Alpha_expansion_options(), Solve_stage::coarse)
                       .energy;
    if (reference.empty()) {
      reference = labels;
      reference_energy = e;
    } else {
      EXPECT_EQ(labels, reference) << threads << " threads";
      EXPECT_EQ(e, reference_energy) << threads << " threads";
    }
  }
}

TEST(TiledSolve, RegionSubproblemIsExact)
{
  // Changing the labels of a region changes the whole energy exactly as much
  // as it changes the subproblem's (the dropped constant cancels).
  const Grid_problem g = grid_problem(40, 40, 4, 3);
  const Potts_incidence incidence = make_potts_incidence(g.problem);
  const Tile_plan plan = make_tile_plan(cells_of(g.centroids, 0.2), 1);
  std::mt19937 rng(5);
  std::vector<int> labels(g.problem.num_nodes);
  for (int& l : labels) l = int(rng() % 4);
  for (std::size_t t = 0; t < plan.num_tiles(); ++t) {
    const std::vector<std::uint32_t> region = tile_region(plan, t, 1);
    ASSERT_FALSE(region.empty());
    const Potts_problem sub = restrict_potts_problem(g.problem, incidence, region, labels);
    std::vector<int> old_sub(region.size()), new_sub(region.size());
    std::vector<int> changed = labels;
    for (std::size_t i = 0; i < region.size(); ++i) {
      old_sub[i] = labels[region[i]];
      new_sub[i] = changed[region[i]] = int(rng() % 4);
    }
    const double whole = potts_energy(g.problem, changed) - potts_energy(g.problem, labels);
    const double part = potts_energy(sub, new_sub) - potts_energy(sub, old_sub);
    EXPECT_NEAR(whole, part, 1e-9 * std::abs(potts_energy(g.problem, labels))) << "tile " << t;
  }
}

TEST(TiledSolve, RegionSizesAreThoseOfTheRegions)
{
  // Cells with negative coordinates, gaps and several nodes per cell, scattered
  // in node order; halos narrower than a tile, wider, and wider than the scene.
  std::mt19937 rng(11);
  std::vector<Cell_coordinates> cells(3000);
  for (Cell_coordinates& c : cells)
    c = {std::int32_t(rng() % 13) - 6, std::int32_t(rng() % 9) - 2, std::int32_t(rng() % 3) * 4 - 5};
  for (const int tile_size : {1, 2, 3, 5}) {
    const Tile_plan plan = make_tile_plan(cells, tile_size);
    for (const int halo : {0, 1, 2, 4, 7, 100}) {
      const std::vector<std::size_t> sizes = tile_region_sizes(plan, halo);
      ASSERT_EQ(sizes.size(), plan.num_tiles());
      for (std::size_t t = 0; t < plan.num_tiles(); ++t)
        EXPECT_EQ(sizes[t], tile_region(plan, t, halo).size()) << "tile size " << tile_size << ", halo " << halo
                                                               << ", tile " << t;
    }
  }
  EXPECT_THROW(tile_region_sizes(make_tile_plan(cells, 1), -1), std::invalid_argument);

  // From the nodes per cell alone: the cores and regions of the plan, in its tile order.
  const Cell_counts counts = count_nodes_per_cell(cells);
  std::size_t counted = 0;
  for (const std::size_t n : counts.nodes) counted += n;
  EXPECT_EQ(counted, cells.size());
  for (const int tile_size : {1, 2, 3, 5, 40})
    for (const int halo : {0, 1, 2, 4, 7, 100}) {
      const Tile_plan plan = make_tile_plan(cells, tile_size);
      std::vector<std::size_t> cores, regions;
      tile_sizes_of_counts(counts, tile_size, halo, cores, regions);
      ASSERT_EQ(cores.size(), plan.num_tiles()) << "tile size " << tile_size;
      for (std::size_t t = 0; t < plan.num_tiles(); ++t)
        EXPECT_EQ(cores[t], plan.tile_core_size(t)) << "tile size " << tile_size << ", tile " << t;
      EXPECT_EQ(regions, tile_region_sizes(plan, halo)) << "tile size " << tile_size << ", halo " << halo;
    }
  std::vector<std::size_t> cores, regions;
  EXPECT_THROW(tile_sizes_of_counts(counts, 0, 1, cores, regions), std::invalid_argument);
  EXPECT_THROW(tile_sizes_of_counts(counts, 1, -1, cores, regions), std::invalid_argument);
}

TEST(TiledSolve, TilesRegionsAndStripsAreWellFormed)
{
  const Grid_problem g = grid_problem(50, 40, 3, 2);
  const Tile_plan plan = make_tile_plan(cells_of(g.centroids, 0.1), 3);
  // Tiles: blocks in (z, y, x) order, every node in its block, cores partition the nodes.
  std::size_t total = 0;
  for (std::size_t t = 0; t < plan.num_tiles(); ++t) {
    total += plan.tile_core_size(t);
    if (t > 0) {
      const auto& a = plan.tiles[t - 1];
      const auto& b = plan.tiles[t];
      EXPECT_TRUE(std::make_tuple(a[2], a[1], a[0]) < std::make_tuple(b[2], b[1], b[0]));
    }
  }
  EXPECT_EQ(total, g.problem.num_nodes);
  for (std::size_t v = 0; v < g.problem.num_nodes; ++v)
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(plan.tiles[plan.node_tile[v]][a], plan.node_cells[v][a] / 3);
  // Regions: the core plus exactly the nodes within `halo` cells.
  for (std::size_t t = 0; t < plan.num_tiles(); ++t) {
    const std::vector<std::uint32_t> region = tile_region(plan, t, 2);
    const std::set<std::uint32_t> in(region.begin(), region.end());
    for (std::size_t v = 0; v < g.problem.num_nodes; ++v) {
      bool near = true;
      for (int a = 0; a < 3; ++a) {
        const int lo = plan.tiles[t][a] * 3 - 2, hi = plan.tiles[t][a] * 3 + 3 + 2;
        near = near && plan.node_cells[v][a] >= lo && plan.node_cells[v][a] < hi;
      }
      EXPECT_EQ(in.count(std::uint32_t(v)) == 1, near) << "tile " << t << " node " << v;
    }
  }
  // Strips: inside their two tiles; strips of one batch share no node and no edge.
  const Potts_incidence incidence = make_potts_incidence(g.problem);
  const std::vector<Seam_strip> strips = seam_strips(g.problem, incidence, plan, 4);
  const auto batches = seam_batches(g.problem, strips);
  ASSERT_GT(strips.size(), 3u);
  ASSERT_GT(batches.size(), 1u);
  std::size_t in_batches = 0;
  for (const auto& batch : batches) {
    std::vector<int> owner(g.problem.num_nodes, -1);
    for (const std::size_t s : batch) {
      ++in_batches;
      for (const std::uint32_t v : strips[s].nodes) {
        EXPECT_TRUE(plan.node_tile[v] == strips[s].a || plan.node_tile[v] == strips[s].b);
        EXPECT_EQ(owner[v], -1) << "node " << v << " in two strips of a batch";
        owner[v] = int(s);
      }
    }
    for (const auto& e : g.problem.edges)
      if (owner[e[0]] >= 0 && owner[e[1]] >= 0) EXPECT_EQ(owner[e[0]], owner[e[1]]) << "an edge joins two strips of a batch";
  }
  EXPECT_EQ(in_batches, strips.size());
}

TEST(TiledSolve, RejectsPlansThatDoNotFit)
{
  const Grid_problem g = grid_problem(10, 10, 3, 1);
  std::vector<Cell_coordinates> cells = cells_of(g.centroids, 0.5);
  cells.pop_back();
  const Tile_plan plan = make_tile_plan(cells, 1);
  std::vector<int> labels;
  EXPECT_THROW(tiled_solve(g.problem, labels, plan, {1, 1, 8}, potts_solver(Sml_alpha_expansion_tag()),
                           Alpha_expansion_options(), Solve_stage::fine),
               std::invalid_argument);
  EXPECT_THROW(make_tile_plan(cells, 0), std::invalid_argument);
}

} // namespace

} // namespace sml_tiled_solve_test
