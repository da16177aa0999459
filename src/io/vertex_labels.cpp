// SPDX-License-Identifier: GPL-3.0-or-later
// Per-vertex labels: the area-weighted majority of the incident faces' classes.
#include <sml/io/vertex_labels.h>

#include "io/input_mesh_order.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace sml {

std::vector<int> vertex_labels_from_faces(std::size_t num_vertices,
                                          const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                          const std::vector<double>& face_weights,
                                          const std::vector<int>& face_labels)
{
  const std::size_t F = triangles.size();
  if (face_weights.size() != F || face_labels.size() != F)
    throw std::invalid_argument("vertex labels: " + std::to_string(face_labels.size()) + " labels and " +
                                std::to_string(face_weights.size()) + " weights for " + std::to_string(F) + " faces");
  // The faces of each vertex (CSR), in increasing face order.
  std::vector<std::uint32_t> offset(num_vertices + 1, 0);
  for (std::size_t f = 0; f < F; ++f) {
    if (face_labels[f] < -1)
      throw std::invalid_argument("vertex labels: face " + std::to_string(f) + " has label " +
                                  std::to_string(face_labels[f]) + ", expected -1 or a class index");
    for (const std::uint32_t v : triangles[f]) {
      if (v >= num_vertices)
        throw std::invalid_argument("vertex labels: face " + std::to_string(f) + " has vertex " + std::to_string(v) +
                                    ", expected < " + std::to_string(num_vertices));
      ++offset[std::size_t(v) + 1];
    }
  }
  for (std::size_t v = 0; v < num_vertices; ++v) offset[v + 1] += offset[v];
  std::vector<std::uint32_t> incident(offset[num_vertices]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t f = 0; f < F; ++f)
      for (const std::uint32_t v : triangles[f]) incident[fill[v]++] = std::uint32_t(f);
  }
  // A face listing one vertex twice (a repeated-index face) counts once for it.
  std::vector<int> labels(num_vertices, -1);
  std::vector<std::pair<int, double>> votes;  // (class, summed weight), a handful per vertex
  for (std::size_t v = 0; v < num_vertices; ++v) {
    votes.clear();
    std::uint32_t previous = std::uint32_t(-1);
    for (std::uint32_t k = offset[v]; k < offset[v + 1]; ++k) {
      const std::uint32_t f = incident[k];
      if (f == previous) continue;
      previous = f;
      const int l = face_labels[f];
      if (l < 0) continue;  // void: ignored (the vertex stays -1 when every face is void)
      auto it = votes.begin();
      while (it != votes.end() && it->first != l) ++it;
      if (it == votes.end()) votes.emplace_back(l, face_weights[f]);
      else it->second += face_weights[f];
    }
    int best = -1;
    double best_weight = 0;
    for (const auto& [l, w] : votes)
      if (best < 0 || w > best_weight || (w == best_weight && l < best)) best = l, best_weight = w;
    labels[v] = best;
  }
  return labels;
}

std::vector<int> vertex_labels(const Triangle_arrays& triangles, const std::vector<int>& face_labels)
{
  return vertex_labels_from_faces(triangles.points.size(), triangles.triangles, compute_face_areas(triangles),
                                  face_labels);
}

std::vector<int> input_vertex_labels(const Mesh& mesh, const std::vector<int>& face_labels)
{
  if (mesh.has_garbage()) throw std::invalid_argument("vertex labels: the mesh has removed elements");
  if (face_labels.size() != mesh.number_of_faces())
    throw std::invalid_argument("vertex labels: " + std::to_string(face_labels.size()) + " labels for " +
                                std::to_string(mesh.number_of_faces()) + " faces");
  const internal::Input_mesh_order order(mesh);
  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(mesh.number_of_faces());
  for (const face_descriptor f : mesh.faces()) triangles.push_back(order.face(f));
  // The areas the pipeline weighs faces by (compute_face_areas of the mesh's arrays).
  const std::vector<double> areas = compute_face_areas(make_triangle_arrays(mesh));
  return vertex_labels_from_faces(order.num_vertices(), triangles, areas, face_labels);
}

} // namespace sml
