// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_POINT_LABEL_TRANSFER_H
#define SML_IO_POINT_LABEL_TRANSFER_H

/// \file point_label_transfer.h
/// Face labels carried to a point cloud: each point takes the label of the
/// facet nearest to it (`sml transfer`).

#include <sml/mesh.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace sml {

/// The mean length of the mesh's edges (0 for a mesh without edges).
double mean_edge_length(const Mesh& mesh);

/// The default `max_distance` of transfer_face_labels_to_points(): this many
/// mean edge lengths. A point of a cloud reconstructed with the mesh (COLMAP's
/// sparse points, a dense cloud) lies within the reconstruction's noise of the
/// surface, which is of the order of the mesh's resolution; two edge lengths
/// keep those and leave unclassified the points the mesh does not model (sky,
/// outliers, objects the meshing removed), which a larger bound would give the
/// class of whatever facet happens to be nearest.
constexpr double default_transfer_edge_lengths = 2.0;

/// The labels of the points.
struct Point_labels
{
  /// Per point: the label of its nearest facet, or -1 when that facet is
  /// farther than the bound (or unlabeled, or the mesh has no face).
  std::vector<int> labels;
  /// Per point: the index of its nearest facet (-1 for a mesh without faces),
  /// and the distance to it, whatever the bound.
  std::vector<int> faces;
  std::vector<double> distances;
  std::size_t within_distance = 0;  ///< points whose nearest facet is within the bound
  double build_seconds = 0;          ///< wall time of building the tree and its KD-tree
  double query_seconds = 0;          ///< wall time of the closest-point queries
};

/// For every point, the nearest facet of `mesh` (a CGAL AABB tree of the
/// faces with its closest-point query, accelerated by its internal KD-tree;
/// points in parallel with TBB, each query independent, so the result does not
/// depend on the thread count; on a tie, as at a shared edge, the facet the
/// tree's fixed traversal meets first), and its label if it is within
/// `max_distance` (inclusive).
/// \param points in the mesh's coordinates (a recentred scene's: the file's minus Scene::origin)
/// \param face_labels one label per face, -1 = unlabeled
/// \throws std::invalid_argument when face_labels has not one entry per face
Point_labels transfer_face_labels_to_points(const Mesh& mesh, const std::vector<int>& face_labels,
                                            const std::vector<Eigen::Vector3d>& points, double max_distance);

} // namespace sml

#endif // SML_IO_POINT_LABEL_TRANSFER_H
