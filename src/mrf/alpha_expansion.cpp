// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/mrf/alpha_expansion.h>

#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/property_map/function_property_map.hpp>
#include <boost/property_map/property_map.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sml {
namespace internal {
namespace {

// The flow graph of every expansion of one solve. Its structure never changes
// (built once, O(V + E)); an expansion only rewrites the capacities.
//
// Vertices: the MRF nodes 0..N-1, then the source N and the sink N+1.
// Arcs (CSR order, so an arc's index is its position in these rows):
//   row v < N : [v->sink] [v->source] [v->u for every Potts edge (v,u)]
//   row N     : source->v for v = 0..N-1
//   row N+1   : sink->v   for v = 0..N-1
// The sink arc comes first in a node's row because Boost's BK looks it up
// (lookup_edge scans the row) for every node the source reaches.
//
// The capacity and the residual maps share one array: Boost's BK reads the
// capacities only to initialise the residuals, and every expansion rewrites
// them anyway, so a second array would only cost memory and a copy.
template <typename Capacity>
class Expansion_graph
{
  using Graph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                                   boost::no_property, std::uint32_t, std::uint32_t>;
  using Arc = boost::graph_traits<Graph>::edge_descriptor;
  using Color = boost::default_color_type;
  using Color_traits = boost::color_traits<Color>;

public:
  explicit Expansion_graph(const Potts_problem& problem)
    : m_problem(problem), m_num_nodes(static_cast<std::uint32_t>(problem.num_nodes)),
      m_source(m_num_nodes), m_sink(m_num_nodes + 1)
  {
    const std::uint32_t n = m_num_nodes;
    std::vector<std::uint32_t> degree(n, 2);
    std::size_t potts_arcs = 0;
    for (const auto& e : problem.edges)
      if (e[0] != e[1]) {
        ++degree[e[0]];
        ++degree[e[1]];
        potts_arcs += 2;
      }
    const std::size_t num_arcs = potts_arcs + 4 * std::size_t(n);
    if (num_arcs >= std::numeric_limits<std::uint32_t>::max())
      throw std::invalid_argument("alpha_expansion: the flow graph would have more than 2^32 arcs");

    m_row.resize(std::size_t(n) + 3);
    m_row[0] = 0;
    for (std::uint32_t v = 0; v < n; ++v) m_row[v + 1] = m_row[v] + degree[v];
    m_row[n + 1] = m_row[n] + n;
    m_row[n + 2] = m_row[n + 1] + n;

    // Heads and reverses are needed only until the CSR graph and its reverse
    // map exist; afterwards the graph's own targets are used.
    std::vector<std::uint32_t> head(num_arcs);
    m_reverse.resize(num_arcs);
    std::vector<std::uint32_t>& reverse = m_reverse;  // kept: the reverse of arc a is arc reverse[a]
    m_edge.assign(potts_arcs, 0);
    const std::uint32_t source_row = m_row[n], sink_row = m_row[n + 1];
    for (std::uint32_t v = 0; v < n; ++v) {
      const std::uint32_t r = m_row[v];
      head[r] = m_sink;
      reverse[r] = sink_row + v;
      head[r + 1] = m_source;
      reverse[r + 1] = source_row + v;
      head[sink_row + v] = v;
      reverse[sink_row + v] = r;
      head[source_row + v] = v;
      reverse[source_row + v] = r + 1;
      degree[v] = r + 2; // from here on: the next free slot of row v
    }
    for (std::size_t k = 0; k < problem.edges.size(); ++k) {
      const std::uint32_t u = problem.edges[k][0], v = problem.edges[k][1];
      if (u == v) continue;
      const std::uint32_t a = degree[u]++, b = degree[v]++;
      head[a] = v;
      head[b] = u;
      m_edge[potts_arc(u, a)] = m_edge[potts_arc(v, b)] = static_cast<std::uint32_t>(k);
      reverse[a] = b;
      reverse[b] = a;
    }

    {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> arcs(num_arcs);
      for (std::uint32_t v = 0; v < n + 2; ++v)
        for (std::uint32_t a = m_row[v]; a < m_row[v + 1]; ++a) arcs[a] = {v, head[a]};
      m_graph = Graph(boost::edges_are_sorted, arcs.begin(), arcs.end(), Graph::vertices_size_type(n + 2));
    }
    // Arc a of the CSR graph is arc a of the rows above: the reverse of a is
    // the arc reverse[a], whose tail is the head of a (reverse_arcs()).
    m_residual.assign(num_arcs, Capacity(0));
    m_predecessor.resize(std::size_t(n) + 2);
    m_color.resize(std::size_t(n) + 2);
    m_distance.resize(std::size_t(n) + 2);
  }

