// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_POTTS_TERMS_H
#define SML_INTERNAL_POTTS_TERMS_H

/// \file potts_terms.h
/// Internal: a Potts problem read from the tables it is made of (the labeling's
/// data and prior costs, the mesh's edges and discontinuity factors) instead
/// of a Potts_problem holding them again, and the tiled solve on it. A tiled
/// solve reads the unaries of one region at a time, so the faces x classes
/// doubles, the edges' copy and their weights of a whole Potts_problem (56
/// bytes a face with 4 classes) are never built; the values are those the
/// Potts_problem would hold, bit for bit. Not part of the stable API.

#include <sml/mrf/potts_problem.h>
#include <sml/mrf/tiled_solve.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sml::internal {

/// The terms of a Potts problem:
/// \f[ D_v(l) = \mathrm{double}(a_{vl} + s\, b_{vl}) \quad (\text{no } b:\ \mathrm{double}(a_{vl})), \qquad
///     w_e = \mu_3 + \mu_2\, d_e \f]
/// with the float tables `a` (the data costs) and `b` (the prior's, weighted by
/// the float `s`), the discontinuity factors `d`; or a Potts_problem's own
/// tables. Hard rows replace the unaries of fixed nodes (set_hard_rows). The
/// tables are referenced, not copied: they must outlive the terms.
class Potts_terms
{
public:
  using Edge = std::array<std::uint32_t, 2>;

  /// The terms of `problem` (its tables referenced).
  explicit Potts_terms(const Potts_problem& problem);

  /// The terms of a labeling's MRF: `num_nodes` x `num_labels` costs `a` and,
  /// unless `b` is null, `b` (same layout) weighted by `b_scale`; edge weights
  /// `mu3 + mu2 * disc[e]`.
  Potts_terms(std::size_t num_nodes, int num_labels, const std::vector<Edge>& edges, const float* a, const float* b,
              float b_scale, const std::vector<double>& disc, double mu2, double mu3);

  /// Fixes `nodes[i]` (increasing) to `classes[i]`: its unary becomes 0 for its
  /// class and 1 + 2 W_v for the others, W_v the summed weights of v's edges
  /// (self-loops excluded, summed in edge order). Moving v off its class saves
  /// at most W_v in the pairwise terms and costs 1 + 2 W_v, so no exact
  /// expansion move takes it, and the margin W_v + 1 >= 1 survives the
  /// rounding of float capacities; the costs keep the size of the weights.
  void set_hard_rows(const std::vector<std::uint32_t>& nodes, const std::vector<int>& classes);

  std::size_t num_nodes() const { return m_num_nodes; }
  int num_labels() const { return m_num_labels; }
  const std::vector<Edge>& edges() const { return *m_edges; }

  /// The `num_labels` unaries of node `v`, written to `row`.
  void unary_row(std::size_t v, double* row) const;
  /// The unary of label `l` at node `v` (the value unary_row writes).
  double unary_cost(std::size_t v, int l) const;
  /// The weight of edge `e`.
  double weight(std::size_t e) const { return m_weights ? (*m_weights)[e] : m_mu3 + m_mu2 * (*m_disc)[e]; }

  /// The same checks as validate_potts_problem (sizes, finite unaries,
  /// weights finite and >= 0, edges in range, `labels` empty or one in range a node).
  /// \throws std::invalid_argument naming the first inconsistency, as validate_potts_problem
  void validate(const std::vector<int>& labels = {}) const;
  /// potts_energy() of the problem these terms make: the same sum in the same order.
  double energy(const std::vector<int>& labels) const;
  /// argmin_unary_labels() of that problem.
  std::vector<int> argmin_labels() const;
  /// That problem, built (for a solver that takes a whole Potts_problem).
  Potts_problem problem() const;

private:
  /// The unary at index `i` (node x num_labels + label) of the tables, the one formula.
  double table_cost(std::size_t i) const
  {
    if (m_problem) return m_problem->unary[i];
    return m_b ? double(m_a[i] + m_b_scale * m_b[i]) : double(m_a[i]);
  }
  /// The hard row of node `v`, or null when `v` is not fixed.
  const double* hard_row(std::size_t v) const;

  std::size_t m_num_nodes = 0;
  int m_num_labels = 0;
  const std::vector<Edge>* m_edges = nullptr;
  const Potts_problem* m_problem = nullptr;        // the terms of a Potts_problem: its tables
  const std::vector<double>* m_weights = nullptr;  // m_problem's
  const float* m_a = nullptr;
  const float* m_b = nullptr;
  float m_b_scale = 0.f;
  const std::vector<double>* m_disc = nullptr;
  double m_mu2 = 0.0, m_mu3 = 0.0;
  std::vector<std::uint32_t> m_hard_nodes;  // increasing
  std::vector<double> m_hard_rows;          // num_labels per hard node
};

/// tiled_solve() (tiled_solve.h) on `terms`: the same steps, labels and report
/// as on the Potts_problem the terms make.
Alpha_expansion_result tiled_solve(const Potts_terms& terms, std::vector<int>& labels, const Tile_plan& plan,
                                   const Tiling_options& tiling, const Potts_solver& solver,
                                   const Alpha_expansion_options& options, Solve_stage stage,
                                   Tiled_solve_report* report = nullptr);

} // namespace sml::internal

#endif // SML_INTERNAL_POTTS_TERMS_H
