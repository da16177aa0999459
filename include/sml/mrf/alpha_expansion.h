// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MRF_ALPHA_EXPANSION_H
#define SML_MRF_ALPHA_EXPANSION_H

/// \file alpha_expansion.h
/// Alpha-expansion (Boykov, Veksler, Zabih 2001) for Potts MRFs with per-edge
/// weights, each expansion move solved exactly by
/// `boost::boykov_kolmogorov_max_flow`. Two entry points: the compiled core on
/// a `Potts_problem`, and a CGAL-style function template over any Boost graph
/// with property maps (the interface of `CGAL::alpha_expansion_graphcut`),
/// which copies its input into a `Potts_problem` and calls the core.

#include <sml/mrf/potts_problem.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <boost/graph/graph_traits.hpp>
#include <boost/property_map/property_map.hpp>

#include <cstddef>
#include <stdexcept>
#include <functional>
#include <vector>

namespace sml {

/// Precision of the max-flow capacities. Energies are always summed in double.
enum class Capacity_precision { single_precision, double_precision };

/// Options of the alpha-expansion solver.
struct Alpha_expansion_options
{
  /// At most this many sweeps (one expansion per label, labels in the fixed
  /// order 0..L-1).
  int max_sweeps = 20;
  /// Stop after a sweep that lowers the energy by less than
  /// `relative_tolerance * |E|` (0: stop only when a sweep changes nothing).
  double relative_tolerance = 1e-6;
  /// Capacity type of the flow graph. Double by default: on the 1M-facet
  /// benchmark (test/bench) float and double took the same time (1.36 s vs
  /// 1.35 s CPU) and reached the same energy, and double keeps the unary
  /// differences exact; float saves 4 bytes per arc.
  Capacity_precision capacity_precision = Capacity_precision::double_precision;
  /// Called after each sweep with (sweeps done, max_sweeps, energy); may be
  /// empty. For progress display: it does not change the result.
  std::function<void(int, int, double)> sweep_done;
};

/// What a solve did.
struct Alpha_expansion_result
{
  /// Energy of the returned labeling.
  double energy = 0.0;
  /// Energy of the starting labeling.
  double initial_energy = 0.0;
  /// Energy after every sweep, in order.
  std::vector<double> sweep_energies;
  /// Number of sweeps run.
  int sweeps = 0;
  /// Number of expansion moves (max-flow computations) run.
  int expansions = 0;
  /// Number of expansion moves that were accepted (lowered the energy).
  int accepted_expansions = 0;
  /// Wall seconds of the whole solve, flow-graph construction included.
  double seconds = 0.0;
};

/// Minimises the Potts energy of `problem` by alpha-expansion.
///
/// The flow graph (a Boost CSR graph with its reverse-edge map) is built once
/// per call; every expansion refreshes its capacities, and only the nodes not
/// labelled alpha are variables (alpha-labelled nodes are disconnected and
/// their edges become unary terms). The Potts term needs no auxiliary node
/// (Kolmogorov-Zabih reparametrisation). A move is kept only if it lowers the
/// energy, so the energy never increases. The result does not depend on the
/// number of threads.
///
/// \param problem the MRF (checked with `validate_potts_problem`).
/// \param labels in: the starting labeling, or empty to start from the
///        per-node argmin of the unary costs; out: the labeling found.
/// \param options sweeps, tolerance and capacity precision.
/// \returns energies, counts and time of the solve.
/// \throws std::invalid_argument when the problem or the labels are inconsistent.
Alpha_expansion_result alpha_expansion(const Potts_problem& problem, std::vector<int>& labels,
                                       const Alpha_expansion_options& options = Alpha_expansion_options());

/// Copies a Boost graph with property maps into a `Potts_problem`.
///
/// \tparam Graph a model of `VertexListGraph` and `EdgeListGraph`
/// \tparam EdgeWeightMap a `ReadablePropertyMap`, edge descriptor -> double
/// \tparam VertexLabelCostMap a `ReadablePropertyMap`, vertex descriptor ->
///         a random-access container of the label costs (`std::vector<double>`)
/// \tparam NamedParameters may hold `vertex_index_map`
/// \param graph the graph; its edges are the Potts pairs
/// \param edge_weight_map the weight \f$ w_{uv} \geq 0 \f$ of every edge
/// \param vertex_label_cost_map the unary costs of every vertex, one per label
/// \param np optional named parameters: `vertex_index_map` (default: the
///        internal index of a CGAL graph, or an automatically initialised one;
///        as with CGAL, pass `get(boost::vertex_index, g)` for a Boost `adjacency_list`)
/// \returns the problem, node `i` being the vertex of index `i`
template <typename Graph, typename EdgeWeightMap, typename VertexLabelCostMap,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
Potts_problem make_potts_problem(const Graph& graph, EdgeWeightMap edge_weight_map,
                                 VertexLabelCostMap vertex_label_cost_map,
                                 const NamedParameters& np = CGAL::parameters::default_values())
{
  const auto vertex_index = CGAL::get_initialized_vertex_index_map(graph, np);
  Potts_problem problem;
  problem.num_nodes = static_cast<std::size_t>(num_vertices(graph));
  if (problem.num_nodes == 0) return problem;
  bool first = true;
  for (auto v : CGAL::make_range(vertices(graph))) {
    const auto& costs = get(vertex_label_cost_map, v);
    if (first) {
      problem.num_labels = static_cast<int>(costs.size());
      problem.unary.resize(problem.num_nodes * costs.size());
      first = false;
    }
    if (static_cast<int>(costs.size()) != problem.num_labels)
      throw std::invalid_argument("make_potts_problem: vertices have different numbers of label costs");
    const std::size_t i = static_cast<std::size_t>(get(vertex_index, v));
    if (i >= problem.num_nodes) throw std::invalid_argument("make_potts_problem: vertex index out of range");
    for (int l = 0; l < problem.num_labels; ++l) problem.unary[i * problem.num_labels + l] = costs[l];
  }
  problem.edges.reserve(static_cast<std::size_t>(num_edges(graph)));
  problem.weights.reserve(static_cast<std::size_t>(num_edges(graph)));
  for (auto e : CGAL::make_range(edges(graph))) {
    problem.edges.push_back({static_cast<std::uint32_t>(get(vertex_index, source(e, graph))),
                             static_cast<std::uint32_t>(get(vertex_index, target(e, graph)))});
    problem.weights.push_back(static_cast<double>(get(edge_weight_map, e)));
  }
  return problem;
}

/// Alpha-expansion over any Boost graph, with the interface of
/// `CGAL::alpha_expansion_graphcut`: `vertex_label_map` holds the starting
/// labeling and receives the result.
///
/// \tparam Graph a model of `VertexListGraph` and `EdgeListGraph`
/// \tparam EdgeWeightMap a `ReadablePropertyMap`, edge descriptor -> double
/// \tparam VertexLabelCostMap a `ReadablePropertyMap`, vertex descriptor ->
///         `std::vector<double>` (one cost per label)
/// \tparam VertexLabelMap a `ReadWritePropertyMap`, vertex descriptor -> an integral label
/// \tparam NamedParameters may hold `vertex_index_map`
/// \param graph the graph
/// \param edge_weight_map the Potts weight of every edge
/// \param vertex_label_cost_map the unary costs
/// \param vertex_label_map the labels, read as the start and written with the result
/// \param options solver options
/// \param np optional named parameters: `vertex_index_map`
/// \returns the report of the solve; its `energy` is the energy of the written labels
template <typename Graph, typename EdgeWeightMap, typename VertexLabelCostMap, typename VertexLabelMap,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
Alpha_expansion_result alpha_expansion(const Graph& graph, EdgeWeightMap edge_weight_map,
                                       VertexLabelCostMap vertex_label_cost_map, VertexLabelMap vertex_label_map,
                                       const Alpha_expansion_options& options,
                                       const NamedParameters& np = CGAL::parameters::default_values())
{
  const Potts_problem problem = make_potts_problem(graph, edge_weight_map, vertex_label_cost_map, np);
  const auto vertex_index = CGAL::get_initialized_vertex_index_map(graph, np);
  std::vector<int> labels(problem.num_nodes);
  for (auto v : CGAL::make_range(vertices(graph)))
    labels[static_cast<std::size_t>(get(vertex_index, v))] = static_cast<int>(get(vertex_label_map, v));
  Alpha_expansion_result result = alpha_expansion(problem, labels, options);
  using Label = typename boost::property_traits<VertexLabelMap>::value_type;
  for (auto v : CGAL::make_range(vertices(graph)))
    put(vertex_label_map, v, static_cast<Label>(labels[static_cast<std::size_t>(get(vertex_index, v))]));
  return result;
}

/// Same as above with the default options; a drop-in for
/// `CGAL::alpha_expansion_graphcut(graph, edge_cost_map, vertex_label_cost_map, vertex_label_map, np)`.
/// \returns the energy of the labeling written to `vertex_label_map`
template <typename Graph, typename EdgeWeightMap, typename VertexLabelCostMap, typename VertexLabelMap,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
double alpha_expansion(const Graph& graph, EdgeWeightMap edge_weight_map, VertexLabelCostMap vertex_label_cost_map,
                       VertexLabelMap vertex_label_map, const NamedParameters& np = CGAL::parameters::default_values())
{
  return alpha_expansion(graph, edge_weight_map, vertex_label_cost_map, vertex_label_map,
                         Alpha_expansion_options(), np).energy;
}

} // namespace sml

#endif // SML_MRF_ALPHA_EXPANSION_H
