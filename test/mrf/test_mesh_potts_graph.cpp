// SPDX-License-Identifier: GPL-3.0-or-later
#include "mrf/synthetic_mrf.h"

#include <sml/mrf/mesh_potts_graph.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_mesh_potts_graph_test {

namespace {

using namespace sml;
using Pair_set = std::set<std::pair<std::uint32_t, std::uint32_t>>;

Pair_set unordered(const std::vector<std::array<std::uint32_t, 2>>& pairs)
{
  Pair_set s;
  for (const auto& e : pairs) s.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  return s;
}

TEST(MeshPottsGraph, BordersAndSeveralComponents)
{
  // Two triangles sharing edge (1,2), and a separate triangle.
  Mesh mesh;
  std::vector<vertex_descriptor> v;
  for (const auto& p : {Point_3(0, 0, 0), Point_3(1, 0, 0), Point_3(0, 1, 0), Point_3(1, 1, 0), Point_3(5, 5, 5),
                        Point_3(6, 5, 5), Point_3(5, 6, 5)})
    v.push_back(mesh.add_vertex(p));
  mesh.add_face(v[0], v[1], v[2]);
  mesh.add_face(v[1], v[3], v[2]);
  mesh.add_face(v[4], v[5], v[6]);
  EXPECT_EQ(unordered(mesh_face_adjacency(mesh)), (Pair_set{{0, 1}}));
  EXPECT_EQ(unordered(mesh_face_adjacency(make_triangle_arrays(mesh))), (Pair_set{{0, 1}}));
}

TEST(MeshPottsGraph, GridAndTorusCounts)
{
  const std::size_t nx = 13, ny = 7;
  const Mesh grid = test::make_grid_mesh(nx, ny);
  const auto pairs = mesh_face_adjacency(grid);
  EXPECT_EQ(pairs.size(), 3 * nx * ny - nx - ny); // interior edges of the triangulated grid
  EXPECT_EQ(unordered(pairs), unordered(mesh_face_adjacency(make_triangle_arrays(grid))));
  EXPECT_EQ(unordered(pairs).size(), pairs.size());

  const Mesh torus = test::make_grid_mesh(nx, ny, true);
  EXPECT_EQ(mesh_face_adjacency(torus).size(), 3 * nx * ny); // closed: every edge
  EXPECT_EQ(unordered(mesh_face_adjacency(torus)), unordered(mesh_face_adjacency(make_triangle_arrays(torus))));
}

TEST(MeshPottsGraph, NonManifoldEdgeGivesAllPairs)
{
  Triangle_arrays soup;
  soup.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {5, 5, 5}};
  soup.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {5, 5, 2}}; // three faces on edge (0,1); a degenerate face
  EXPECT_EQ(unordered(mesh_face_adjacency(soup)), (Pair_set{{0, 1}, {0, 2}, {1, 2}}));
}

TEST(MeshPottsGraph, PairWeights)
{
  const Eigen::Vector3d z(0, 0, 1), x(1, 0, 0);
  const double mu2 = 0.2, mu3 = 1.0;
  EXPECT_DOUBLE_EQ(potts_pair_weight(z, z, mu2, mu3), mu2 + mu3);
  EXPECT_NEAR(potts_pair_weight(z, x, mu2, mu3), mu3 + mu2 * std::exp(-0.5), 1e-12);  // pi/2
  EXPECT_NEAR(potts_pair_weight(z, -z, mu2, mu3), mu3 + mu2 * std::exp(-2.0), 1e-12); // pi
  const Eigen::Vector3d tilted(0, std::sin(0.3), std::cos(0.3));
  EXPECT_NEAR(potts_pair_weight(z, tilted, mu2, mu3),
              mu3 + mu2 * std::exp(-0.09 / (2 * M_PI / 2 * M_PI / 2)), 1e-12);
  EXPECT_DOUBLE_EQ(potts_pair_weight(z, Eigen::Vector3d::Zero(), mu2, mu3), mu2 + mu3); // degenerate face
  EXPECT_THROW(potts_edge_weights({{0, 1}}, {z, z}, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(potts_edge_weights({{0, 2}}, {z, z}, 1.0, 1.0), std::invalid_argument);
}

TEST(MeshPottsGraph, ProblemFromMeshAndArraysAgree)
{
  const Mesh mesh = test::make_grid_mesh(20, 10);
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  const auto normals = compute_face_normals(tris);
  const Potts_problem a = mesh_potts_problem(mesh, normals, 0.2, 1.0);
  const Potts_problem b = mesh_potts_problem(tris, normals, 0.2, 1.0);
  EXPECT_EQ(a.num_nodes, 400u);
  EXPECT_EQ(a.num_labels, 0);
  EXPECT_TRUE(a.unary.empty());
  ASSERT_EQ(a.edges.size(), a.weights.size());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> wa;
  for (std::size_t k = 0; k < a.edges.size(); ++k)
    wa[{std::min(a.edges[k][0], a.edges[k][1]), std::max(a.edges[k][0], a.edges[k][1])}] = a.weights[k];
  for (std::size_t k = 0; k < b.edges.size(); ++k) {
    const double w = wa.at({std::min(b.edges[k][0], b.edges[k][1]), std::max(b.edges[k][0], b.edges[k][1])});
    EXPECT_DOUBLE_EQ(w, b.weights[k]);
    EXPECT_GT(w, 1.0);
    EXPECT_LE(w, 1.2 + 1e-12);
  }
  EXPECT_LT(*std::min_element(a.weights.begin(), a.weights.end()), 1.2 - 1e-4); // the normals do vary
  EXPECT_THROW(mesh_potts_problem(mesh, std::vector<Eigen::Vector3d>(3), 0.2, 1.0), std::invalid_argument);
}

} // namespace

} // namespace sml_mesh_potts_graph_test
