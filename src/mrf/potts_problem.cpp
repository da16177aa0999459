// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/mrf/potts_problem.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sml {

void validate_potts_problem(const Potts_problem& problem, const std::vector<int>& labels)
{
  if (problem.num_labels < 1 && problem.num_nodes > 0)
    throw std::invalid_argument("Potts problem: num_labels must be at least 1");
  if (problem.unary.size() != problem.num_nodes * static_cast<std::size_t>(std::max(problem.num_labels, 0)))
    throw std::invalid_argument("Potts problem: unary has " + std::to_string(problem.unary.size()) +
                                " costs, expected num_nodes x num_labels = " +
                                std::to_string(problem.num_nodes * static_cast<std::size_t>(std::max(problem.num_labels, 0))));
  if (problem.num_nodes > std::size_t(1) << 31)
    throw std::invalid_argument("Potts problem: more than 2^31 nodes");
  for (std::size_t i = 0; i < problem.unary.size(); ++i)
    if (!std::isfinite(problem.unary[i]))
      throw std::invalid_argument("Potts problem: unary cost " + std::to_string(i) + " is not finite");
  if (problem.weights.size() != problem.edges.size())
    throw std::invalid_argument("Potts problem: " + std::to_string(problem.edges.size()) + " edges but " +
                                std::to_string(problem.weights.size()) + " weights");
  for (std::size_t e = 0; e < problem.edges.size(); ++e) {
    if (problem.edges[e][0] >= problem.num_nodes || problem.edges[e][1] >= problem.num_nodes)
      throw std::invalid_argument("Potts problem: edge " + std::to_string(e) + " has a node index out of range");
    if (!(problem.weights[e] >= 0.0) || !std::isfinite(problem.weights[e]))
      throw std::invalid_argument("Potts problem: weight of edge " + std::to_string(e) + " is negative or not finite");
  }
  if (!labels.empty()) {
    if (labels.size() != problem.num_nodes)
      throw std::invalid_argument("Potts problem: " + std::to_string(labels.size()) + " labels for " +
                                  std::to_string(problem.num_nodes) + " nodes");
    for (std::size_t v = 0; v < labels.size(); ++v)
      if (labels[v] < 0 || labels[v] >= problem.num_labels)
        throw std::invalid_argument("Potts problem: label of node " + std::to_string(v) + " is out of range");
  }
}

double potts_energy(const Potts_problem& problem, const std::vector<int>& labels)
{
  if (labels.size() != problem.num_nodes)
    throw std::invalid_argument("potts_energy: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(problem.num_nodes) + " nodes");
  double energy = 0.0;
  for (std::size_t v = 0; v < problem.num_nodes; ++v) {
    if (labels[v] < 0 || labels[v] >= problem.num_labels)
      throw std::invalid_argument("potts_energy: label of node " + std::to_string(v) + " is out of range");
    energy += problem.unary_cost(v, labels[v]);
  }
  for (std::size_t e = 0; e < problem.edges.size(); ++e)
    if (labels[problem.edges[e][0]] != labels[problem.edges[e][1]]) energy += problem.weights[e];
  return energy;
}

std::vector<int> argmin_unary_labels(const Potts_problem& problem)
{
  std::vector<int> labels(problem.num_nodes, 0);
  for (std::size_t v = 0; v < problem.num_nodes; ++v) {
    const double* row = problem.unary.data() + v * static_cast<std::size_t>(problem.num_labels);
    int best = 0;
    for (int l = 1; l < problem.num_labels; ++l)
      if (row[l] < row[best]) best = l;
    labels[v] = best;
  }
  return labels;
}

} // namespace sml
