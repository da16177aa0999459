// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_INTERNAL_TRIANGLE_SOUP_CHECK_H
#define SML_IO_INTERNAL_TRIANGLE_SOUP_CHECK_H

/// \file triangle_soup_check.h
/// Not public API: exposed for the tests of read_mesh.

#include <array>
#include <cstddef>
#include <vector>

namespace sml {
namespace internal {

/// The answer of `CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh`
/// for a triangle soup: no repeated vertex in a triangle, every directed edge
/// used at most once, and the triangles around every vertex forming a single
/// fan. Indices must be < `num_points` (false otherwise).
bool is_triangle_soup_a_polygon_mesh(const std::vector<std::array<std::size_t, 3>>& triangles,
                                     std::size_t num_points);

} // namespace internal
} // namespace sml

#endif // SML_IO_INTERNAL_TRIANGLE_SOUP_CHECK_H
