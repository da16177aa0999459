// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_VERTEX_LABELS_H
#define SML_IO_VERTEX_LABELS_H

/// \file vertex_labels.h
/// Per-vertex labels from per-face labels (`sml label --vertex-labels`), and
/// the plain vertex-coloured PLY that mesh viewers open without a dialog
/// (`sml label --plain-ply`, labeled_colors.ply).

#include <sml/mesh.h>
#include <sml/scene.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace sml {

/// The label of every vertex: the area-weighted majority of the classes of
/// its incident faces, the class with the largest summed face weight, the
/// smallest class on a tie (equal sums, as when every incident face has zero
/// weight). Faces labeled -1 (void, unseen) are ignored unless every
/// incident face is void; a vertex whose faces are all void, or that no face
/// uses, gets -1. The sums run over the faces in face order: deterministic.
/// \param num_vertices vertices 0 .. num_vertices-1
/// \param triangles three vertex indices per face
/// \param face_weights one weight >= 0 per face (its area)
/// \param face_labels one label per face, -1 or a class index >= 0
/// \throws std::invalid_argument for sizes that differ, a vertex index out of range, a label < -1
std::vector<int> vertex_labels_from_faces(std::size_t num_vertices,
                                          const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                          const std::vector<double>& face_weights,
                                          const std::vector<int>& face_labels);

/// vertex_labels_from_faces over flat arrays, weighted by the faces' areas
/// (vertex i of the result is `triangles.points[i]`).
std::vector<int> vertex_labels(const Triangle_arrays& triangles, const std::vector<int>& face_labels);

/// The vertex labels of `mesh` in the order of the vertices its file had, the
/// order labeled.ply, labeled.obj and labeled_colors.ply write them: for a mesh
/// that read_mesh repaired (Mesh_read_report), a file vertex that the repair
/// split takes the majority over the faces of all its copies. Weighted by the
/// faces' areas.
std::vector<int> input_vertex_labels(const Mesh& mesh, const std::vector<int>& face_labels);

/// Writes `labeled_colors.ply` atomically: binary little-endian PLY with only
/// `element vertex` (`double x y z`, the file's coordinates: origin added
/// back; `uchar red green blue`, the colour of the vertex's class, grey 128
/// for -1) and `element face` (`list uchar int vertex_indices`), the file's
/// vertices and faces in its order (as write_labeled_ply). Nothing else, so
/// that MeshLab and CloudCompare open it with the classes as vertex colours
/// (CloudCompare's PLY reader ignores per-face colours and asks about any
/// property it does not know).
/// \param vertex_labels input_vertex_labels(mesh, ...): one per written vertex
/// \throws std::invalid_argument for labels of another size or out of range; Output_error
void write_plain_color_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                           const std::vector<int>& vertex_labels, const std::vector<Class_info>& classes);

} // namespace sml

#endif // SML_IO_VERTEX_LABELS_H
