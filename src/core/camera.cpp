// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP's camera models. The formulas follow COLMAP's (src/colmap/sensor/
// models.h), written here for sml's Camera; see camera.h for the list.
#include <sml/camera.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sml {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double half_pi = 0.5 * pi;
// COLMAP's switch to series expansions in the FOV model ("chosen arbitrarily").
constexpr double fov_series_below = 1e-4;

struct Model_info
{
  Camera_model model;
  const char* name;
  int num_params;
  int num_focals; // 1: f; 2: fx, fy. The principal point follows the focals.
  const char* params_info;
};

// In the order of COLMAP's ids (the enum's values), so info[id] is the model.
const Model_info info[] = {
  {Camera_model::simple_pinhole, "SIMPLE_PINHOLE", 3, 1, "f, cx, cy"},
  {Camera_model::pinhole, "PINHOLE", 4, 2, "fx, fy, cx, cy"},
  {Camera_model::simple_radial, "SIMPLE_RADIAL", 4, 1, "f, cx, cy, k"},
  {Camera_model::radial, "RADIAL", 5, 1, "f, cx, cy, k1, k2"},
  {Camera_model::opencv, "OPENCV", 8, 2, "fx, fy, cx, cy, k1, k2, p1, p2"},
  {Camera_model::opencv_fisheye, "OPENCV_FISHEYE", 8, 2, "fx, fy, cx, cy, k1, k2, k3, k4"},
  {Camera_model::full_opencv, "FULL_OPENCV", 12, 2, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
  {Camera_model::fov, "FOV", 5, 2, "fx, fy, cx, cy, omega"},
  {Camera_model::simple_radial_fisheye, "SIMPLE_RADIAL_FISHEYE", 4, 1, "f, cx, cy, k"},
  {Camera_model::radial_fisheye, "RADIAL_FISHEYE", 5, 1, "f, cx, cy, k1, k2"},
  {Camera_model::thin_prism_fisheye, "THIN_PRISM_FISHEYE", 12, 2, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"},
};
constexpr int num_models = int(sizeof(info) / sizeof(info[0]));

const Model_info* find_info(Camera_model model)
{
  const int id = static_cast<int>(model);
  return id >= 0 && id < num_models ? &info[id] : nullptr;
}

const Model_info& info_of(Camera_model model)
{
  const Model_info* i = find_info(model);
  if (!i) throw std::invalid_argument("Camera: unknown camera model id " + std::to_string(static_cast<int>(model)));
  return *i;
}

// Where the lens polynomial acts.
enum class Lens_family { perspective, fisheye, fov };

Lens_family family(Camera_model model)
{
  if (camera_model_is_fisheye(model)) return Lens_family::fisheye;
  return model == Camera_model::fov ? Lens_family::fov : Lens_family::perspective;
}

// COLMAP's FOV factor of the projection, distorted = undistorted * factor.
// Its series for small omega is the one COLMAP uses: it is the series of the
// inverse (the sign of its omega^2 terms is opposite to that of the exact
// factor's series), so for omega^2 < 1e-4 COLMAP projects, and so does sml,
// about omega^2 / 6 (relatively) away from the exact Devernay-Faugeras model.
double fov_projection_factor(double omega, double r2)
{
  const double omega2 = omega * omega;
  if (omega2 < fov_series_below) return (omega2 * r2) / 3.0 - omega2 / 12.0 + 1.0;
  if (r2 < fov_series_below) {
    const double t = std::tan(omega / 2.0);
    return (-2.0 * t * (4.0 * r2 * t * t - 3.0)) / (3.0 * omega);
  }
  const double r = std::sqrt(r2);
  return std::atan(r * 2.0 * std::tan(omega / 2.0)) / (r * omega);
}

// The infinitely far point of the normalized plane in the direction of d.
Eigen::Vector2d at_infinity(const Eigen::Vector2d& d)
{
  const double inf = std::numeric_limits<double>::infinity();
  return {d.x() == 0.0 ? 0.0 : std::copysign(inf, d.x()), d.y() == 0.0 ? 0.0 : std::copysign(inf, d.y())};
}

} // namespace

const std::vector<Camera_model>& camera_models()
{
  static const std::vector<Camera_model> all = [] {
    std::vector<Camera_model> m;
    for (const Model_info& i : info) m.push_back(i.model);
    return m;
  }();
  return all;
}

const char* camera_model_name(Camera_model model)
{
  const Model_info* i = find_info(model);
  return i ? i->name : "UNKNOWN";
}

bool parse_camera_model(const std::string& name, Camera_model& model)
{
  for (const Model_info& i : info)
    if (name == i.name) {
      model = i.model;
      return true;
    }
  return false;
}

int camera_model_id(Camera_model model) { return static_cast<int>(model); }

bool camera_model_from_id(int id, Camera_model& model)
{
  if (id < 0 || id >= num_models) return false;
  model = info[id].model;
  return true;
}

int camera_model_num_params(Camera_model model)
{
  const Model_info* i = find_info(model);
  return i ? i->num_params : 0;
}

const char* camera_model_params_info(Camera_model model)
{
  const Model_info* i = find_info(model);
  return i ? i->params_info : "";
}

bool camera_model_is_fisheye(Camera_model model)
{
  return model == Camera_model::opencv_fisheye || model == Camera_model::simple_radial_fisheye ||
         model == Camera_model::radial_fisheye || model == Camera_model::thin_prism_fisheye;
}

std::string camera_model_list(bool with_ids)
{
  std::string s;
  for (int k = 0; k < num_models; ++k) {
    if (k > 0) s += k + 1 == num_models ? " or " : ", ";
    if (with_ids) s += std::to_string(k) + " ";
    s += info[k].name;
  }
  return s;
}

std::string camera_params_problem(Camera_model model, const std::vector<double>& params, int* index)
{
  const Model_info& i = info_of(model);
  if (int(params.size()) != i.num_params) return "";
  const auto problem = [&](int k, std::string message) {
    if (index) *index = k;
    return message;
  };
  for (int k = 0; k < i.num_focals; ++k)
    if (!(params[k] > 0.0)) return problem(k, "focal length must be positive");
  if (model == Camera_model::fov && !(std::abs(params[4]) < pi)) {
    std::ostringstream found;
    found << params[4];
    return problem(4, "FOV omega must be in (-pi, pi) radians, found " + found.str());
  }
  return "";
}

double Camera::fx() const { return params.at(0); }
double Camera::fy() const { return info_of(model).num_focals == 2 ? params.at(1) : params.at(0); }
double Camera::cx() const { return params.at(info_of(model).num_focals); }
double Camera::cy() const { return params.at(info_of(model).num_focals + 1); }

bool Camera::has_distortion() const
{
  const Model_info& i = info_of(model);
  if (int(params.size()) < i.num_params) throw std::out_of_range("Camera: too few parameters for its model");
  if (camera_model_is_fisheye(model)) return true;
  for (int k = i.num_focals + 2; k < i.num_params; ++k)
    if (params[k] != 0.0) return true;
  return false;
}

namespace internal {

// The lens polynomial of a model: undistorted to distorted coordinates on the
// plane it acts on (the normalized plane, the equidistant plane of the
// fisheye models, where r is the angle theta; for FOV the whole map).
Eigen::Vector2d lens_map(const Camera& camera, const Eigen::Vector2d& n)
{
  const double* p = camera.params.data();
  const double u = n.x(), v = n.y();
  const double u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
  switch (camera.model) {
  case Camera_model::simple_pinhole:
  case Camera_model::pinhole: return n;
  case Camera_model::simple_radial: {
    const double radial = p[3] * r2;
    return n + n * radial;
  }
  case Camera_model::radial: {
    const double radial = p[3] * r2 + p[4] * r2 * r2;
    return n + n * radial;
  }
  case Camera_model::opencv: {
    const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
    const double radial = k1 * r2 + k2 * r2 * r2;
    const double du = u * radial + 2.0 * p1 * uv + p2 * (r2 + 2.0 * u * u);
    const double dv = v * radial + 2.0 * p2 * uv + p1 * (r2 + 2.0 * v * v);
    return {u + du, v + dv};
  }
  case Camera_model::full_opencv: {
    const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8], k4 = p[9], k5 = p[10], k6 = p[11];
    const double r4 = r2 * r2, r6 = r4 * r2;
    const double radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
    const double du = u * radial + 2.0 * p1 * uv + p2 * (r2 + 2.0 * u2) - u;
    const double dv = v * radial + 2.0 * p2 * uv + p1 * (r2 + 2.0 * v2) - v;
    return {u + du, v + dv};
  }
  case Camera_model::opencv_fisheye: {
    const double t2 = r2, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
    const double radial = p[4] * t2 + p[5] * t4 + p[6] * t6 + p[7] * t8;
    return {u + u * radial, v + v * radial};
  }
  case Camera_model::simple_radial_fisheye: {
    const double radial = p[3] * r2;
    return {u + u * radial, v + v * radial};
  }
  case Camera_model::radial_fisheye: {
    const double radial = p[3] * r2 + p[4] * r2 * r2;
    return {u + u * radial, v + v * radial};
  }
  case Camera_model::thin_prism_fisheye: {
    const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8], k4 = p[9], sx1 = p[10], sy1 = p[11];
    const double r4 = r2 * r2, r6 = r4 * r2, r8 = r6 * r2;
    const double radial = k1 * r2 + k2 * r4 + k3 * r6 + k4 * r8;
    const double du = u * radial + 2.0 * p1 * uv + p2 * (r2 + 2.0 * u2) + sx1 * r2;
    const double dv = v * radial + 2.0 * p2 * uv + p1 * (r2 + 2.0 * v2) + sy1 * r2;
    return {u + du, v + dv};
  }
  case Camera_model::fov: return n * fov_projection_factor(p[4], r2);
  }
  return n;
}

