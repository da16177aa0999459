// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_BACKENDS_H
#define SML_VISIBILITY_BACKENDS_H

/// \file backends.h
/// The two ways of filling a Face_id_buffer, and the sub-pixel pass they share.

#include <sml/visibility.h>

#include "visibility/view_frustum.h"

#include <CGAL/AABB_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <boost/property_map/property_map.hpp>

#include <cstdint>
#include <vector>

namespace sml {
namespace internal {

/// The triangle of a face index, read from the flat arrays (the AABB tree
/// stores face indices only; the arrays are shared by every primitive).
struct Triangle_of_face_map
{
  using key_type = std::uint32_t;
  using value_type = Kernel::Triangle_3;
  using reference = value_type;
  using category = boost::readable_property_map_tag;
  const Triangle_arrays* triangles = nullptr;

  friend value_type get(const Triangle_of_face_map& m, key_type f)
  {
    const auto& t = m.triangles->triangles[f];
    const auto point = [&](int k) {
      const Eigen::Vector3d& p = m.triangles->points[t[k]];
      return Point_3(p.x(), p.y(), p.z());
    };
    return value_type(point(0), point(1), point(2));
  }
};

/// The reference point of a face for the tree's splits: its first vertex (as
/// CGAL's face-graph primitive takes the target of the face's halfedge, which
/// is the first vertex of make_triangle_arrays).
struct First_vertex_of_face_map
{
  using key_type = std::uint32_t;
  using value_type = Point_3;
  using reference = value_type;
  using category = boost::readable_property_map_tag;
  const Triangle_arrays* triangles = nullptr;

  friend value_type get(const First_vertex_of_face_map& m, key_type f)
  {
    const Eigen::Vector3d& p = m.triangles->points[m.triangles->triangles[f][0]];
    return value_type(p.x(), p.y(), p.z());
  }
};

/// A primitive per face index over flat triangle arrays: no Surface_mesh needed.
using Aabb_primitive =
  CGAL::AABB_primitive<std::uint32_t, Triangle_of_face_map, First_vertex_of_face_map, CGAL::Tag_true, CGAL::Tag_false>;
using Aabb_tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Aabb_primitive>>;

/// The tree over every face of `triangles` (which must outlive it).
void build_aabb_tree(const Triangle_arrays& triangles, Aabb_tree& tree);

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
