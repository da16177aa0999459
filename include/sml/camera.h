// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_CAMERA_H
#define SML_CAMERA_H

/// \file camera.h
/// COLMAP camera models and the pose of a view.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace sml {

/// The COLMAP camera models sml understands, with COLMAP's parameter order:
/// - `simple_pinhole`: f, cx, cy
/// - `pinhole`:        fx, fy, cx, cy
/// - `simple_radial`:  f, cx, cy, k
/// - `radial`:         f, cx, cy, k1, k2
/// - `opencv`:         fx, fy, cx, cy, k1, k2, p1, p2
enum class Camera_model { simple_pinhole, pinhole, simple_radial, radial, opencv };

/// COLMAP's name of a model ("SIMPLE_PINHOLE", ...).
const char* camera_model_name(Camera_model model);
/// Parses a COLMAP model name; returns false if unknown.
bool parse_camera_model(const std::string& name, Camera_model& model);
/// Number of parameters of a model.
int camera_model_num_params(Camera_model model);

/// Intrinsics of a camera, in COLMAP conventions: the camera looks along +Z,
/// x to the right, y down; the centre of the top-left pixel is (0.5, 0.5), so
/// pixel (col, row) covers [col, col+1) x [row, row+1).
struct Camera
{
  int id = 0;
  Camera_model model = Camera_model::pinhole;
  int width = 0;
  int height = 0;
  std::vector<double> params;

  double fx() const;
  double fy() const;
  double cx() const;
  double cy() const;
  bool has_distortion() const;

  /// Applies the lens distortion to normalized coordinates (x/z, y/z).
  Eigen::Vector2d distort(const Eigen::Vector2d& normalized) const;
  /// Inverts `distort` (Newton iterations).
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;

  /// Projects a point in camera coordinates to continuous pixel coordinates.
  /// Returns false when the point is not in front of the camera (z <= 0).
  bool project(const Eigen::Vector3d& x_cam, Eigen::Vector2d& pixel) const;
  /// The unit viewing ray, in camera coordinates, through a continuous pixel
  /// position (the centre of pixel (c, r) is (c + 0.5, r + 0.5)).
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const;

  /// The same camera for an image of `new_width` x `new_height` pixels, the
  /// intrinsics scaled by the size ratio (segmenters often output at a lower
  /// resolution). Distortion coefficients are unchanged.
  Camera scaled_to(int new_width, int new_height) const;
};

/// The pose of a view: x_cam = R * X + t (COLMAP's world-to-camera).
struct Pose
{
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d to_camera(const Eigen::Vector3d& X) const { return R * X + t; }
  Eigen::Vector3d center() const { return -R.transpose() * t; }
  /// The pose for world points expressed relative to `origin` (X' = X - origin).
  Pose recentred(const Eigen::Vector3d& origin) const { return Pose{R, t + R * origin}; }
};

/// Builds a pose from COLMAP's (QW, QX, QY, QZ) Hamilton quaternion and translation.
Pose pose_from_colmap(double qw, double qx, double qy, double qz, const Eigen::Vector3d& t);

} // namespace sml

#endif // SML_CAMERA_H
