// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MRF_POTTS_PROBLEM_H
#define SML_MRF_POTTS_PROBLEM_H

/// \file potts_problem.h
/// The compact form of a multi-label MRF with a Potts pairwise term and
/// per-edge weights, the input of the compiled alpha-expansion core:
/// \f$ E(l) = \sum_v D_v(l_v) + \sum_{(u,v)} w_{uv} [l_u \neq l_v] \f$.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sml {

/// A Potts MRF in flat arrays (no per-node allocation).
struct Potts_problem
{
  /// Number of nodes (variables).
  std::size_t num_nodes = 0;
  /// Number of labels; labels are `0 .. num_labels-1`.
  int num_labels = 0;
  /// Unary costs, row-major `num_nodes x num_labels`:
  /// `unary[v * num_labels + l]` is \f$ D_v(l) \f$. Any finite values.
  std::vector<double> unary;
  /// Undirected edges as node index pairs. Self-loops are allowed and never
  /// cost anything; parallel edges add up.
  std::vector<std::array<std::uint32_t, 2>> edges;
  /// One weight per edge, finite and \f$ \geq 0 \f$.
  std::vector<double> weights;

  /// Unary cost of label `l` at node `v`.
  double unary_cost(std::size_t v, int l) const { return unary[v * static_cast<std::size_t>(num_labels) + l]; }
};

/// Checks the sizes, indices and values of `problem` (and of `labels` when
/// it is not empty: one label in range per node).
/// \throws std::invalid_argument naming the first inconsistency.
void validate_potts_problem(const Potts_problem& problem, const std::vector<int>& labels = {});

/// \returns \f$ E(l) \f$ of `labels` (one per node), summed in node then edge order.
/// \throws std::invalid_argument when `labels` does not fit `problem`.
double potts_energy(const Potts_problem& problem, const std::vector<int>& labels);

/// \returns for every node the label of least unary cost (the lowest label on ties).
std::vector<int> argmin_unary_labels(const Potts_problem& problem);

} // namespace sml

#endif // SML_MRF_POTTS_PROBLEM_H
