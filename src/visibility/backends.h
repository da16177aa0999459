// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_BACKENDS_H
#define SML_VISIBILITY_BACKENDS_H

/// \file backends.h
/// The two ways of filling a Face_id_buffer, and the sub-pixel pass they share.

#include <sml/visibility.h>

#include "visibility/view_frustum.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <cstdint>
#include <vector>

namespace sml {
namespace internal {

using Aabb_primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Aabb_tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Aabb_primitive>>;

/// An empty buffer of the camera's size: background everywhere.
Face_id_buffer make_background_buffer(const Camera& camera);

/// Whether face `f` turns its back to the camera centre `eye` (edge-on counts
/// as back: it covers no area).
inline bool is_back_face(const Triangle_arrays& tris, std::size_t f, const Eigen::Vector3d& eye)
{
  const auto& t = tris.triangles[f];
  const Eigen::Vector3d& p0 = tris.points[t[0]];
  const Eigen::Vector3d n = (tris.points[t[1]] - p0).cross(tris.points[t[2]] - p0);
  return n.dot(p0 - eye) >= 0.0;
}

/// Fills `buffer` by rasterizing `tris` (z-buffer, top-left fill rule).
void rasterize(const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
               const View_frustum& frustum, const Visibility_options& options,
               Face_id_buffer& buffer, std::vector<std::uint8_t>& culled);

/// Fills `buffer` by casting the ray through every pixel centre into `tree`.
void ray_cast(const Aabb_tree& tree, const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
              const Visibility_options& options, Face_id_buffer& buffer);

/// Appends to `buffer.subpixel_faces`, in face order, every face that owns no
/// pixel of `buffer` but whose centroid projects into the image and is not
/// hidden (depth within the relative tolerance of the buffer's, or background).
/// `culled`, if not empty, flags faces known to be invisible (skipped).
void record_subpixel_faces(const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
                           const View_frustum& frustum, const Visibility_options& options,
                           const std::vector<std::uint8_t>& culled, Face_id_buffer& buffer);

} // namespace internal
} // namespace sml

#endif // SML_VISIBILITY_BACKENDS_H
