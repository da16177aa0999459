// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_BACKENDS_H
#define SML_VISIBILITY_BACKENDS_H

/// \file backends.h
/// The two ways of filling a Face_id_buffer, and the sub-pixel pass they share.

#include <sml/visibility.h>

#include "visibility/face_blocks.h"
#include "visibility/view_frustum.h"

#include <CGAL/AABB_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <boost/property_map/property_map.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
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

/// A vertex as the rasterizer projected it for a view.
struct Projected_vertex
{
  std::int32_t x, y; // fixed point, valid if code == 0
  double inv_z;
  std::uint8_t code;
};

/// The rasterizer's working memory for a view, sized by the mesh (24 bytes
/// per vertex and 4 more with blocks, 1 per face, 12 per face looked at). Visibility_context keeps
/// these from view to view: allocated afresh, the projected vertices alone
/// (tens of MB from a few million faces on) cost every view their page
/// faults and zeroing, which took more time than rasterizing.
struct Raster_scratch
{
  std::vector<Projected_vertex> vertices;
  std::vector<std::uint32_t> live;                 ///< the faces looked at, ascending
  bool live_is_every_face = false;                 ///< `live` lists every face (kept, not rewritten, between views)
  std::vector<std::int32_t> row_begin, row_last;  ///< rows each face of `live` may cover
  std::vector<std::uint8_t> culled;               ///< per face: cannot be visible
  /// With blocks: per vertex, the number of the view that last projected it
  /// (4 bytes per vertex), so that a vertex of several live faces is
  /// projected once, by one task.
  std::unique_ptr<std::atomic<std::uint32_t>[]> stamps;
  std::size_t stamps_size = 0;
  std::uint32_t stamp = 0;
};

/// Fills `buffer` by rasterizing `tris` (z-buffer, top-left fill rule).
/// With `blocks` (the blocks of `tris`), faces of blocks wholly outside the
/// frustum are culled without being looked at one by one: the same buffer,
/// at a cost that follows what the view may see. Leaves in `scratch.culled`
/// the faces that cannot be visible and in `scratch.live` the faces looked at
/// (every face without `blocks`), ascending.
void rasterize(const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
               const View_frustum& frustum, const Visibility_options& options, const Face_blocks* blocks,
               Face_id_buffer& buffer, Raster_scratch& scratch);

/// Fills `buffer` by casting the ray through every pixel centre into `tree`.
void ray_cast(const Aabb_tree& tree, const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
              const Visibility_options& options, Face_id_buffer& buffer);

/// Appends to `buffer.subpixel_faces`, in face order, every face that owns no
/// pixel of `buffer` but whose centroid projects into the image and is not
/// hidden (depth within the relative tolerance of the buffer's, or background).
/// `culled`, if not empty, flags faces known to be invisible (skipped);
/// `candidates`, if given, lists in ascending order the only faces that may be
/// (rasterize's `live`), so that faces of culled blocks are not looked at.
void record_subpixel_faces(const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
                           const View_frustum& frustum, const Visibility_options& options,
                           const std::vector<std::uint8_t>& culled, Face_id_buffer& buffer,
                           const std::vector<std::uint32_t>* candidates = nullptr);

} // namespace internal
} // namespace sml

#endif // SML_VISIBILITY_BACKENDS_H
