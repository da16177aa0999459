// SPDX-License-Identifier: GPL-3.0-or-later
// Solver benchmark (issue 4): a mesh-dual MRF of about --faces facets, 4
// labels, noisy unaries with clustered errors and the paper's pairwise weights
// (mu2 = 0.2, mu3 = 1.0), solved by sml::alpha_expansion (single and double
// precision capacities) and by CGAL::alpha_expansion_graphcut with its default
// Boost adjacency-list backend and with its MaxFlow backend, all from the same
// argmin start. Prints wall seconds, final energy and the ratios to ours.
//
//   bench_alpha_expansion [--faces 1000000] [--labels 4] [--seed 1] [--no-cgal] [--no-maxflow]
//
// CGAL 5.5's MaxFlow backend stops at a clearly higher energy (1.43x here):
// its Graph::clear() does not reset the accumulated `flow`, so every max-flow
// after the first returns a larger value, alpha_expansion_graphcut's test
// `min_cut - flow <= flow * tolerance` rejects every move after the first, and
// the result is the argmin start with a single expansion applied (read from
// CGAL's code, consistent with the energies measured, not traced further).
//
// Exit status 1 if our energy exceeds 1.001 x the adjacency-list backend's
// (the quality target); the speed target is reported, not enforced.

#include "mrf/synthetic_mrf.h"

#include <sml/internal/cgal_alpha_expansion_input.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>

#include <CGAL/boost/graph/Alpha_expansion_MaxFlow_tag.h>
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <CLI/CLI.hpp>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

namespace {

using namespace sml;

struct Run
{
  std::string name;
  double wall = 0.0;
  double cpu = 0.0;
  double energy = 0.0;
  std::string detail;
};

double peak_rss_mib()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

template <typename F>
Run timed(const std::string& name, F&& solve)
{
  Run run;
  run.name = name;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  solve(run);
  run.cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  run.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

template <typename Tag>
Run run_cgal(const std::string& name, const Potts_problem& p, const std::vector<int>& start, Tag tag)
{
  // The input in CGAL's vector API, prepared outside the timed region.
  sml::internal::Cgal_alpha_expansion_input in = sml::internal::cgal_alpha_expansion_input(p, start);
  Run run = timed(name, [&](Run&) { CGAL::alpha_expansion_graphcut(in.edges, p.weights, in.cost, in.labels, tag); });
  run.energy = potts_energy(p, std::vector<int>(in.labels.begin(), in.labels.end()));
  return run;
}

} // namespace

int main(int argc, char** argv)
{
  CLI::App app{"Alpha-expansion benchmark: sml against CGAL::alpha_expansion_graphcut on a mesh-dual MRF"};
  std::size_t faces = 1000000;
  int num_labels = 4;
  unsigned seed = 1;
  bool no_cgal = false, no_maxflow = false;
  app.add_option("--faces", faces, "approximate number of facets (a triangulated grid)")->check(CLI::Range(8, 100000000));
  app.add_option("--labels", num_labels, "number of labels")->check(CLI::Range(2, 64));
  app.add_option("--seed", seed, "seed of the noisy unaries");
  app.add_flag("--no-cgal", no_cgal, "skip CGAL's adjacency-list backend (slow at 1M facets)");
  app.add_flag("--no-maxflow", no_maxflow, "skip CGAL's MaxFlow backend");
  CLI11_PARSE(app, argc, argv);

  const auto side = static_cast<std::size_t>(std::max(2.0, std::round(std::sqrt(faces / 2.0))));
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh mesh = test::make_grid_mesh(side, side);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  Potts_problem problem = mesh_potts_problem(mesh, compute_face_normals(tris), 0.2, 1.0);
  test::add_noisy_unaries(problem, compute_face_centroids(tris), num_labels, seed);
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<int> start = argmin_unary_labels(problem);
  std::printf("mesh-dual MRF: %zu facets, %zu edges, %d labels (setup %.2f s); start energy %.6f\n",
              problem.num_nodes, problem.edges.size(), num_labels, setup, potts_energy(problem, start));

  std::vector<Run> runs;
  for (const auto precision : {Capacity_precision::single_precision, Capacity_precision::double_precision}) {
    const bool single = precision == Capacity_precision::single_precision;
    runs.push_back(timed(single ? "sml float" : "sml double", [&](Run& run) {
      Alpha_expansion_options options;
      options.capacity_precision = precision;
      std::vector<int> labels = start;
      const Alpha_expansion_result r = alpha_expansion(problem, labels, options);
      run.energy = r.energy;
      run.detail = std::to_string(r.sweeps) + " sweeps, " + std::to_string(r.expansions) + " expansions";
    }));
  }
  const Run ours = runs[0].wall <= runs[1].wall ? runs[0] : runs[1];
  if (!no_cgal)
    runs.push_back(run_cgal("CGAL adjacency_list", problem, start, CGAL::Alpha_expansion_boost_adjacency_list_tag()));
  if (!no_maxflow) runs.push_back(run_cgal("CGAL MaxFlow", problem, start, CGAL::Alpha_expansion_MaxFlow_tag()));

  std::printf("\n%-20s %10s %10s %18s %12s %14s  %s\n", "solver", "wall s", "cpu s", "energy", "time/ours",
              "energy/ours", "");
  for (const Run& run : runs)
    std::printf("%-20s %10.3f %10.3f %18.6f %12.2f %14.6f  %s\n", run.name.c_str(), run.wall, run.cpu, run.energy,
                run.wall / ours.wall, run.energy / ours.energy, run.detail.c_str());
  std::printf("ours = fastest sml run (%s); peak RSS of the process %.0f MiB\n", ours.name.c_str(), peak_rss_mib());

  int status = 0;
  for (const Run& run : runs)
    if (run.name == "CGAL adjacency_list") {
      const double speedup = run.wall / ours.wall;
      std::printf("target: >= 10x faster than CGAL adjacency_list: %.1fx %s; energy <= 1.001 x CGAL's: %.6f %s\n",
                  speedup, speedup >= 10 ? "met" : "NOT met", ours.energy / run.energy,
                  ours.energy <= 1.001 * run.energy ? "met" : "NOT met");
      for (const Run& mine : {runs[0], runs[1]})
        if (mine.energy > 1.001 * run.energy) status = 1;
    }
  return status;
}
