// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/scene_frame.h>

#include <sml/priors/prior_common.h>

#include <Eigen/Eigenvalues>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sml {

const char* up_source_word(Up_source source)
{
  switch (source) {
    case Up_source::cameras: return "cameras";
    case Up_source::user: return "user";
    case Up_source::fallback: break;
  }
  return "default";
}

namespace {

constexpr double degrees_per_radian = 180.0 / M_PI;

double angle_degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return std::atan2(a.cross(b).norm(), a.dot(b)) * degrees_per_radian;
}

double median(std::vector<double> v)
{
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

// A sum over the faces in fixed blocks added in their order: the same bits for
// any number of threads. `add(f, acc)` adds face f into the block's accumulator.
template <class Acc, class Add>
Acc block_sum(std::size_t F, const Acc& zero, Add add)
{
  const std::size_t block = 1 << 15;
  const std::size_t num_blocks = (F + block - 1) / block;
  std::vector<Acc> partial(num_blocks, zero);
  tbb::parallel_for(std::size_t(0), num_blocks, [&](std::size_t b) {
    const std::size_t end = std::min(F, (b + 1) * block);
    for (std::size_t f = b * block; f < end; ++f) add(f, partial[b]);
  });
  Acc total = zero;
  for (const Acc& p : partial) total += p;
  return total;
}

} // namespace

Up_estimate estimate_up_from_views(const std::vector<View>& views, const Up_estimate_options& options)
{
  Up_estimate e;
  e.views = views.size();
  if (views.empty()) {
    e.note = "no views: +Z";
    return e;
  }
  const std::size_t n = views.size();
  std::vector<Eigen::Vector3d> x(n), u(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d& R = views[i].pose.R;
    x[i] = R.row(0).transpose().normalized();
    u[i] = -R.row(1).transpose().normalized();
    z[i] = R.row(2).transpose().normalized();
  }
  const double max_roll_sin = std::sin(options.max_roll_degrees / degrees_per_radian);

  std::vector<std::size_t> voters(n);
  for (std::size_t i = 0; i < n; ++i) voters[i] = i;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  bool parallel_right_axes = false;
  double projected_resultant = 0.0;
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    Eigen::Vector3d side = Eigen::Vector3d::Zero(), ups = Eigen::Vector3d::Zero();
    for (std::size_t i : voters) {
      scatter += x[i] * x[i].transpose();
      side += u[i] - z[i];
      ups += u[i];
    }
    scatter /= double(voters.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);  // eigenvalues ascending
    parallel_right_axes = eig.eigenvalues()[1] < options.min_heading_spread;
    if (!parallel_right_axes) {
      g = eig.eigenvectors().col(0);
      if (g.dot(side) < 0.0) g = -g;
    } else {
      // Up lies in the plane normal to the common right axis; the image-ups say where.
      const Eigen::Vector3d a = eig.eigenvectors().col(2);
      const Eigen::Vector3d p = ups - a * a.dot(ups);
      g = p.norm() > 0.0 ? Eigen::Vector3d(p.normalized()) : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
      projected_resultant = p.norm() / double(voters.size());
    }
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(x[i].dot(g)) <= max_roll_sin) kept.push_back(i);
    if (kept == voters || kept.size() < 2) break;
    voters = std::move(kept);
  }
  e.cameras_up = g;
  e.inliers = 0;
  for (std::size_t i = 0; i < n; ++i) e.inliers += std::abs(x[i].dot(g)) <= max_roll_sin ? 1 : 0;

  Eigen::Vector3d sum_u = Eigen::Vector3d::Zero();
  std::vector<double> angles(n), rolls(n);
  for (std::size_t i = 0; i < n; ++i) {
    sum_u += u[i];
    angles[i] = angle_degrees(u[i], g);
    rolls[i] = std::asin(std::min(1.0, std::abs(x[i].dot(g)))) * degrees_per_radian;
  }
  e.mean_resultant_length = sum_u.norm() / double(n);
  e.median_angle = median(angles);
  e.max_angle = *std::max_element(angles.begin(), angles.end());
  e.median_roll = median(rolls);
  e.max_roll = *std::max_element(rolls.begin(), rolls.end());

  char text[240];
  if (n < 2) {
    e.note = "one view cannot show that its photo is upright: +Z";
  } else if (e.inliers < 2 || 2 * e.inliers <= n) {
    std::snprintf(text, sizeof text, "only %zu of %zu views are upright (roll <= %g degrees): +Z", e.inliers, n,
                  options.max_roll_degrees);
    e.note = text;
  } else if (e.median_roll > options.max_median_roll_degrees) {
    std::snprintf(text, sizeof text, "the views' median roll is %.1f degrees (more than %g): +Z", e.median_roll,
                  options.max_median_roll_degrees);
    e.note = text;
  } else if (parallel_right_axes && projected_resultant < options.min_resultant_length) {
    std::snprintf(text, sizeof text,
                  "the views' right axes are parallel and their image-ups disagree (resultant %.2f): +Z",
                  projected_resultant);
    e.note = text;
  } else {
    e.trusted = true;
    e.up = g;
    e.source = Up_source::cameras;
    e.note = parallel_right_axes ? "the views' image-up, in the plane normal to their common right axis"
                                 : "normal to the views' right axes";
  }
  return e;
}

