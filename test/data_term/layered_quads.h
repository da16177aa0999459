// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_DATA_TERM_LAYERED_QUADS_H
#define SML_TEST_DATA_TERM_LAYERED_QUADS_H

// A hand-built scene for the data-term tests: one 16x16 pinhole camera
// (f = 8, c = (8, 8), identity pose), so a point (X, Y, z) projects to the
// pixel position (8 + 8 X / z, 8 + 8 Y / z), and seven faces:
//   faces 0, 1  quad A, z = 2, pixels u in [4, 8),  v in [4, 12)  visible
//   faces 2, 3  quad B, z = 4, pixels u in [5, 7),  v in [5, 11)  entirely behind A
//   faces 4, 5  quad C, z = 4, pixels u in [12, 16), v in [4, 12) visible
//   face  6     shares C's right edge, pixels u in [16, 20): outside the image
// Each quad is split along the diagonal from its corner (u0, v0) to the
// opposite one; the diagonals of the visible quads A and C (slope 2) pass
// through no pixel centre, so which face covers a pixel is decided here,
// independently of the rasterizer.
// The likelihoods are dyadic rationals (k / 1024), so every sum of a face's
// pixels is exact in float and double and can be compared with ==.

#include <sml/scene.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace sml_test {

constexpr int quads_image_size = 16;
constexpr int quads_num_classes = 3;

/// The scene's mesh, faces in the order of the header comment.
inline sml::Mesh layered_quads_mesh()
{
  using P = sml::Point_3;
  sml::Mesh mesh;
  auto quad = [&mesh](double x0, double x1, double y0, double y1, double z) {
    const auto a = mesh.add_vertex(P(x0, y0, z)), b = mesh.add_vertex(P(x1, y0, z));
    const auto c = mesh.add_vertex(P(x1, y1, z)), d = mesh.add_vertex(P(x0, y1, z));
    mesh.add_face(a, b, c);
    mesh.add_face(a, c, d);
    return std::array<sml::vertex_descriptor, 2>{{b, c}};
  };
  quad(-1, 0, -1, 1, 2);           // A
  quad(-1.5, -0.5, -1.5, 1.5, 4);  // B
  const auto right = quad(2, 4, -2, 2, 4);  // C
  mesh.add_face(right[0], mesh.add_vertex(P(6, 0, 4)), right[1]);
  return mesh;
}

/// The face adjacency of layered_quads_mesh(), by hand.
inline std::vector<std::array<std::uint32_t, 2>> layered_quads_adjacency()
{
  return {{{0, 1}}, {{2, 3}}, {{4, 5}}, {{4, 6}}};
}

/// The single view, at the camera's full resolution.
inline sml::View layered_quads_view(const std::filesystem::path& likelihood_path)
{
  sml::View view;
  view.image_id = 1;
  view.name = "view0.jpg";
  view.stem = "view0";
  view.camera.id = 1;
  view.camera.model = sml::Camera_model::pinhole;
  view.camera.width = quads_image_size;
  view.camera.height = quads_image_size;
  view.camera.params = {8, 8, 8, 8};
  view.likelihood_path = likelihood_path;
  return view;
}

/// The class whose score a pixel column favours: 0 left of u = 14, 1 from it.
inline int favoured_class(int u) { return u < 14 ? 0 : 1; }

/// Likelihood of class c at full-resolution pixel (u, v): a ramp that makes
/// every pixel different, plus 0.5 for the favoured class.
inline float quads_likelihood(int u, int v, int c)
{
  return float(1 + u + 16 * v) / 1024.f + (c == favoured_class(u) ? 0.5f : 0.f);
}

/// The full-resolution likelihood image, (H, W, C) row-major.
inline std::vector<float> quads_likelihood_image()
{
  std::vector<float> data;
  for (int v = 0; v < quads_image_size; ++v)
    for (int u = 0; u < quads_image_size; ++u)
      for (int c = 0; c < quads_num_classes; ++c) data.push_back(quads_likelihood(u, v, c));
  return data;
}

/// Which face's projection contains the centre of pixel (u, v) at `scale`
/// times the camera's resolution (1 or 0.5), occlusion resolved by depth;
/// -1 for none. Computed from the quads' pixel rectangles and diagonals.
inline int quads_face_at(int u, int v, double scale)
{
  const double x = (u + 0.5) / scale, y = (v + 0.5) / scale;  // full-resolution position
  struct Quad { double u0, v0; int first_face; };
  // In increasing depth order: the first quad containing the point wins.
  const Quad quads[] = {{4, 4, 0}, {5, 5, 2}, {12, 4, 4}};
  const double widths[] = {4, 2, 4}, heights[] = {8, 6, 8};
  for (int q = 0; q < 3; ++q) {
    const Quad& Q = quads[q];
    if (x < Q.u0 || x >= Q.u0 + widths[q] || y < Q.v0 || y >= Q.v0 + heights[q]) continue;
    // The diagonal from (u0, v0) to the opposite corner; below it (smaller
    // v) is the first triangle (a, b, c).
    const double on_diagonal = Q.v0 + (x - Q.u0) * heights[q] / widths[q];
    return y < on_diagonal ? Q.first_face : Q.first_face + 1;
  }
  return -1;
}

} // namespace sml_test

#endif // SML_TEST_DATA_TERM_LAYERED_QUADS_H
