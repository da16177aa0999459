// SPDX-License-Identifier: GPL-3.0-or-later
#include "visibility/backends.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sml {
namespace internal {

namespace {

// Projected area in px^2 of a face whose vertices are in camera space. When a
// vertex is outside the frustum (its projection is meaningless or undefined),
// uses the differential form at the centroid c: dA * |n . c| / z^3 * fx * fy.
double projected_area(const Camera& camera, const View_frustum& frustum, const Eigen::Vector3d (&v)[3],
                      const Eigen::Vector3d& centroid)
{
  Eigen::Vector2d p[3];
  bool all_inside = true;
  for (int i = 0; i < 3 && all_inside; ++i)
    all_inside = frustum.outcode(v[i]) == 0 && camera.project(v[i], p[i]);
  if (all_inside) {
    const Eigen::Vector2d a = p[1] - p[0], b = p[2] - p[0];
    return 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  const Eigen::Vector3d n = (v[1] - v[0]).cross(v[2] - v[0]); // |n| = 2 dA
  const double z = centroid.z();
  return 0.5 * std::abs(n.dot(centroid)) / (z * z * z) * camera.fx() * camera.fy();
}

} // namespace

void record_subpixel_faces(const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
                           const View_frustum& frustum, const Visibility_options& options,
                           const std::vector<std::uint8_t>& culled, Face_id_buffer& buffer,
                           const std::vector<std::uint32_t>* candidates)
{
  const std::size_t num_faces = tris.num_faces();
  // Faces that own a pixel, as a bitset: one pass over the buffer instead of
  // a per-face search.
  std::vector<std::uint64_t> seen((num_faces + 63) / 64, 0);
  for (const std::int32_t f : buffer.face)
    if (f >= 0) seen[std::size_t(f) >> 6] |= std::uint64_t(1) << (f & 63);

  const Eigen::Vector3d eye = pose.center();
  const double tolerance = 1.0 + options.subpixel_depth_tolerance;
  const int width = buffer.width, height = buffer.height;

  // Fixed chunks of the candidates (every face, or the ascending list given),
  // concatenated in order: the list is in face order whatever the number of
  // threads.
  const std::size_t num_candidates = candidates != nullptr ? candidates->size() : num_faces;
  constexpr std::size_t chunk = 1 << 14;
  const std::size_t num_chunks = (num_candidates + chunk - 1) / chunk;
  std::vector<std::vector<Subpixel_face>> found(num_chunks);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_chunks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::size_t end = std::min(num_candidates, (k + 1) * chunk);
      for (std::size_t n = k * chunk; n < end; ++n) {
        const std::size_t f = candidates != nullptr ? (*candidates)[n] : n;
        if (seen[f >> 6] >> (f & 63) & 1) continue;
        if (!culled.empty() && culled[f]) continue;
        if (options.cull_back_faces && is_back_face(tris, f, eye)) continue;
        const auto& t = tris.triangles[f];
        // Most faces tested are hidden: transform the centroid alone first.
        const Eigen::Vector3d c =
          pose.to_camera((tris.points[t[0]] + tris.points[t[1]] + tris.points[t[2]]) / 3.0);
        if (frustum.outcode(c) != 0) continue;
        Eigen::Vector2d px;
        if (!camera.project(c, px)) continue;
        const double fx = std::floor(px.x()), fy = std::floor(px.y());
        if (!(fx >= 0 && fx < width && fy >= 0 && fy < height)) continue;
        const int x = int(fx), y = int(fy);
        const std::size_t i = std::size_t(y) * width + x;
        if (buffer.face[i] >= 0 && !(c.z() <= double(buffer.depth[i]) * tolerance)) continue;
        const Eigen::Vector3d v[3] = {pose.to_camera(tris.points[t[0]]), pose.to_camera(tris.points[t[1]]),
                                      pose.to_camera(tris.points[t[2]])};
        found[k].push_back(Subpixel_face{std::uint32_t(f), x, y, float(projected_area(camera, frustum, v, c))});
      }
    }
  });
  std::size_t total = 0;
  for (const auto& v : found) total += v.size();
  buffer.subpixel_faces.reserve(buffer.subpixel_faces.size() + total);
  for (const auto& v : found) buffer.subpixel_faces.insert(buffer.subpixel_faces.end(), v.begin(), v.end());
}

Face_id_buffer make_background_buffer(const Camera& camera)
{
  Face_id_buffer b;
  b.width = std::max(0, camera.width);
  b.height = std::max(0, camera.height);
  const std::size_t n = std::size_t(b.width) * b.height;
  b.face.assign(n, -1);
  b.depth.assign(n, std::numeric_limits<float>::infinity());
  return b;
}

} // namespace internal
} // namespace sml