Up_estimate labeling_up(const Eigen::Vector3d& user_up, const std::vector<View>* views)
{
  static const std::vector<View> no_views;
  Up_estimate e = estimate_up_from_views(views ? *views : no_views);
  if (!has_normal_direction(user_up)) return e;
  char text[160];
  if (e.views == 0)
    std::snprintf(text, sizeof text, "given");
  else if (e.trusted)
    std::snprintf(text, sizeof text, "given; the cameras' estimate is %.1f degrees from it",
                  angle_degrees(user_up.normalized(), e.up));
  else
    std::snprintf(text, sizeof text, "given (the cameras could not say: %s)", e.note.c_str());
  e.note = text;
  e.up = user_up.normalized();
  e.source = Up_source::user;
  return e;
}

namespace {

struct Normal_sums
{
  Eigen::Vector2d quad = Eigen::Vector2d::Zero(); // sum of w (cos 4 phi, sin 4 phi) of the wall-like normals
  double wall_weight = 0.0;
  Eigen::Vector3d weighted_centroid = Eigen::Vector3d::Zero();
  double weight = 0.0;
  Normal_sums& operator+=(const Normal_sums& o)
  {
    quad += o.quad;
    wall_weight += o.wall_weight;
    weighted_centroid += o.weighted_centroid;
    weight += o.weight;
    return *this;
  }
};

struct Moments
{
  // sums of w a^2, w b^2, w a b for the centred horizontal coordinates (a, b)
  std::array<double, 3> m{{0, 0, 0}};
  Moments& operator+=(const Moments& o)
  {
    for (int k = 0; k < 3; ++k) m[k] += o.m[k];
    return *this;
  }
};

} // namespace

