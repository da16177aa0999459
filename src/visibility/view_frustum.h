// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_VIEW_FRUSTUM_H
#define SML_VISIBILITY_VIEW_FRUSTUM_H

/// \file view_frustum.h
/// The clipping volume of a view in camera space, shared by the backends.

#include <sml/camera.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

namespace sml {
namespace internal {

/// Outcode bits: which clipping plane a camera-space point is outside of.
enum Frustum_plane : std::uint8_t {
  outside_near = 1, outside_left = 2, outside_right = 4, outside_top = 8, outside_bottom = 16
};

/// The view frustum as a box in normalized coordinates (x/z, y/z) plus a near
/// plane. The box bounds the *undistorted* image (its border sampled and
/// undistorted), grown by a margin of a few pixels, so that everything
/// outside it projects outside the image, and edges created by clipping
/// against its sides never pass through a pixel centre. It also keeps lens
/// distortion, a polynomial that folds back far from the image, away from
/// points it is not calibrated for. For fisheye and FOV cameras whose image
/// reaches 90 degrees from the axis the sides are at infinity and only the
/// near plane bounds the frustum (see make_view_frustum).
struct View_frustum
{
  double near_z = 0.0;
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;

  /// Signed distance-like value of `c` to plane `plane` (>= 0 inside).
  double plane_value(std::uint8_t plane, const Eigen::Vector3d& c) const
  {
    switch (plane) {
    case outside_near: return c.z() - near_z;
    case outside_left: return c.x() - x_min * c.z();
    case outside_right: return x_max * c.z() - c.x();
    case outside_top: return c.y() - y_min * c.z();
    default: return y_max * c.z() - c.y();
    }
  }

  std::uint8_t outcode(const Eigen::Vector3d& c) const
  {
    std::uint8_t code = 0;
    if (!(c.z() >= near_z)) code |= outside_near;
    if (c.x() < x_min * c.z()) code |= outside_left;
    if (c.x() > x_max * c.z()) code |= outside_right;
    if (c.y() < y_min * c.z()) code |= outside_top;
    if (c.y() > y_max * c.z()) code |= outside_bottom;
    return code;
  }
};

/// The frustum of `camera` with near plane `near_z` (> 0) and a margin of
/// `margin_pixels` around the image.
View_frustum make_view_frustum(const Camera& camera, double near_z, double margin_pixels = 2.0);

/// Whether every point of `box` is outside one plane of `frustum` for the
/// view `pose`, with room to spare for the rounding of camera coordinates:
/// then every vertex of every face in the box gets that plane's outcode bit,
/// and the rasterizer would cull each such face (all three vertices outside
/// one plane). False when in doubt.
bool box_outside_frustum(const Eigen::AlignedBox3d& box, const Pose& pose, const View_frustum& frustum);

} // namespace internal
} // namespace sml

#endif // SML_VISIBILITY_VIEW_FRUSTUM_H
