// SPDX-License-Identifier: GPL-3.0-or-later
#include "mrf/synthetic_mrf.h"

#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>

#include <CGAL/boost/graph/Dual.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/property_map/function_property_map.hpp>

#include <gtest/gtest.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_generic_alpha_expansion_test {

namespace {

using namespace sml;

TEST(GenericAlphaExpansion, BoostAdjacencyListGivesTheCoreResult)
{
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                      boost::property<boost::edge_weight_t, double>>;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Potts_problem p = test::random_potts_problem(seed, 400, 1200, 4);
    Graph g(p.num_nodes);
    for (std::size_t k = 0; k < p.edges.size(); ++k) boost::add_edge(p.edges[k][0], p.edges[k][1], p.weights[k], g);
    std::vector<std::vector<double>> costs(p.num_nodes);
    for (std::size_t v = 0; v < p.num_nodes; ++v)
      for (int l = 0; l < p.num_labels; ++l) costs[v].push_back(p.unary_cost(v, l));
    std::vector<int> start = argmin_unary_labels(p);
    std::vector<std::size_t> generic_labels(start.begin(), start.end());

    const double energy = sml::alpha_expansion(g, boost::get(boost::edge_weight, g),
                                               boost::make_iterator_property_map(costs.begin(), boost::get(boost::vertex_index, g)),
                                               boost::make_iterator_property_map(generic_labels.begin(), boost::get(boost::vertex_index, g)),
                                               CGAL::parameters::vertex_index_map(boost::get(boost::vertex_index, g)));
    std::vector<int> core_labels;
    const auto r = alpha_expansion(p, core_labels);
    EXPECT_DOUBLE_EQ(energy, r.energy);
    EXPECT_EQ(std::vector<int>(generic_labels.begin(), generic_labels.end()), core_labels);
  }
}

TEST(GenericAlphaExpansion, SurfaceMeshDualGivesTheCoreResult)
{
  Mesh mesh = test::make_grid_mesh(40, 30, true); // a closed torus: every dual edge has two faces
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  const auto normals = compute_face_normals(tris);
  Potts_problem p = mesh_potts_problem(mesh, normals, 0.2, 1.0);
  test::add_noisy_unaries(p, compute_face_centroids(tris), 4, 5);

  using Dual = CGAL::Dual<Mesh>;
  const Dual dual(mesh);
  auto edge_weight = boost::make_function_property_map<boost::graph_traits<Dual>::edge_descriptor, double>(
    [&](boost::graph_traits<Dual>::edge_descriptor e) {
      const halfedge_descriptor h = mesh.halfedge(e);
      return potts_pair_weight(normals[mesh.face(h).idx()], normals[mesh.face(mesh.opposite(h)).idx()], 0.2, 1.0);
    });
  auto label_costs = boost::make_function_property_map<face_descriptor, std::vector<double>>([&](face_descriptor f) {
    return std::vector<double>(p.unary.begin() + f.idx() * 4, p.unary.begin() + (f.idx() + 1) * 4);
  });
  auto face_label = mesh.add_property_map<face_descriptor, int>("f:label", 0).first;
  const std::vector<int> start = argmin_unary_labels(p);
  for (face_descriptor f : mesh.faces()) face_label[f] = start[f.idx()];

  Alpha_expansion_options options;
  const auto generic = sml::alpha_expansion(dual, edge_weight, label_costs, face_label, options,
                                            CGAL::parameters::vertex_index_map(get(boost::face_index, mesh)));
  std::vector<int> core_labels;
  const auto core = alpha_expansion(p, core_labels, options);
  EXPECT_DOUBLE_EQ(generic.energy, core.energy);
  EXPECT_EQ(generic.sweep_energies, core.sweep_energies);
  for (face_descriptor f : mesh.faces()) ASSERT_EQ(face_label[f], core_labels[f.idx()]);
}

} // namespace

} // namespace sml_generic_alpha_expansion_test
