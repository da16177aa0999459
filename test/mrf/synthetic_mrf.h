// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_MRF_SYNTHETIC_MRF_H
#define SML_TEST_MRF_SYNTHETIC_MRF_H

// Inputs of the MRF tests and of the solver benchmark: random Potts problems,
// grid and torus meshes with varying normals, noisy unaries on a mesh dual,
// and the reference solve by CGAL::alpha_expansion_graphcut on the same input.

#include <sml/internal/cgal_alpha_expansion_input.h>
#include <sml/mesh.h>
#include <sml/mrf/potts_problem.h>

#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace sml {
namespace test {

// Uniform in [0, 1) from the raw mt19937 output (the standard distributions
// differ between library implementations; this does not).
inline double uniform01(std::mt19937& rng) { return (rng() >> 8) * (1.0 / 16777216.0); }

// A random graph with `num_edges` edges between distinct random nodes,
// unaries uniform in [0, unary_scale) and weights uniform in [0, weight_scale).
inline Potts_problem random_potts_problem(unsigned seed, std::size_t num_nodes, std::size_t num_edges, int num_labels,
                                          double unary_scale = 1.0, double weight_scale = 0.5)
{
  std::mt19937 rng(seed);
  Potts_problem p;
  p.num_nodes = num_nodes;
  p.num_labels = num_labels;
  p.unary.resize(num_nodes * num_labels);
  for (double& c : p.unary) c = unary_scale * uniform01(rng);
  while (p.edges.size() < num_edges && num_nodes > 1) {
    const auto u = static_cast<std::uint32_t>(rng() % num_nodes), v = static_cast<std::uint32_t>(rng() % num_nodes);
    if (u == v) continue;
    p.edges.push_back({u, v});
    p.weights.push_back(weight_scale * uniform01(rng));
  }
  return p;
}

// An nx x ny grid of squares split in two triangles, on the height field
// z = 0.15 sin(7x) cos(5y) over [0,1]^2 (normals vary), or, when `torus`, on
// a torus (closed: every edge has two faces).
inline Mesh make_grid_mesh(std::size_t nx, std::size_t ny, bool torus = false)
{
  Mesh mesh;
  const std::size_t vx = torus ? nx : nx + 1, vy = torus ? ny : ny + 1;
  std::vector<vertex_descriptor> vertex(vx * vy);
  for (std::size_t j = 0; j < vy; ++j)
    for (std::size_t i = 0; i < vx; ++i) {
      const double x = double(i) / nx, y = double(j) / ny;
      if (torus) {
        const double a = 2 * M_PI * x, b = 2 * M_PI * y, r = 3.0 + std::cos(b);
        vertex[j * vx + i] = mesh.add_vertex(Point_3(r * std::cos(a), r * std::sin(a), std::sin(b)));
      } else {
        vertex[j * vx + i] = mesh.add_vertex(Point_3(x, y, 0.15 * std::sin(7 * x) * std::cos(5 * y)));
      }
    }
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const std::size_t i1 = (i + 1) % vx, j1 = (j + 1) % vy;
      const auto a = vertex[j * vx + i], b = vertex[j * vx + i1], c = vertex[j1 * vx + i1], d = vertex[j1 * vx + i];
      mesh.add_face(a, b, c);
      mesh.add_face(a, c, d);
    }
  return mesh;
}

// Unaries -log p of a noisy classifier on the faces of a mesh: the true label
// comes from the face centroid (four wavy regions); the likelihood mixes a
// per-face noise with clustered errors (blobs where one wrong label is
// favoured), then is normalised and floored.
inline void add_noisy_unaries(Potts_problem& p, const std::vector<Eigen::Vector3d>& centroids, int num_labels,
                              unsigned seed, std::vector<int>* truth = nullptr)
{
  std::mt19937 rng(seed);
  p.num_labels = num_labels;
  p.unary.assign(p.num_nodes * num_labels, 0.0);
  if (truth) truth->assign(p.num_nodes, 0);
  Eigen::Vector3d lo = centroids.empty() ? Eigen::Vector3d::Zero() : centroids[0], hi = lo;
  for (const auto& c : centroids) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const Eigen::Vector3d size = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-12));
  struct Blob { Eigen::Vector3d centre; double radius; int label; };
  std::vector<Blob> blobs(40);
  for (auto& b : blobs) {
    b.centre = lo + Eigen::Vector3d(uniform01(rng), uniform01(rng), uniform01(rng)).cwiseProduct(size);
    b.radius = (0.02 + 0.05 * uniform01(rng)) * size.maxCoeff();
    b.label = static_cast<int>(rng() % num_labels);
  }
  std::vector<double> prob(num_labels);
  for (std::size_t f = 0; f < p.num_nodes; ++f) {
    const Eigen::Vector3d q = (centroids[f] - lo).cwiseQuotient(size);
    const double wave = 0.1 * std::sin(9 * q.y()) + 0.08 * std::cos(7 * q.z());
    const int label = (int(q.x() + wave > 0.5) + 2 * int(q.y() - wave > 0.5)) % num_labels;
    if (truth) (*truth)[f] = label;
    double sum = 0.0;
    for (int l = 0; l < num_labels; ++l) {
      prob[l] = 0.15 + uniform01(rng) + (l == label ? 0.55 : 0.0);
      sum += prob[l];
    }
    for (const auto& b : blobs)
      if ((centroids[f] - b.centre).norm() < b.radius) {
        prob[b.label] += 1.2;
        sum += 1.2;
      }
    for (int l = 0; l < num_labels; ++l) p.unary[f * num_labels + l] = -std::log(std::max(prob[l] / sum, 1e-6));
  }
}

// CGAL::alpha_expansion_graphcut (old, vector API) on the same problem,
// started from `labels`.
template <typename Tag = CGAL::Alpha_expansion_boost_adjacency_list_tag>
std::vector<int> cgal_alpha_expansion(const Potts_problem& p, const std::vector<int>& start, Tag tag = Tag())
{
  sml::internal::Cgal_alpha_expansion_input in = sml::internal::cgal_alpha_expansion_input(p, start);
  CGAL::alpha_expansion_graphcut(in.edges, p.weights, in.cost, in.labels, tag);
  return std::vector<int>(in.labels.begin(), in.labels.end());
}

} // namespace test
} // namespace sml

#endif // SML_TEST_MRF_SYNTHETIC_MRF_H
