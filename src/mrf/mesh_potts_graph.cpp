// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/mrf/mesh_potts_graph.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace sml {

std::vector<std::array<std::uint32_t, 2>> mesh_face_adjacency(const Mesh& mesh)
{
  if (mesh.has_garbage())
    throw std::invalid_argument("mesh_face_adjacency: the mesh has removed elements; call collect_garbage() first");
  std::vector<std::array<std::uint32_t, 2>> pairs;
  pairs.reserve(mesh.number_of_edges());
  for (const auto e : mesh.edges()) {
    const halfedge_descriptor h = mesh.halfedge(e);
    const face_descriptor f = mesh.face(h), g = mesh.face(mesh.opposite(h));
    if (f == Mesh::null_face() || g == Mesh::null_face()) continue;
    pairs.push_back({static_cast<std::uint32_t>(f.idx()), static_cast<std::uint32_t>(g.idx())});
  }
  return pairs;
}

std::vector<std::array<std::uint32_t, 2>> mesh_face_adjacency(const Triangle_arrays& triangles)
{
  // Bucket the triangle edges by their lower vertex (a counting sort, O(F)),
  // then sort each small bucket by (upper vertex, face): cheaper than sorting
  // all 3F edges at once.
  const std::size_t num_vertices = triangles.points.size();
  std::vector<std::uint32_t> offset(num_vertices + 1, 0);
  for (const auto& t : triangles.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      if (std::max(a, b) >= num_vertices) throw std::invalid_argument("mesh_face_adjacency: vertex index out of range");
      ++offset[std::min(a, b) + 1];
    }
  for (std::size_t v = 0; v < num_vertices; ++v) offset[v + 1] += offset[v];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bucket(offset[num_vertices]); // (upper vertex, face)
  {
    std::vector<std::uint32_t> next(offset.begin(), offset.end() - 1);
    for (std::size_t f = 0; f < triangles.triangles.size(); ++f) {
      const auto& t = triangles.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = t[k], b = t[(k + 1) % 3];
        if (a == b) continue;
        bucket[next[std::min(a, b)]++] = {std::max(a, b), static_cast<std::uint32_t>(f)};
      }
    }
  }
  std::vector<std::array<std::uint32_t, 2>> pairs;
  pairs.reserve(triangles.triangles.size() * 3 / 2);
  for (std::size_t v = 0; v < num_vertices; ++v) {
    const auto first = bucket.begin() + offset[v], last = bucket.begin() + offset[v + 1];
    std::sort(first, last);
    for (auto group = first; group != last;) {
      auto group_end = group;
      while (group_end != last && group_end->first == group->first) ++group_end;
      for (auto i = group; i != group_end; ++i)
        for (auto j = i + 1; j != group_end; ++j)
          if (i->second != j->second) pairs.push_back({i->second, j->second});
      group = group_end;
    }
  }
  return pairs;
}

double potts_pair_weight(const Eigen::Vector3d& n_f, const Eigen::Vector3d& n_h, double mu2, double mu3)
{
  // atan2 of |cross| and dot is accurate for small angles, where acos is not.
  const double angle = std::atan2(n_f.cross(n_h).norm(), n_f.dot(n_h));
  constexpr double half_pi = 1.5707963267948966;
  return mu3 + mu2 * std::exp(-angle * angle / (2.0 * half_pi * half_pi));
}

std::vector<double> potts_edge_weights(const std::vector<std::array<std::uint32_t, 2>>& edges,
                                       const std::vector<Eigen::Vector3d>& face_normals, double mu2, double mu3)
{
  if (!(mu2 >= 0.0) || !(mu3 >= 0.0) || !std::isfinite(mu2) || !std::isfinite(mu3))
    throw std::invalid_argument("potts_edge_weights: mu2 and mu3 must be finite and >= 0");
  for (const auto& e : edges)
    if (e[0] >= face_normals.size() || e[1] >= face_normals.size())
      throw std::invalid_argument("potts_edge_weights: face index out of range of the normals");
  std::vector<double> weights(edges.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), 8192),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k)
      weights[k] = potts_pair_weight(face_normals[edges[k][0]], face_normals[edges[k][1]], mu2, mu3);
  });
  return weights;
}

namespace {

Potts_problem make_problem(std::size_t num_faces, std::vector<std::array<std::uint32_t, 2>>&& edges,
                           const std::vector<Eigen::Vector3d>& face_normals, double mu2, double mu3)
{
  if (face_normals.size() != num_faces)
    throw std::invalid_argument("mesh_potts_problem: " + std::to_string(face_normals.size()) + " normals for " +
                                std::to_string(num_faces) + " faces");
  Potts_problem problem;
  problem.num_nodes = num_faces;
  problem.weights = potts_edge_weights(edges, face_normals, mu2, mu3);
  problem.edges = std::move(edges);
  return problem;
}

} // namespace

Potts_problem mesh_potts_problem(const Mesh& mesh, const std::vector<Eigen::Vector3d>& face_normals, double mu2,
                                 double mu3)
{
  return make_problem(mesh.number_of_faces(), mesh_face_adjacency(mesh), face_normals, mu2, mu3);
}

Potts_problem mesh_potts_problem(const Triangle_arrays& triangles, const std::vector<Eigen::Vector3d>& face_normals,
                                 double mu2, double mu3)
{
  return make_problem(triangles.num_faces(), mesh_face_adjacency(triangles), face_normals, mu2, mu3);
}

} // namespace sml
