// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_INTERNAL_PLY_READER_H
#define SML_IO_INTERNAL_PLY_READER_H

/// \file ply_reader.h
/// Not public API: read_mesh's PLY reader, exposed for its tests.
///
// PLY, read here rather than by CGAL:
// - binary: CGAL 5.5's reader takes every value through an istream and a
//   virtual call per property, and gives every face a vector of its own:
//   0.28-0.38 s of the 0.6 s that loading the 1M-face street takes (49 MB,
//   doc/scale_out.md, "Evening"), against 0.06-0.09 s here (the file mapped,
//   the polygons in one array);
// - ASCII: CGAL sizes a list by the count the file gives, whatever the file
//   holds (a 200-byte file asked for gigabytes: fuzz_mesh, seed 7); here a
//   count is bounded by what the rest of the file can hold.
//
// The file is read as CGAL 5.5 reads it (CGAL/IO/PLY.h, read_PLY), with the
// same points and polygons (test/io/ply_reader_test.cpp):
// - points from every element named "vertex" or "vertices", its x, y, z
//   (float or double: check_ply_header refuses other types);
// - polygons from every element named "face" or "faces", from its list
//   "vertex_indices", else "vertex_index", of int32 or uint32 values, each
//   index converted as CGAL converts it (std::size_t of the value: a negative
//   int32 becomes a huge index, refused downstream as out of range);
// - every other element and property is read past.
// What CGAL does not read (a face element without such a list, list indices
// of another type, a list count of a floating type) is left to CGAL: the
// function returns false having read nothing.

#include <sml/mesh.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sml {
namespace internal {

/// Polygons one after another, without a vector each: polygon i is
/// indices[begin[i] .. begin[i + 1]).
struct Polygon_list
{
  std::vector<std::size_t> indices;
  std::vector<std::size_t> begin{0};

  std::size_t size() const { return begin.size() - 1; }
  bool empty() const { return size() == 0; }
  std::size_t size_of(std::size_t i) const { return begin[i + 1] - begin[i]; }
  const std::size_t* operator[](std::size_t i) const { return indices.data() + begin[i]; }
  /// Appends the polygons of `polygons` (as CGAL's readers give them).
  void append(const std::vector<std::vector<std::size_t>>& polygons)
  {
    for (const std::vector<std::size_t>& polygon : polygons) {
      indices.insert(indices.end(), polygon.begin(), polygon.end());
      begin.push_back(indices.size());
    }
  }
};

/// Whether `type` is one of PLY's scalar types (char .. double, int8 .. float64),
/// the one list that check_ply_header and read_ply both use.
bool is_ply_scalar_type(const std::string& type);

/// Reads the points and polygons of a PLY file (ASCII, binary little- or
/// big-endian) whose header check_ply_header has accepted. Returns false,
/// with `points` and `polygons` untouched, for a layout that CGAL's reader
/// would read otherwise (above): the caller then reads it with CGAL.
/// \throws Input_error naming the file when the body is shorter than its
///         header says, or (ASCII) holds something else than numbers of the
///         properties' types ("malformed or truncated", the element and the item)
bool read_ply(const std::filesystem::path& path, std::vector<Point_3>& points, Polygon_list& polygons);

} // namespace internal
} // namespace sml

#endif // SML_IO_INTERNAL_PLY_READER_H
