// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/camera.h>

#include <cmath>
#include <stdexcept>

namespace sml {

const char* camera_model_name(Camera_model model)
{
  switch (model) {
  case Camera_model::simple_pinhole: return "SIMPLE_PINHOLE";
  case Camera_model::pinhole: return "PINHOLE";
  case Camera_model::simple_radial: return "SIMPLE_RADIAL";
  case Camera_model::radial: return "RADIAL";
  case Camera_model::opencv: return "OPENCV";
  }
  return "UNKNOWN";
}

bool parse_camera_model(const std::string& name, Camera_model& model)
{
  for (Camera_model m : {Camera_model::simple_pinhole, Camera_model::pinhole, Camera_model::simple_radial,
                         Camera_model::radial, Camera_model::opencv})
    if (name == camera_model_name(m)) {
      model = m;
      return true;
    }
  return false;
}

int camera_model_num_params(Camera_model model)
{
  switch (model) {
  case Camera_model::simple_pinhole: return 3;
  case Camera_model::pinhole: return 4;
  case Camera_model::simple_radial: return 4;
  case Camera_model::radial: return 5;
  case Camera_model::opencv: return 8;
  }
  return 0;
}

namespace {
bool has_two_focals(Camera_model m) { return m == Camera_model::pinhole || m == Camera_model::opencv; }
} // namespace

double Camera::fx() const { return params.at(0); }
double Camera::fy() const { return has_two_focals(model) ? params.at(1) : params.at(0); }
double Camera::cx() const { return has_two_focals(model) ? params.at(2) : params.at(1); }
double Camera::cy() const { return has_two_focals(model) ? params.at(3) : params.at(2); }

bool Camera::has_distortion() const
{
  switch (model) {
  case Camera_model::simple_pinhole:
  case Camera_model::pinhole: return false;
  case Camera_model::simple_radial: return params.at(3) != 0.0;
  case Camera_model::radial: return params.at(3) != 0.0 || params.at(4) != 0.0;
  case Camera_model::opencv:
    return params.at(4) != 0.0 || params.at(5) != 0.0 || params.at(6) != 0.0 || params.at(7) != 0.0;
  }
  return false;
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& n) const
{
  const double u = n.x(), v = n.y();
  const double r2 = u * u + v * v;
  switch (model) {
  case Camera_model::simple_pinhole:
  case Camera_model::pinhole: return n;
  case Camera_model::simple_radial: {
    const double radial = params[3] * r2;
    return n + n * radial;
  }
  case Camera_model::radial: {
    const double radial = params[3] * r2 + params[4] * r2 * r2;
    return n + n * radial;
  }
  case Camera_model::opencv: {
    const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const double uv = u * v;
    const double radial = k1 * r2 + k2 * r2 * r2;
    const double du = u * radial + 2.0 * p1 * uv + p2 * (r2 + 2.0 * u * u);
    const double dv = v * radial + 2.0 * p2 * uv + p1 * (r2 + 2.0 * v * v);
    return {u + du, v + dv};
  }
  }
  return n;
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& d) const
{
  if (!has_distortion()) return d;
  // Newton's method on distort(x) = d with a numerical Jacobian, as COLMAP does.
  Eigen::Vector2d x = d;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d r = distort(x) - d;
    if (r.squaredNorm() < 1e-24) break;
    const double h = 1e-9 * std::max(1.0, x.norm());
    Eigen::Matrix2d J;
    J.col(0) = (distort(x + Eigen::Vector2d(h, 0)) - distort(x - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(x + Eigen::Vector2d(0, h)) - distort(x - Eigen::Vector2d(0, h))) / (2 * h);
    x -= J.inverse() * r;
  }
  return x;
}

bool Camera::project(const Eigen::Vector3d& x_cam, Eigen::Vector2d& pixel) const
{
  if (!(x_cam.z() > 0.0)) return false;
  const Eigen::Vector2d d = distort(Eigen::Vector2d(x_cam.x() / x_cam.z(), x_cam.y() / x_cam.z()));
  pixel = Eigen::Vector2d(fx() * d.x() + cx(), fy() * d.y() + cy());
  return true;
}

Eigen::Vector3d Camera::ray(const Eigen::Vector2d& pixel) const
{
  const Eigen::Vector2d d((pixel.x() - cx()) / fx(), (pixel.y() - cy()) / fy());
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
  switch (model) {
  case Camera_model::simple_pinhole:
  case Camera_model::simple_radial:
  case Camera_model::radial:
    // One focal length: a uniform factor is required (checked by the caller);
    // use the mean of both in case of rounding of odd sizes.
    c.params[0] *= 0.5 * (sx + sy);
    c.params[1] *= sx;
    c.params[2] *= sy;
    break;
  case Camera_model::pinhole:
  case Camera_model::opencv:
    c.params[0] *= sx;
    c.params[1] *= sy;
    c.params[2] *= sx;
    c.params[3] *= sy;
    break;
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
