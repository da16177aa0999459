// SPDX-License-Identifier: GPL-3.0-or-later
// The fast manifold check of read_mesh agrees with CGAL's is_polygon_soup_a_polygon_mesh.
#include <sml/io/internal/triangle_soup_check.h>

#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <gtest/gtest.h>

#include <random>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_triangle_soup_check_test {

using sml::internal::is_triangle_soup_a_polygon_mesh;
using Soup = std::vector<std::array<std::size_t, 3>>;

namespace {

bool cgal_answer(const Soup& soup) { return CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(soup); }

// A closed octahedron: 6 points, 8 consistently oriented faces.
Soup octahedron()
{
  return {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}

} // namespace

TEST(TriangleSoupCheck, HandPickedCases)
{
  EXPECT_TRUE(is_triangle_soup_a_polygon_mesh(octahedron(), 6));
  EXPECT_TRUE(is_triangle_soup_a_polygon_mesh({{0, 1, 2}, {2, 1, 3}}, 4));
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh({{0, 1, 2}, {1, 2, 3}}, 4));            // inconsistent
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}, 5)); // edge with 3 faces
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh({{0, 1, 2}, {0, 3, 4}}, 5));            // bow tie at 0
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh({{0, 1, 1}}, 2));                       // repeated index
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh({{0, 1, 5}}, 3));                       // out of range
  // Two closed umbrellas sharing a vertex (two octahedra glued at a vertex).
  Soup two = octahedron();
  for (auto t : octahedron()) {
    for (auto& v : t) v = v == 4 ? 4 : v + 6;
    two.push_back(t);
  }
  EXPECT_FALSE(is_triangle_soup_a_polygon_mesh(two, 12));
  EXPECT_EQ(cgal_answer(two), false);
}

TEST(TriangleSoupCheck, AgreesWithCgalOnRandomSoups)
{
  std::mt19937 rng(12345);
  int manifold = 0, not_manifold = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // Perturbations of a grid strip: drop, flip or rewire a few triangles.
    const std::size_t w = 2 + rng() % 5, h = 2 + rng() % 4, n = w * h;
    Soup soup;
    for (std::size_t y = 0; y + 1 < h; ++y)
      for (std::size_t x = 0; x + 1 < w; ++x) {
        const std::size_t a = y * w + x, b = a + 1, c = a + w + 1, d = a + w;
        soup.push_back({a, b, c});
        soup.push_back({a, c, d});
      }
    const int edits = static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !soup.empty(); ++e) {
      auto& t = soup[rng() % soup.size()];
      switch (rng() % 4) {
      case 0: std::swap(t[0], t[1]); break;                                       // flip
      case 1: soup.erase(soup.begin() + static_cast<long>(rng() % soup.size())); break; // hole
      case 2: soup.push_back(soup[rng() % soup.size()]); break;                   // duplicate
      case 3: {
        std::array<std::size_t, 3> u{{rng() % n, rng() % n, rng() % n}};
        if (u[0] != u[1] && u[1] != u[2] && u[0] != u[2]) soup.push_back(u);       // random extra face
        break;
      }
      }
    }
    const bool expected = cgal_answer(soup);
    ASSERT_EQ(is_triangle_soup_a_polygon_mesh(soup, n), expected) << "trial " << trial;
    (expected ? manifold : not_manifold)++;
  }
  // Both answers must have been exercised.
  EXPECT_GT(manifold, 300);
  EXPECT_GT(not_manifold, 300);
}

} // namespace sml_triangle_soup_check_test