// Solves lens_map(x) = d by Newton's method with a central-difference
// Jacobian, in COLMAP's trust region (a step is at most max(0.1 |x|, 0.1)).
Eigen::Vector2d invert_lens_map(const Camera& camera, const Eigen::Vector2d& d)
{
  Eigen::Vector2d x = d;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d r = lens_map(camera, x) - d;
    if (r.squaredNorm() < 1e-24) break;
    const double h = 1e-9 * std::max(1.0, x.norm());
    Eigen::Matrix2d J;
    J.col(0) = (lens_map(camera, x + Eigen::Vector2d(h, 0)) - lens_map(camera, x - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (lens_map(camera, x + Eigen::Vector2d(0, h)) - lens_map(camera, x - Eigen::Vector2d(0, h))) / (2 * h);
    Eigen::Vector2d step = J.inverse() * r;
    const double radius2 = std::max(0.01 * x.squaredNorm(), 0.01);
    const double step2 = step.squaredNorm();
    if (step2 > radius2) step *= std::sqrt(radius2 / step2);
    x -= step;
  }
  return x;
}

} // namespace internal

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& n) const
{
  if (!has_distortion()) return n;
  if (family(model) != Lens_family::fisheye) return internal::lens_map(*this, n);
  // To the equidistant plane: the direction of n, at length theta = atan(r).
  Eigen::Vector2d e = n;
  const double r = n.norm();
  if (r > std::numeric_limits<double>::epsilon()) e *= std::atan(r) / r;
  return internal::lens_map(*this, e);
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& d) const
{
  if (!has_distortion()) return d;
  switch (family(model)) {
  case Lens_family::perspective: return internal::invert_lens_map(*this, d);
  case Lens_family::fisheye: {
    const Eigen::Vector2d e = internal::invert_lens_map(*this, d);
    const double theta = e.norm();
    if (theta >= half_pi) return at_infinity(e);
    if (!(theta > std::numeric_limits<double>::epsilon())) return e;
    return e * (std::tan(theta) / theta);
  }
  case Lens_family::fov: {
    const double omega = params.at(4);
    const double omega2 = omega * omega;
    // COLMAP's series of the projection for small omega is not the series of
    // its inverse (see fov_projection_factor): invert it numerically there.
    if (omega2 < fov_series_below) return internal::invert_lens_map(*this, d);
    const double r2 = d.squaredNorm();
    if (r2 < fov_series_below) return d * ((omega * (omega2 * r2 + 3.0)) / (6.0 * std::tan(omega / 2.0)));
    const double r = std::sqrt(r2);
    if (r * std::abs(omega) >= half_pi) return at_infinity(d);
    return d * (std::tan(r * omega) / (r * 2.0 * std::tan(omega / 2.0)));
  }
  }
  return d;
}

