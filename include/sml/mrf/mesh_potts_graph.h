// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MRF_MESH_POTTS_GRAPH_H
#define SML_MRF_MESH_POTTS_GRAPH_H

/// \file mesh_potts_graph.h
/// The dual graph of a triangle mesh (one node per face, one edge per pair of
/// faces sharing a mesh edge) with the paper's pairwise weights:
/// \f$ w_{fh} = \mu_3 + \mu_2 \exp(-\angle(n_f, n_h)^2 / (2 (\pi/2)^2)) \f$,
/// i.e. \f$ \mu_3 E_{smooth} + \mu_2 E_{disc} \f$ of a pair with different labels.

#include <sml/mesh.h>
#include <sml/mrf/potts_problem.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace sml {

/// Face pairs of `mesh` that share an edge, one per interior edge in edge
/// index order, as `(face(h), face(opposite(h)))` of the edge's halfedge `h`.
/// Border edges give no pair; several components are fine. (A `Surface_mesh`
/// has no non-manifold edge: a loader splits them.)
/// \pre `mesh` has no removed elements (face `f` is node `f.idx()`).
/// \throws std::invalid_argument when the mesh has removed elements.
std::vector<std::array<std::uint32_t, 2>> mesh_face_adjacency(const Mesh& mesh);

/// Face pairs of a triangle soup that share an edge (same two vertex
/// indices), ordered by the edge's vertex indices. A non-manifold edge with
/// k faces gives all k(k-1)/2 pairs: every face around the edge is a
/// neighbour of every other, whatever the order of the faces around it.
/// Faces with a repeated vertex have no edge between the repeated indices.
std::vector<std::array<std::uint32_t, 2>> mesh_face_adjacency(const Triangle_arrays& triangles);

/// Discontinuity-aware Potts weight of two faces with unit normals `n_f`,
/// `n_h`: \f$ \mu_3 + \mu_2 \exp(-\theta^2 / (2 (\pi/2)^2)) \f$ with
/// \f$\theta\f$ the angle between them. A zero normal (degenerate face)
/// counts as \f$\theta = 0\f$, so the weight is \f$\mu_2 + \mu_3\f$: a face
/// without an orientation gets the strongest smoothing and follows its neighbours.
double potts_pair_weight(const Eigen::Vector3d& n_f, const Eigen::Vector3d& n_h, double mu2, double mu3);

/// `potts_pair_weight` of every pair of `edges` (parallel, order-independent).
/// \param edges face index pairs
/// \param face_normals unit (or zero) normal of every face
/// \param mu2 weight of \f$E_{disc}\f$, \f$\geq 0\f$
/// \param mu3 weight of \f$E_{smooth}\f$, \f$\geq 0\f$
/// \throws std::invalid_argument on a negative weight or a face index out of range.
std::vector<double> potts_edge_weights(const std::vector<std::array<std::uint32_t, 2>>& edges,
                                       const std::vector<Eigen::Vector3d>& face_normals, double mu2, double mu3);

/// The pairwise part of the paper's MRF on `mesh`: `num_nodes` = number of
/// faces, `edges` = `mesh_face_adjacency(mesh)`, `weights` = `potts_edge_weights`.
/// `num_labels` and `unary` are left empty for the caller to fill.
/// \param mesh the mesh (no removed elements)
/// \param face_normals one normal per face, in face index order (`compute_face_normals`)
/// \param mu2 weight of \f$E_{disc}\f$
/// \param mu3 weight of \f$E_{smooth}\f$
Potts_problem mesh_potts_problem(const Mesh& mesh, const std::vector<Eigen::Vector3d>& face_normals, double mu2,
                                 double mu3);

/// Same as above on flat triangle arrays (adjacency of `mesh_face_adjacency(const Triangle_arrays&)`).
Potts_problem mesh_potts_problem(const Triangle_arrays& triangles, const std::vector<Eigen::Vector3d>& face_normals,
                                 double mu2, double mu3);

} // namespace sml

#endif // SML_MRF_MESH_POTTS_GRAPH_H
