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

/// The COLMAP camera models sml understands. The value of each is COLMAP's
/// model id (as in cameras.bin); the parameters are in COLMAP's order:
/// - `simple_pinhole` (0):        f, cx, cy
/// - `pinhole` (1):               fx, fy, cx, cy
/// - `simple_radial` (2):         f, cx, cy, k
/// - `radial` (3):                f, cx, cy, k1, k2
/// - `opencv` (4):                fx, fy, cx, cy, k1, k2, p1, p2
/// - `opencv_fisheye` (5):        fx, fy, cx, cy, k1, k2, k3, k4
/// - `full_opencv` (6):           fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6
/// - `fov` (7):                   fx, fy, cx, cy, omega
/// - `simple_radial_fisheye` (8): f, cx, cy, k
/// - `radial_fisheye` (9):        f, cx, cy, k1, k2
/// - `thin_prism_fisheye` (10):   fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1
///
/// The projection is COLMAP's (src/colmap/sensor/models.h). With normalized
/// coordinates (u, v) = (x/z, y/z) and r^2 = u^2 + v^2:
/// - perspective models (simple_pinhole to opencv, full_opencv) distort (u, v)
///   by their polynomial (full_opencv: a rational radial factor);
/// - fisheye models (`camera_model_is_fisheye`) first map (u, v) to the
///   equidistant plane, (u, v) * theta / r with theta = atan(r), and apply
///   their polynomial there, in theta; with all coefficients zero they are the
///   equidistant fisheye (pixel radius f * theta), not the pinhole;
/// - fov scales (u, v) by atan(2 r tan(omega / 2)) / (r omega) (Devernay and
///   Faugeras), with COLMAP's series for omega^2 < 1e-4 and r^2 < 1e-4.
///
/// Then pixel = (fx * u_d + cx, fy * v_d + cy).
enum class Camera_model : int {
  simple_pinhole = 0,
  pinhole = 1,
  simple_radial = 2,
  radial = 3,
  opencv = 4,
  opencv_fisheye = 5,
  full_opencv = 6,
  fov = 7,
  simple_radial_fisheye = 8,
  radial_fisheye = 9,
  thin_prism_fisheye = 10
};

/// Every model, in the order of their ids.
const std::vector<Camera_model>& camera_models();
/// COLMAP's name of a model ("SIMPLE_PINHOLE", ...).
const char* camera_model_name(Camera_model model);
/// Parses a COLMAP model name; returns false if unknown.
bool parse_camera_model(const std::string& name, Camera_model& model);
/// COLMAP's model id of a model (cameras.bin).
int camera_model_id(Camera_model model);
/// The model of a COLMAP model id; returns false if sml does not know it.
bool camera_model_from_id(int id, Camera_model& model);
/// Number of parameters of a model.
int camera_model_num_params(Camera_model model);
/// The names of a model's parameters in order, COLMAP's ("fx, fy, cx, cy, omega").
const char* camera_model_params_info(Camera_model model);
/// True for the models whose polynomial acts on the equidistant angle
/// (OPENCV_FISHEYE, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, THIN_PRISM_FISHEYE).
bool camera_model_is_fisheye(Camera_model model);
/// Every model name, for messages: "SIMPLE_PINHOLE, PINHOLE, ... or
/// THIN_PRISM_FISHEYE"; with `with_ids`, each preceded by its id ("0 SIMPLE_PINHOLE, ...").
std::string camera_model_list(bool with_ids = false);
/// What is wrong with parameters that have the model's count and are finite,
/// or an empty string: a focal length that is not positive, an FOV omega
/// outside (-pi, pi) (tan(omega / 2) would be infinite or change sign).
/// \param index if not null, receives the index of the parameter at fault
std::string camera_params_problem(Camera_model model, const std::vector<double>& params, int* index = nullptr);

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
  /// True unless the camera projects as a pinhole: a perspective model with
  /// every distortion coefficient zero, or FOV with omega zero. Always true for
  /// the fisheye models (with zero coefficients they are equidistant).
  bool has_distortion() const;

  /// Applies the lens model to normalized coordinates (x/z, y/z): the
  /// distorted normalized coordinates, pixel = (fx * d.x + cx, fy * d.y + cy).
  Eigen::Vector2d distort(const Eigen::Vector2d& normalized) const;
  /// Inverts `distort`: Newton's method on the model's polynomial, with
  /// COLMAP's trust region (steps at most max(0.1 |x|, 0.1)), iterated until
  /// the residual is below 1e-12 (COLMAP stops earlier, at steps of 1e-5);
  /// fisheye models invert the polynomial on the equidistant plane and map
  /// the angle back; FOV is closed form (COLMAP's) for omega^2 >= 1e-4.
  /// A position at or beyond 90 degrees from the axis (fisheye: theta >=
  /// pi/2; FOV: r_d |omega| >= pi/2) has no normalized coordinates: the
  /// result is infinite there, with the signs of the direction.
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;

  /// Projects a point in camera coordinates to continuous pixel coordinates.
  /// Returns false when the point is not in front of the camera (z <= 0).
  bool project(const Eigen::Vector3d& x_cam, Eigen::Vector2d& pixel) const;
  /// The unit viewing ray, in camera coordinates, through a continuous pixel
  /// position (the centre of pixel (c, r) is (c + 0.5, r + 0.5)). For a fisheye
  /// or FOV pixel at or beyond 90 degrees from the axis the ray has z <= 0:
  /// no point in front of the camera projects there.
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