bool Camera::project(const Eigen::Vector3d& x_cam, Eigen::Vector2d& pixel) const
{
  if (!(x_cam.z() > 0.0)) return false;
  const Eigen::Vector2d d = distort(Eigen::Vector2d(x_cam.x() / x_cam.z(), x_cam.y() / x_cam.z()));
  // fx, fy, cx, cy read once (distort checked the parameter count).
  const int nf = info_of(model).num_focals;
  const double* p = params.data();
  pixel = Eigen::Vector2d(p[0] * d.x() + p[nf], p[nf - 1] * d.y() + p[nf + 1]);
  return true;
}

Eigen::Vector3d Camera::ray(const Eigen::Vector2d& pixel) const
{
  const Eigen::Vector2d d((pixel.x() - cx()) / fx(), (pixel.y() - cy()) / fy());
  if (has_distortion() && family(model) == Lens_family::fisheye) {
    // The angle from the axis is the length on the equidistant plane: the ray
    // is exact up to 90 degrees and beyond (z <= 0 there), up to 180.
    const Eigen::Vector2d e = internal::invert_lens_map(*this, d);
    const double theta = e.norm();
    if (!(theta > std::numeric_limits<double>::epsilon())) return Eigen::Vector3d(e.x(), e.y(), 1.0).normalized();
    const double t = std::min(theta, pi);
    const Eigen::Vector2d s = e * (std::sin(t) / theta);
    return Eigen::Vector3d(s.x(), s.y(), std::cos(t));
  }
  if (has_distortion() && model == Camera_model::fov) {
    const double omega = std::abs(params.at(4));
    const double r = d.norm();
    if (omega * omega >= fov_series_below && r * omega >= half_pi) {
      // Beyond the horizon: the direction of tan(r omega) / (2 tan(omega / 2)),
      // continued past 90 degrees (z <= 0).
      const double a = std::min(r * omega, pi);
      const Eigen::Vector2d s = d * (std::sin(a) / r);
      return Eigen::Vector3d(s.x(), s.y(), 2.0 * std::tan(omega / 2.0) * std::cos(a)).normalized();
    }
  }
  const Eigen::Vector2d n = undistort(d);
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

Camera Camera::scaled_to(int new_width, int new_height) const
{
  if (width <= 0 || height <= 0) throw std::invalid_argument("Camera::scaled_to: camera has no size");
  Camera c = *this;
  const double sx = double(new_width) / width, sy = double(new_height) / height;
  c.width = new_width;
  c.height = new_height;
  if (info_of(model).num_focals == 1) {
    // One focal length: a uniform factor is required (checked by the caller);
    // use the mean of both in case of rounding of odd sizes.
    c.params.at(0) *= 0.5 * (sx + sy);
    c.params.at(1) *= sx;
    c.params.at(2) *= sy;
  } else {
    c.params.at(0) *= sx;
    c.params.at(1) *= sy;
    c.params.at(2) *= sx;
    c.params.at(3) *= sy;
  }
  return c;
}

Pose pose_from_colmap(double qw, double qx, double qy, double qz, const Eigen::Vector3d& t)
{
  Eigen::Quaterniond q(qw, qx, qy, qz);
  q.normalize();
  return Pose{q.toRotationMatrix(), t};
}

} // namespace sml