  // One expansion move on `alpha`: builds the capacities for `labels`, runs
  // the max-flow, and fills `moved` with the nodes the minimum cut sends to
  // `alpha`, in increasing order.
  void expand(int alpha, const std::vector<int>& labels, std::vector<std::uint32_t>& moved)
  {
    set_capacities(alpha, labels);
    const auto vertex_index = boost::get(boost::vertex_index, m_graph);
    const auto edge_index = boost::get(boost::edge_index, m_graph);
    auto capacity = boost::make_iterator_property_map(m_residual.begin(), edge_index);
    boost::boykov_kolmogorov_max_flow(m_graph, capacity, capacity,
                                      reverse_arcs(),
                                      boost::make_iterator_property_map(m_predecessor.begin(), vertex_index),
                                      boost::make_iterator_property_map(m_color.begin(), vertex_index),
                                      boost::make_iterator_property_map(m_distance.begin(), vertex_index),
                                      vertex_index, m_source, m_sink);
    // The sink side of the cut (the sink's search tree, white) takes alpha;
    // free (gray) nodes keep their label: both sides are minimum cuts.
    moved.clear();
    for (std::uint32_t v = 0; v < m_num_nodes; ++v)
      if (labels[v] != alpha && m_color[v] == Color_traits::white()) moved.push_back(v);
  }

  // Energy change of moving the nodes of `moved` (increasing order) to
  // `alpha`, summed exactly in double in a fixed order.
  double move_delta(int alpha, const std::vector<int>& labels, const std::vector<std::uint32_t>& moved) const
  {
    double delta = 0.0;
    for (const std::uint32_t v : moved) {
      const int lv = labels[v];
      delta += m_problem.unary_cost(v, alpha) - m_problem.unary_cost(v, lv);
      for (std::uint32_t a = m_row[v] + 2; a < m_row[v + 1]; ++a) {
        const std::uint32_t u = head(v, a);
        const int lu = labels[u];
        const double w = m_problem.weights[m_edge[potts_arc(v, a)]];
        const bool u_moves = lu != alpha && m_color[u] == Color_traits::white();
        if (u_moves) {
          if (u < v) continue; // the pair was counted from u
          if (lu != lv) delta -= w;
        } else {
          delta += w * (double(lu != alpha) - double(lu != lv));
        }
      }
    }
    return delta;
  }

private:
  // The expansion energy of node v (x_v = 1: v takes alpha, v on the sink
  // side; x_v = 0: v keeps l_v, source side) as t-links and n-links.
  // Nodes labelled alpha are constants: all their arcs get capacity 0 and
  // each of their Potts edges becomes the unary w [x_u = 0] of the variable
  // neighbour u. For two variable nodes u, v with labels a, b the Potts term
  // w([a != b](1-x_u)(1-x_v) + (1-x_u)x_v + x_u(1-x_v)) is, up to a constant,
  //   a == b:  w [x_u != x_v]                        (n-links w both ways)
  //   a != b:  w/2 [x_u != x_v] + w/2 (1-x_u) + w/2 (1-x_v)
  // (Kolmogorov-Zabih reparametrisation, symmetric form, no auxiliary node).
  // Each node writes only its own row and its two terminal arcs, so the loop
  // is parallel and its result does not depend on the thread count.
  void set_capacities(int alpha, const std::vector<int>& labels)
  {
    const std::uint32_t source_row = m_row[m_num_nodes], sink_row = m_row[m_num_nodes + 1];
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, m_num_nodes, 4096),
                      [&](const tbb::blocked_range<std::uint32_t>& range) {
      for (std::uint32_t v = range.begin(); v != range.end(); ++v) {
        const std::uint32_t r = m_row[v], r_end = m_row[v + 1];
        const int lv = labels[v];
        m_residual[r + 1] = Capacity(0);
        m_residual[sink_row + v] = Capacity(0);
        if (lv == alpha) {
          m_residual[r] = Capacity(0);
          m_residual[source_row + v] = Capacity(0);
          for (std::uint32_t a = r + 2; a < r_end; ++a) m_residual[a] = Capacity(0);
          continue;
        }
        double keep = m_problem.unary_cost(v, lv);
        const double take = m_problem.unary_cost(v, alpha);
        for (std::uint32_t a = r + 2; a < r_end; ++a) {
          const int lu = labels[head(v, a)];
          const double w = m_problem.weights[m_edge[potts_arc(v, a)]];
          if (lu == alpha) {
            keep += w;
            m_residual[a] = Capacity(0);
          } else if (lu == lv) {
            m_residual[a] = static_cast<Capacity>(w);
          } else {
            keep += 0.5 * w;
            m_residual[a] = static_cast<Capacity>(0.5 * w);
          }
        }
        if (keep > take) {
          m_residual[r] = static_cast<Capacity>(keep - take); // v -> sink: paid when v keeps l_v
          m_residual[source_row + v] = Capacity(0);
        } else {
          m_residual[r] = Capacity(0);
          m_residual[source_row + v] = static_cast<Capacity>(take - keep); // paid when v takes alpha
        }
      }
    });
  }

