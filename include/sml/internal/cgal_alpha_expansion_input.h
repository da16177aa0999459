// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_CGAL_ALPHA_EXPANSION_INPUT_H
#define SML_INTERNAL_CGAL_ALPHA_EXPANSION_INPUT_H

/// \file cgal_alpha_expansion_input.h
/// Internal: a Potts_problem in the vector API of `CGAL::alpha_expansion_graphcut`,
/// for the reference backend `potts_solver(Cgal_alpha_expansion_tag())`
/// (mrf/potts_solver.h) and the benchmarks that time CGAL's solver. It only
/// converts data.

#include <sml/mrf/potts_problem.h>

#include <cstddef>
#include <utility>
#include <vector>

namespace sml {
namespace internal {

struct Cgal_alpha_expansion_input
{
  std::vector<std::pair<std::size_t, std::size_t>> edges;   ///< the problem's edges as pairs
  std::vector<std::vector<double>> cost;                    ///< `cost[l][v]` = unary cost of label l at node v
  std::vector<std::size_t> labels;                          ///< the start labels; the solve's result
};

/// The input of `CGAL::alpha_expansion_graphcut(in.edges, p.weights, in.cost, in.labels, tag)`.
inline Cgal_alpha_expansion_input cgal_alpha_expansion_input(const Potts_problem& p, const std::vector<int>& start)
{
  Cgal_alpha_expansion_input in;
  in.edges.reserve(p.edges.size());
  for (const auto& e : p.edges) in.edges.emplace_back(e[0], e[1]);
  in.cost.assign(std::size_t(p.num_labels), std::vector<double>(p.num_nodes));
  for (std::size_t v = 0; v < p.num_nodes; ++v)
    for (int l = 0; l < p.num_labels; ++l) in.cost[std::size_t(l)][v] = p.unary_cost(v, l);
  in.labels.assign(start.begin(), start.end());
  return in;
}

} // namespace internal
} // namespace sml

#endif // SML_INTERNAL_CGAL_ALPHA_EXPANSION_INPUT_H
