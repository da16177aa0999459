// SPDX-License-Identifier: GPL-3.0-or-later
// A Potts problem read from the tables it is made of (potts_terms.h).
#include <sml/internal/potts_terms.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sml::internal {

Potts_terms::Potts_terms(const Potts_problem& problem)
  : m_num_nodes(problem.num_nodes), m_num_labels(problem.num_labels), m_edges(&problem.edges), m_problem(&problem),
    m_weights(&problem.weights)
{
}

Potts_terms::Potts_terms(std::size_t num_nodes, int num_labels, const std::vector<Edge>& edges, const float* a,
                         const float* b, float b_scale, const std::vector<double>& disc, double mu2, double mu3)
  : m_num_nodes(num_nodes), m_num_labels(num_labels), m_edges(&edges), m_a(a), m_b(b), m_b_scale(b_scale),
    m_disc(&disc), m_mu2(mu2), m_mu3(mu3)
{
  if (disc.size() != edges.size())
    throw std::invalid_argument("Potts terms: " + std::to_string(edges.size()) + " edges but " +
                                std::to_string(disc.size()) + " discontinuity factors");
  if (!a && num_nodes > 0) throw std::invalid_argument("Potts terms: no unary costs");
}

void Potts_terms::set_hard_rows(const std::vector<std::uint32_t>& nodes, const std::vector<int>& classes)
{
  m_hard_nodes.clear();
  m_hard_rows.clear();
  if (nodes.empty()) return;
  if (classes.size() != nodes.size()) throw std::invalid_argument("Potts terms: one class per fixed node expected");
  // W_v summed in edge order, as over a Potts_problem's edges (a self-loop costs nothing).
  std::vector<double> incident(m_num_nodes, 0.0);
  const std::vector<Edge>& edges = *m_edges;
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (edges[e][0] != edges[e][1]) {
      const double w = weight(e);
      incident[edges[e][0]] += w;
      incident[edges[e][1]] += w;
    }
  const std::size_t L = std::size_t(m_num_labels);
  m_hard_rows.resize(nodes.size() * L);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i] >= m_num_nodes || (i > 0 && nodes[i] <= nodes[i - 1]))
      throw std::invalid_argument("Potts terms: fixed nodes must be increasing node indices");
    for (std::size_t l = 0; l < L; ++l)
      m_hard_rows[i * L + l] = int(l) == classes[i] ? 0.0 : 1.0 + 2.0 * incident[nodes[i]];
  }
  m_hard_nodes = nodes;
}

const double* Potts_terms::hard_row(std::size_t v) const
{
  if (m_hard_nodes.empty()) return nullptr;
  const auto it = std::lower_bound(m_hard_nodes.begin(), m_hard_nodes.end(), std::uint32_t(v));
  if (it == m_hard_nodes.end() || *it != v) return nullptr;
  return m_hard_rows.data() + std::size_t(it - m_hard_nodes.begin()) * std::size_t(m_num_labels);
}

void Potts_terms::unary_row(std::size_t v, double* row) const
{
  const std::size_t L = std::size_t(m_num_labels);
  if (const double* hard = hard_row(v)) {
    std::copy_n(hard, L, row);
    return;
  }
  for (std::size_t l = 0; l < L; ++l) row[l] = table_cost(v * L + l);
}

double Potts_terms::unary_cost(std::size_t v, int l) const
{
  const double* hard = hard_row(v);
  return hard ? hard[l] : table_cost(v * std::size_t(m_num_labels) + std::size_t(l));
}

void Potts_terms::validate(const std::vector<int>& labels) const
{
  // The checks and messages of validate_potts_problem (which calls this one
  // after the sizes of a Potts_problem's tables), on the values the terms give.
  if (m_num_labels < 1 && m_num_nodes > 0) throw std::invalid_argument("Potts problem: num_labels must be at least 1");
  if (m_num_nodes > std::size_t(1) << 31) throw std::invalid_argument("Potts problem: more than 2^31 nodes");
  const std::size_t L = std::size_t(std::max(m_num_labels, 0));
  std::vector<double> row(L);
  for (std::size_t v = 0; v < m_num_nodes; ++v) {
    unary_row(v, row.data());
    for (std::size_t l = 0; l < L; ++l)
      if (!std::isfinite(row[l]))
        throw std::invalid_argument("Potts problem: unary cost " + std::to_string(v * L + l) + " is not finite");
  }
  const std::vector<Edge>& edges = *m_edges;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (edges[e][0] >= m_num_nodes || edges[e][1] >= m_num_nodes)
      throw std::invalid_argument("Potts problem: edge " + std::to_string(e) + " has a node index out of range");
    const double w = weight(e);
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("Potts problem: weight of edge " + std::to_string(e) + " is negative or not finite");
  }
  if (!labels.empty()) {
    if (labels.size() != m_num_nodes)
      throw std::invalid_argument("Potts problem: " + std::to_string(labels.size()) + " labels for " +
                                  std::to_string(m_num_nodes) + " nodes");
    for (std::size_t v = 0; v < labels.size(); ++v)
      if (labels[v] < 0 || labels[v] >= m_num_labels)
        throw std::invalid_argument("Potts problem: label of node " + std::to_string(v) + " is out of range");
  }
}

double Potts_terms::energy(const std::vector<int>& labels) const
{
  if (labels.size() != m_num_nodes)
    throw std::invalid_argument("potts_energy: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(m_num_nodes) + " nodes");
  // potts_energy's order: the nodes' unaries, then the cut edges' weights.
  // The hard nodes are walked beside the nodes (this runs after every step of
  // a tiled solve: no search per node).
  const std::size_t L = std::size_t(m_num_labels);
  double energy = 0.0;
  for (std::size_t v = 0, h = 0; v < m_num_nodes; ++v) {
    const int l = labels[v];
    if (l < 0 || l >= m_num_labels)
      throw std::invalid_argument("potts_energy: label of node " + std::to_string(v) + " is out of range");
    if (h < m_hard_nodes.size() && m_hard_nodes[h] == v)
      energy += m_hard_rows[h++ * L + std::size_t(l)];
    else
      energy += table_cost(v * L + std::size_t(l));
  }
  const std::vector<Edge>& edges = *m_edges;
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (labels[edges[e][0]] != labels[edges[e][1]]) energy += weight(e);
  return energy;
}

std::vector<int> Potts_terms::argmin_labels() const
{
  std::vector<int> labels(m_num_nodes, 0);
  std::vector<double> row(std::size_t(std::max(m_num_labels, 0)));
  for (std::size_t v = 0; v < m_num_nodes; ++v) {
    unary_row(v, row.data());
    int best = 0;
    for (int l = 1; l < m_num_labels; ++l)
      if (row[std::size_t(l)] < row[std::size_t(best)]) best = l;
    labels[v] = best;
  }
  return labels;
}

Potts_problem Potts_terms::problem() const
{
  Potts_problem p;
  p.num_nodes = m_num_nodes;
  p.num_labels = m_num_labels;
  const std::size_t L = std::size_t(std::max(m_num_labels, 0));
  p.unary.resize(m_num_nodes * L);
  for (std::size_t v = 0; v < m_num_nodes; ++v) unary_row(v, p.unary.data() + v * L);
  p.edges = *m_edges;
  p.weights.resize(p.edges.size());
  for (std::size_t e = 0; e < p.edges.size(); ++e) p.weights[e] = weight(e);
  return p;
}

} // namespace sml::internal
