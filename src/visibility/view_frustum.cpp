// SPDX-License-Identifier: GPL-3.0-or-later
#include "visibility/view_frustum.h"

#include <algorithm>
#include <limits>

namespace sml {
namespace internal {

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

} // namespace internal
} // namespace sml