Scene_frame scene_frame(const std::vector<Eigen::Vector3d>& normals, const std::vector<Eigen::Vector3d>& centroids,
                        const std::vector<double>& areas, const Eigen::Vector3d& up_in)
{
  Scene_frame frame;
  const Eigen::Vector3d up = has_normal_direction(up_in) ? up_in.normalized() : Eigen::Vector3d::UnitZ();
  frame.up = up;
  // Any horizontal basis (b1, b2): the results below do not depend on it.
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(up[k]) < std::abs(up[a])) a = k;
  const Eigen::Vector3d b1 = (Eigen::Vector3d::Unit(a) - up * up[a]).normalized();
  const Eigen::Vector3d b2 = up.cross(b1);
  const std::size_t F = std::min(normals.size(), centroids.size());
  const bool weighted = areas.size() == F;
  const auto weight = [&](std::size_t f) {
    const double w = weighted ? areas[f] : 1.0;
    return std::isfinite(w) && w > 0.0 ? w : 0.0;
  };

  const Normal_sums s = block_sum(F, Normal_sums(), [&](std::size_t f, Normal_sums& acc) {
    const double w = weight(f);
    if (w == 0.0 || !centroids[f].allFinite()) return;
    acc.weighted_centroid += w * centroids[f];
    acc.weight += w;
    const Eigen::Vector3d& n = normals[f];
    if (!has_normal_direction(n)) return;
    const double r = n.norm();
    if (std::abs(n.dot(up)) >= 0.5 * r) return;  // not wall-like: more than 30 degrees from vertical
    const double h1 = n.dot(b1), h2 = n.dot(b2), h = std::hypot(h1, h2);
    if (!(h > 0.0)) return;
    const double c = h1 / h, si = h2 / h;
    const double c2 = c * c - si * si, s2 = 2.0 * c * si;         // 2 phi
    acc.quad += w * Eigen::Vector2d(c2 * c2 - s2 * s2, 2.0 * c2 * s2);  // 4 phi
    acc.wall_weight += w;
  });

  const Eigen::Vector3d mean = s.weight > 0.0 ? Eigen::Vector3d(s.weighted_centroid / s.weight) : Eigen::Vector3d::Zero();
  const Moments mo = block_sum(F, Moments(), [&](std::size_t f, Moments& acc) {
    const double w = weight(f);
    if (w == 0.0 || !centroids[f].allFinite()) return;
    const Eigen::Vector3d d = centroids[f] - mean;
    const double p = d.dot(b1), q = d.dot(b2);
    acc.m[0] += w * p * p;
    acc.m[1] += w * q * q;
    acc.m[2] += w * p * q;
  });
  // Second and third moments along a horizontal direction (cos t, sin t) of (b1, b2).
  const auto variance_along = [&](double c, double si) { return c * c * mo.m[0] + si * si * mo.m[1] + 2 * c * si * mo.m[2]; };

  Eigen::Vector2d dir(1.0, 0.0);  // e1 in (b1, b2)
  int candidates = 1;
  frame.wall_alignment = s.wall_weight > 0.0 ? s.quad.norm() / s.wall_weight : 0.0;
  if (frame.wall_alignment >= 0.05) {
    const double phi = std::atan2(s.quad.y(), s.quad.x()) / 4.0;
    dir = Eigen::Vector2d(std::cos(phi), std::sin(phi));
    frame.reference = "walls";
    candidates = 4;
  } else {
    Eigen::Matrix2d cov;
    cov << mo.m[0], mo.m[2], mo.m[2], mo.m[1];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    if (eig.eigenvalues()[1] > 1.05 * eig.eigenvalues()[0] && eig.eigenvalues()[1] > 0.0) {
      dir = eig.eigenvectors().col(1).normalized();
      frame.reference = "centroids";
      candidates = 2;
    } else {
      frame.reference = "axis";
    }
  }
  if (candidates == 4) {
    // The axis of the larger spread: e1 or e2 (= e1 turned by 90 degrees).
    const Eigen::Vector2d turned(-dir.y(), dir.x());
    if (variance_along(turned.x(), turned.y()) > variance_along(dir.x(), dir.y()) * (1.0 + 1e-9)) dir = turned;
  }
  if (candidates >= 2) {
    // The side of positive skewness (sum w t^3 for t the centred coordinate
    // along e1); a skewness within rounding of zero keeps the side found.
    const double c = dir.x(), si = dir.y();
    const Eigen::Vector2d third = block_sum(F, Eigen::Vector2d(0.0, 0.0), [&](std::size_t f, Eigen::Vector2d& acc) {
      const double w = weight(f);
      if (w == 0.0 || !centroids[f].allFinite()) return;
      const Eigen::Vector3d d = centroids[f] - mean;
      const double t = c * d.dot(b1) + si * d.dot(b2);
      acc += Eigen::Vector2d(w * t * t * t, w * std::abs(t) * t * t);
    });
    if (third.x() < -1e-9 * third.y()) dir = -dir;
  }
  frame.e1 = (dir.x() * b1 + dir.y() * b2).normalized();
  frame.e2 = up.cross(frame.e1);
  return frame;
}

} // namespace sml