  std::uint32_t head(std::uint32_t v, std::uint32_t a) const { return boost::target(Arc(v, a), m_graph); }
  // The index among the node-node arcs of arc a of row v < N: the rows before
  // v and row v itself start with two terminal arcs each.
  static std::uint32_t potts_arc(std::uint32_t v, std::uint32_t a) { return a - 2 * (v + 1); }
  // Boost's BK reads the reverse of an arc as an arc (tail, index); the tail
  // is the arc's head, so 4 bytes per arc hold it where an array of
  // descriptors took 8 (at 1M faces, 7M arcs: 28 MB of the solve's peak).
  auto reverse_arcs() const
  {
    return boost::make_function_property_map<Arc>(
      [this](const Arc& a) { return Arc(boost::target(a, m_graph), m_reverse[a.idx]); });
  }

  const Potts_problem& m_problem;
  std::uint32_t m_num_nodes;
  std::uint32_t m_source;
  std::uint32_t m_sink;
  std::vector<std::uint32_t> m_row;  // row offsets, N + 3
  std::vector<std::uint32_t> m_edge; // Potts edge of every node-node arc, by potts_arc()
  Graph m_graph;
  std::vector<Capacity> m_residual;  // capacities, then residual capacities
  std::vector<std::uint32_t> m_reverse;  // the reverse of every arc, by index
  std::vector<Arc> m_predecessor;
  std::vector<Color> m_color;
  std::vector<std::int32_t> m_distance;
};

template <typename Capacity>
Alpha_expansion_result solve(const Potts_problem& problem, std::vector<int>& labels,
                             const Alpha_expansion_options& options)
{
  const auto start = std::chrono::steady_clock::now();
  Alpha_expansion_result result;
  result.initial_energy = result.energy = potts_energy(problem, labels);
  if (problem.num_nodes == 0 || problem.num_labels < 2 || options.max_sweeps < 1) {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  Expansion_graph<Capacity> graph(problem);
  std::vector<std::uint32_t> moved;
  moved.reserve(problem.num_nodes);
  double energy = result.energy;
  // After an accepted expansion on alpha the labeling is optimal for the
  // alpha move (every labeling that move could reach was reachable by the
  // move just made), so once the last num_labels expansions changed nothing
  // but that one, no move can lower the energy: the solve has converged.
  int expansions_without_change = 0;
  bool converged = false;
  for (int sweep = 0; sweep < options.max_sweeps && !converged; ++sweep) {
    const double sweep_start_energy = energy;
    bool changed = false;
    for (int alpha = 0; alpha < problem.num_labels; ++alpha) {
      graph.expand(alpha, labels, moved);
      ++result.expansions;
      const double delta = moved.empty() ? 0.0 : graph.move_delta(alpha, labels, moved);
      if (delta < 0.0) {
        for (const std::uint32_t v : moved) labels[v] = alpha;
        energy += delta;
        changed = true;
        ++result.accepted_expansions;
        expansions_without_change = 1;
      } else if (++expansions_without_change >= problem.num_labels) {
        converged = true;
        break;
      }
    }
    ++result.sweeps;
    energy = potts_energy(problem, labels); // drop the rounding of the running sum
    result.sweep_energies.push_back(energy);
    if (options.sweep_done) options.sweep_done(result.sweeps, options.max_sweeps, energy);
    if (!changed || sweep_start_energy - energy < options.relative_tolerance * std::abs(energy)) converged = true;
  }
  result.energy = energy;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

} // namespace
} // namespace internal

Alpha_expansion_result alpha_expansion(const Potts_problem& problem, std::vector<int>& labels,
                                       const Alpha_expansion_options& options)
{
  validate_potts_problem(problem, labels);
  if (labels.empty()) labels = argmin_unary_labels(problem);
  return options.capacity_precision == Capacity_precision::single_precision
           ? internal::solve<float>(problem, labels, options)
           : internal::solve<double>(problem, labels, options);
}

} // namespace sml
