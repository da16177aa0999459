// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_MESH_SOUP_H
#define SML_IO_MESH_SOUP_H

// The two halves of read_mesh, so that read_scene can recentre the points
// between reading and building the Surface_mesh.

#include <sml/io/scene_io.h>
#include <sml/mesh.h>

#include <array>
#include <filesystem>
#include <vector>

namespace sml {
namespace internal {

struct Triangle_soup
{
  std::vector<Point_3> points;
  std::vector<std::array<std::size_t, 3>> triangles; ///< fan triangulation of the file's polygons, in order
  /// The points appended after the file's (copies for repeated-index faces):
  /// point `points.size() - added_from.size() + k` copies file point `added_from[k]`.
  std::vector<std::size_t> added_from;
};

/// Reads the file and triangulates its polygons; checks coordinates and indices.
/// \throws Input_error
void read_triangle_soup(const std::filesystem::path& path, Triangle_soup& soup, Mesh_read_report& report);

/// Builds the Surface_mesh (repairing the soup in place when it is not a
/// valid polygon mesh); face i is soup.triangles[i]. A repaired mesh gets the
/// property maps of input_mesh_order.h (the file's vertices and face orders).
/// \param strict throw Input_error instead of repairing (after counting what the repair would do)
Mesh triangle_soup_to_mesh(const std::filesystem::path& path, Triangle_soup& soup, Mesh_read_report& report,
                           bool strict = false);

} // namespace internal
} // namespace sml

#endif // SML_IO_MESH_SOUP_H
