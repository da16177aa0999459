// SPDX-License-Identifier: GPL-3.0-or-later
// Example: sml's alpha-expansion on your own Boost graph, with the interface
// of CGAL::alpha_expansion_graphcut (property maps for the edge weights, the
// per-vertex label costs and the labels). The graph is a 24x8 pixel grid
// whose noisy three-label image (a left, middle and right band, 30% of the
// pixels flipped) is denoised by a Potts MRF; before and after are printed.
#include <sml/mrf/alpha_expansion.h>

#include <boost/graph/adjacency_list.hpp>

#include <cstdio>
#include <random>

struct Pixel { std::vector<double> costs; int label = 0; };
struct Link { double weight = 0.8; };
using Grid = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, Pixel, Link>;

int main()
{
  const int W = 24, H = 8, L = 3;
  Grid g(W * H);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int v = y * W + x, truth = x * L / W;
      const int observed = uniform(rng) < 0.3 ? int(uniform(rng) * L) : truth;
      g[v].costs.assign(L, 1.0);
      g[v].costs[observed] = 0.0;  // the observation is cheap, the others cost 1
      g[v].label = observed;       // start from the observation
      if (x + 1 < W) boost::add_edge(v, v + 1, g);
      if (y + 1 < H) boost::add_edge(v, v + W, g);
    }
  auto print = [&](const char* title) {
    std::printf("%s\n", title);
    for (int y = 0; y < H; ++y, std::printf("\n"))
      for (int x = 0; x < W; ++x) std::printf("%c", "abc"[g[y * W + x].label]);
  };
  print("observed:");
  const sml::Alpha_expansion_result r =
    sml::alpha_expansion(g, get(&Link::weight, g), get(&Pixel::costs, g), get(&Pixel::label, g),
                         sml::Alpha_expansion_options(),
                         CGAL::parameters::vertex_index_map(get(boost::vertex_index, g)));
  print("denoised:");
  std::printf("energy %.2f -> %.2f after %d sweeps (%d expansions)\n", r.initial_energy, r.energy, r.sweeps,
              r.expansions);
  return 0;
}
