// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_FIXED_LABELS_H
#define SML_IO_FIXED_LABELS_H

/// \file fixed_labels.h
/// Corrections by hand (`sml label --fixed-labels FILE`, doc/scene_format.md
/// "Fixed labels"): faces whose class the user states, which the labeling
/// keeps and propagates (hard unaries, internal/run_labeling.h).

#include <sml/scene.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sml {

/// The mesh a fixed-labels file must fit, for the checks and the messages.
struct Fixed_labels_mesh
{
  /// Faces of the mesh (labels.txt's lines: the file's triangles after the fan triangulation).
  std::size_t num_faces = 0;
  /// Vertices of the mesh file (Mesh_read_report::num_points); 0: not checked.
  std::size_t num_vertices = 0;
  /// What the messages call the mesh (its path); empty: "the mesh".
  std::string name;
};

/// Reads a fixed-labels file: one entry per face, -1 where the face is free,
/// else the class index it keeps.
///
/// Two forms, told apart by the extension:
/// - `.ply`: a labeled PLY as sml writes it (labeled.ply): the face property
///   `label`, a class index fixes the face, -1 leaves it free. Its face count
///   (and its vertex count, when `mesh.num_vertices` is given) must be the
///   mesh's, and the classes its `comment label <i> <name>` header lines name
///   must be `classes`' (same index, same name).
/// - anything else: text, one `FACE CLASS` pair per line, FACE a face index
///   (mesh order, 0-based), CLASS a class name of `classes` or a class index;
///   `#` starts a comment; a face given twice must have the same class.
///
/// \throws Input_error naming the file, the line (text) or the face (PLY) and
/// what was expected: a line that is not `FACE CLASS`, an unknown class, a face
/// index out of range, a face given twice with two classes, a PLY of another
/// mesh (its face or vertex count, or its classes, are not this mesh's).
std::vector<int> read_fixed_labels(const std::filesystem::path& path, const Fixed_labels_mesh& mesh,
                                   const std::vector<Class_info>& classes);

/// Faces that `fixed` (one per face, -1 = free) fixes.
std::size_t count_fixed_faces(const std::vector<int>& fixed);

} // namespace sml

#endif // SML_IO_FIXED_LABELS_H
