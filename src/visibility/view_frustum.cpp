// SPDX-License-Identifier: GPL-3.0-or-later
#include "visibility/view_frustum.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sml {
namespace internal {

namespace {

// Fisheye and FOV cameras. Their border is sampled as the other models' is,
// but through Camera::ray, which stays exact up to and beyond 90 degrees from
// the axis (where the normalized coordinates x/z, y/z are infinite).
// - If every sample of the grown border is in front of the camera (z > 0),
//   the box bounds x/z and y/z of the samples, grown on each side by the
//   largest step between neighbouring samples along that coordinate: near the
//   rim of a fisheye a pixel spans many times 1/f of the normalized plane, so
//   the pinhole-sized margin of the other models would not cover the curve
//   between samples.
// - If some sample looks at or behind 90 degrees (a lens of 180 degrees or
//   more across the image, or its corners), the undistorted image is
//   unbounded in x/z and y/z: the box is the whole half-space z >= near_z
//   (sides at infinity, never clipped against). Visibility then rests on the
//   near plane, as in COLMAP, which projects every point with z > 0 and no
//   other: these models map each such point to a finite pixel (fisheye:
//   radius f * theta_d(theta) with theta < 90 degrees; FOV: radius below
//   f * pi / (2 omega)), and the rasterizer keeps what lands in the image.
View_frustum make_wide_angle_frustum(const Camera& camera, double near_z, double m)
{
  View_frustum fr;
  fr.near_z = near_z;
  const double inf = std::numeric_limits<double>::infinity();
  const double w = camera.width, h = camera.height;
  std::vector<Eigen::Vector2d> border; // the grown border, walked around
  const int nx = std::max(2, int(w / 8.0)), ny = std::max(2, int(h / 8.0));
  for (int i = 0; i < nx; ++i) border.emplace_back(-m + (w + 2 * m) * i / nx, -m);
  for (int j = 0; j < ny; ++j) border.emplace_back(w + m, -m + (h + 2 * m) * j / ny);
  for (int i = nx; i > 0; --i) border.emplace_back(-m + (w + 2 * m) * i / nx, h + m);
  for (int j = ny; j > 0; --j) border.emplace_back(-m, -m + (h + 2 * m) * j / ny);
  std::vector<Eigen::Vector2d> n(border.size());
  for (std::size_t k = 0; k < border.size(); ++k) {
    const Eigen::Vector3d r = camera.ray(border[k]);
    if (!(r.z() > 0.0)) {
      fr.x_min = fr.y_min = -inf;
      fr.x_max = fr.y_max = inf;
      return fr;
    }
    n[k] = Eigen::Vector2d(r.x() / r.z(), r.y() / r.z());
  }
  fr.x_min = fr.y_min = inf;
  fr.x_max = fr.y_max = -inf;
  double gx = 0.0, gy = 0.0;
  for (std::size_t k = 0; k < n.size(); ++k) {
    fr.x_min = std::min(fr.x_min, n[k].x());
    fr.x_max = std::max(fr.x_max, n[k].x());
    fr.y_min = std::min(fr.y_min, n[k].y());
    fr.y_max = std::max(fr.y_max, n[k].y());
    const Eigen::Vector2d step = n[(k + 1) % n.size()] - n[k];
    gx = std::max(gx, std::abs(step.x()));
    gy = std::max(gy, std::abs(step.y()));
  }
  fr.x_min -= gx;
  fr.x_max += gx;
  fr.y_min -= gy;
  fr.y_max += gy;
  return fr;
}

} // namespace

View_frustum make_view_frustum(const Camera& camera, double near_z, double margin_pixels)
{
  View_frustum fr;
  fr.near_z = near_z;
  const double w = camera.width, h = camera.height;
  const double m = margin_pixels;
  if (!camera.has_distortion()) {
    fr.x_min = (-m - camera.cx()) / camera.fx();
    fr.x_max = (w + m - camera.cx()) / camera.fx();
    fr.y_min = (-m - camera.cy()) / camera.fy();
    fr.y_max = (h + m - camera.cy()) / camera.fy();
    return fr;
  }
  if (camera_model_is_fisheye(camera.model) || camera.model == Camera_model::fov)
    return make_wide_angle_frustum(camera, near_z, margin_pixels);
  // With distortion the undistorted image is not a rectangle: bound it by
  // undistorting samples of the grown border (every few pixels, so the box
  // misses no bulge of the curved border by more than a fraction of the margin).
  fr.x_min = fr.y_min = std::numeric_limits<double>::infinity();
  fr.x_max = fr.y_max = -std::numeric_limits<double>::infinity();
  const auto add = [&](double px, double py) {
    const Eigen::Vector2d d((px - camera.cx()) / camera.fx(), (py - camera.cy()) / camera.fy());
    const Eigen::Vector2d n = camera.undistort(d);
    fr.x_min = std::min(fr.x_min, n.x());
    fr.x_max = std::max(fr.x_max, n.x());
    fr.y_min = std::min(fr.y_min, n.y());
    fr.y_max = std::max(fr.y_max, n.y());
  };
  const int nx = std::max(2, int(w / 8.0)), ny = std::max(2, int(h / 8.0));
  for (int i = 0; i <= nx; ++i) {
    const double px = -m + (w + 2 * m) * i / nx;
    add(px, -m);
    add(px, h + m);
  }
  for (int j = 0; j <= ny; ++j) {
    const double py = -m + (h + 2 * m) * j / ny;
    add(-m, py);
    add(w + m, py);
  }
  // A margin of the same size again in normalized units covers the sampling.
  const double gx = m / camera.fx(), gy = m / camera.fy();
  fr.x_min -= gx;
  fr.x_max += gx;
  fr.y_min -= gy;
  fr.y_max += gy;
  return fr;
}

bool box_outside_frustum(const Eigen::AlignedBox3d& box, const Pose& pose, const View_frustum& frustum)
{
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) return false;
  // A vertex's camera coordinates R p + t are rounded by a few units of
  // 2^-53 times |R||p| + |t|; so are the corners'. A plane's value is linear
  // in them: a corner counts as outside only beyond 1e-10 of that scale
  // (times the plane's slope), a million times the rounding.
  const double scale = 3.0 * std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()) +
                       pose.t.cwiseAbs().maxCoeff();
  const double slope[5] = {0.0, std::abs(frustum.x_min), std::abs(frustum.x_max), std::abs(frustum.y_min),
                           std::abs(frustum.y_max)};
  Eigen::Vector3d corners[8];
  for (int k = 0; k < 8; ++k) corners[k] = pose.to_camera(box.corner(Eigen::AlignedBox3d::CornerType(k)));
  int index = 0;
  for (std::uint8_t plane = outside_near; plane <= outside_bottom; plane <<= 1, ++index) {
    const double tolerance = 1e-10 * scale * (1.0 + slope[index]);
    if (!std::isfinite(tolerance)) continue;  // a side at infinity (wide-angle lenses) clips nothing
    bool all_outside = true;
    for (int k = 0; k < 8 && all_outside; ++k) all_outside = frustum.plane_value(plane, corners[k]) < -tolerance;
    if (all_outside) return true;
  }
  return false;
}

} // namespace internal

bool box_may_be_visible(const Camera& camera, const Pose& pose, const Eigen::AlignedBox3d& box)
{
  if (box.isEmpty()) return false;
  // Near plane at depth 0: render's near plane is positive, so this frustum
  // holds render's. Each side is a half-space through the camera centre, so
  // eight corners outside one side put the whole box outside it.
  const double margin = std::max(2.0, double(std::max(camera.width, camera.height)) / 8.0);
  return !internal::box_outside_frustum(box, pose, internal::make_view_frustum(camera, 0.0, margin));
}

} // namespace sml
