// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_OFF_TEXT_READER_H
#define SML_IO_OFF_TEXT_READER_H

// Text OFF, read here rather than by CGAL: CGAL 5.5's OFF scanner has
// undefined behaviour on malformed input, found by test/fuzz/fuzz_mesh: it
// casts a face's vertex count and its indices from double to size_t (1e116,
// -1), allocates for header counts no file could hold (12 GB), and indexes a
// vertex line's numbers unchecked for the ST/C/N variants (also when the
// keyword is 4OFF, and in binary OFF). Binary OFF and the 4D / n-dimensional
// variants are refused: they are rare, and CGAL's reader of them is not safe.

#include <sml/mesh.h>

#include <cstddef>
#include <filesystem>
#include <vector>

namespace sml {
namespace internal {

/// Reads a text OFF ([ST][C][N]OFF): the header keyword and the vertex, face
/// and edge counts (after '#' comments and blank lines), then one vertex per
/// data line (its first three numbers; colours, normals, texture coordinates
/// after them are ignored), then one face per data line: a count N and N vertex
/// indices (a colour after them is ignored). Data lines after the faces are ignored.
/// \throws Input_error naming the file, the line and the field for anything
///         else, and for binary OFF and the 4OFF / nOFF variants
void read_text_off(const std::filesystem::path& path, std::vector<Point_3>& points,
                   std::vector<std::vector<std::size_t>>& polygons);

} // namespace internal
} // namespace sml

#endif // SML_IO_OFF_TEXT_READER_H
