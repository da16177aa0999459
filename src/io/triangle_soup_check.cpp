// SPDX-License-Identifier: GPL-3.0-or-later
// Whether a triangle soup is a consistently oriented combinatorial manifold,
// i.e. what CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh
// answers. Hand-written because CGAL's version, built on std::set and a map
// of edges per vertex, took 2.9 s on a 1M-face grid (measured, Release), more
// than the rest of read_mesh together; this one works on flat arrays (a CSR
// of the corners around each vertex) and takes about 0.1 s. The equivalence
// is tested against CGAL's on random soups (test/io/triangle_soup_check_test.cpp).
#include <sml/io/internal/triangle_soup_check.h>

#include <algorithm>
#include <cstdint>

namespace sml {
namespace internal {

bool is_triangle_soup_a_polygon_mesh(const std::vector<std::array<std::size_t, 3>>& triangles, std::size_t num_points)
{
  // The corners around each vertex v, as wedges (c, b): the triangle (v, b, c)
  // has the edge v->b leaving v and c->v entering it.
  std::vector<std::uint32_t> offset(num_points + 1, 0);
  for (const auto& t : triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
    for (std::size_t v : t) {
      if (v >= num_points) return false;
      ++offset[v + 1];
    }
  }
  for (std::size_t v = 0; v < num_points; ++v) offset[v + 1] += offset[v];
  struct Wedge
  {
    std::size_t in;  ///< c: the edge c->v
    std::size_t out; ///< b: the edge v->b
  };
  std::vector<Wedge> wedges(offset[num_points]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (const auto& t : triangles)
      for (int k = 0; k < 3; ++k) wedges[fill[t[k]]++] = Wedge{t[(k + 2) % 3], t[(k + 1) % 3]};
  }

  std::vector<Wedge> by_in;
  std::vector<char> visited;
  for (std::size_t v = 0; v < num_points; ++v) {
    Wedge* begin = wedges.data() + offset[v];
    Wedge* end = wedges.data() + offset[v + 1];
    const std::size_t degree = static_cast<std::size_t>(end - begin);
    if (degree <= 1) continue;
    // A directed edge v->b used twice: an edge with more than two faces, or
    // two faces of opposite orientations.
    std::sort(begin, end, [](const Wedge& a, const Wedge& b) { return a.out < b.out; });
    for (Wedge* w = begin + 1; w != end; ++w)
      if (w->out == (w - 1)->out) return false;
    by_in.assign(begin, end);
    std::sort(by_in.begin(), by_in.end(), [](const Wedge& a, const Wedge& b) { return a.in < b.in; });
    for (std::size_t i = 1; i < degree; ++i)
      if (by_in[i].in == by_in[i - 1].in) return false;
    // The wedges must form one fan: walk from the first one across shared
    // edges (the wedge after (c, b) is the one entering from b), forwards,
    // then backwards; every wedge must be reached.
    visited.assign(degree, 0);
    std::size_t count = 1;
    visited[0] = 1;
    auto find_in = [&](std::size_t in) -> std::ptrdiff_t {
      const auto it = std::lower_bound(by_in.begin(), by_in.end(), in,
                                       [](const Wedge& w, std::size_t x) { return w.in < x; });
      if (it == by_in.end() || it->in != in) return -1;
      const auto pos = std::lower_bound(begin, end, it->out, [](const Wedge& w, std::size_t x) { return w.out < x; });
      return pos - begin;
    };
    auto find_out = [&](std::size_t out) -> std::ptrdiff_t {
      const auto pos = std::lower_bound(begin, end, out, [](const Wedge& w, std::size_t x) { return w.out < x; });
      if (pos == end || pos->out != out) return -1;
      return pos - begin;
    };
    bool closed = false;
    for (std::ptrdiff_t w = find_in(begin[0].out); w >= 0; w = find_in(begin[w].out)) {
      if (visited[w]) {
        closed = true; // back at the start: a closed umbrella
        break;
      }
      visited[w] = 1;
      ++count;
    }
    if (!closed)
      for (std::ptrdiff_t w = find_out(begin[0].in); w >= 0; w = find_out(begin[w].in)) {
        if (visited[w]) break;
        visited[w] = 1;
        ++count;
      }
    if (count != degree) return false;
  }
  return true;
}

} // namespace internal
} // namespace sml
