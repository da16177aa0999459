// SPDX-License-Identifier: GPL-3.0-or-later
// Every COLMAP camera model sml reads: the projection against COLMAP's
// formulas (src/colmap/sensor/models.h, doc/cameras.rst) written out plainly
// here, the inverse (undistort, ray) against the projection, the parameter
// layout (focal lengths, principal point, scaling), and the ids and names.
#include <sml/camera.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_camera_models_test {

namespace {

using sml::Camera;
using sml::Camera_model;

Camera make_camera(Camera_model model, std::vector<double> params, int width = 640, int height = 480)
{
  Camera c;
  c.model = model;
  c.width = width;
  c.height = height;
  c.params = std::move(params);
  return c;
}

using Formula = std::function<Eigen::Vector2d(const std::vector<double>&, const Eigen::Vector3d&)>;

// The formulas, in COLMAP's words. u = x/z, v = y/z, r^2 = u^2 + v^2; the
// fisheye models work on the angle from the axis, theta = atan2(|(x, y)|, z),
// and on the equidistant point theta * (x, y) / |(x, y)|.
Eigen::Vector2d pinhole_like(double fx, double fy, double cx, double cy, double ud, double vd)
{
  return {fx * ud + cx, fy * vd + cy};
}

Eigen::Vector2d simple_pinhole(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  return pinhole_like(p[0], p[0], p[1], p[2], X.x() / X.z(), X.y() / X.z());
}

Eigen::Vector2d pinhole(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  return pinhole_like(p[0], p[1], p[2], p[3], X.x() / X.z(), X.y() / X.z());
}

Eigen::Vector2d simple_radial(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double u = X.x() / X.z(), v = X.y() / X.z(), r2 = u * u + v * v;
  return pinhole_like(p[0], p[0], p[1], p[2], u * (1 + p[3] * r2), v * (1 + p[3] * r2));
}

Eigen::Vector2d radial(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double u = X.x() / X.z(), v = X.y() / X.z(), r2 = u * u + v * v;
  const double s = 1 + p[3] * r2 + p[4] * r2 * r2;
  return pinhole_like(p[0], p[0], p[1], p[2], u * s, v * s);
}

Eigen::Vector2d opencv(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
  const double u = X.x() / X.z(), v = X.y() / X.z(), r2 = u * u + v * v;
  const double s = 1 + k1 * r2 + k2 * r2 * r2;
  return pinhole_like(p[0], p[1], p[2], p[3], u * s + 2 * p1 * u * v + p2 * (r2 + 2 * u * u),
                      v * s + 2 * p2 * u * v + p1 * (r2 + 2 * v * v));
}

Eigen::Vector2d full_opencv(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8], k4 = p[9], k5 = p[10], k6 = p[11];
  const double u = X.x() / X.z(), v = X.y() / X.z(), r2 = u * u + v * v;
  const double s = (1 + k1 * r2 + k2 * std::pow(r2, 2) + k3 * std::pow(r2, 3)) /
                   (1 + k4 * r2 + k5 * std::pow(r2, 2) + k6 * std::pow(r2, 3));
  return pinhole_like(p[0], p[1], p[2], p[3], u * s + 2 * p1 * u * v + p2 * (r2 + 2 * u * u),
                      v * s + 2 * p2 * u * v + p1 * (r2 + 2 * v * v));
}

// theta and the unit direction of (x, y) (zero on the axis).
double angle_from_axis(const Eigen::Vector3d& X, Eigen::Vector2d& direction)
{
  const double rho = std::hypot(X.x(), X.y());
  direction = rho > 0 ? Eigen::Vector2d(X.x() / rho, X.y() / rho) : Eigen::Vector2d::Zero();
  return std::atan2(rho, X.z());
}

// theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
// along the direction of (x, y): OpenCV's fisheye (Kannala-Brandt).
Eigen::Vector2d opencv_fisheye(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  Eigen::Vector2d e;
  const double t = angle_from_axis(X, e);
  const double td = t * (1 + p[4] * std::pow(t, 2) + p[5] * std::pow(t, 4) + p[6] * std::pow(t, 6) + p[7] * std::pow(t, 8));
  return pinhole_like(p[0], p[1], p[2], p[3], td * e.x(), td * e.y());
}

Eigen::Vector2d simple_radial_fisheye(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  Eigen::Vector2d e;
  const double t = angle_from_axis(X, e);
  const double td = t * (1 + p[3] * t * t);
  return pinhole_like(p[0], p[0], p[1], p[2], td * e.x(), td * e.y());
}

Eigen::Vector2d radial_fisheye(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  Eigen::Vector2d e;
  const double t = angle_from_axis(X, e);
  const double td = t * (1 + p[3] * t * t + p[4] * std::pow(t, 4));
  return pinhole_like(p[0], p[0], p[1], p[2], td * e.x(), td * e.y());
}

// Weng et al.'s radial, tangential and thin-prism terms on the equidistant
// point (a, b) = theta * direction, whose squared radius is theta^2.
Eigen::Vector2d thin_prism_fisheye(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8], k4 = p[9], sx1 = p[10], sy1 = p[11];
  Eigen::Vector2d e;
  const double t = angle_from_axis(X, e);
  const double a = t * e.x(), b = t * e.y(), r2 = t * t;
  const double s = 1 + k1 * r2 + k2 * std::pow(r2, 2) + k3 * std::pow(r2, 3) + k4 * std::pow(r2, 4);
  const double ad = a * s + 2 * p1 * a * b + p2 * (r2 + 2 * a * a) + sx1 * r2;
  const double bd = b * s + 2 * p2 * a * b + p1 * (r2 + 2 * b * b) + sy1 * r2;
  return pinhole_like(p[0], p[1], p[2], p[3], ad, bd);
}

// Devernay and Faugeras: r_d = atan(2 r tan(omega / 2)) / omega along (u, v).
Eigen::Vector2d fov(const std::vector<double>& p, const Eigen::Vector3d& X)
{
  const double u = X.x() / X.z(), v = X.y() / X.z(), r = std::hypot(u, v), w = p[4];
  if (r == 0) return {p[2], p[3]};
  const double rd = std::atan(2 * r * std::tan(w / 2)) / w;
  return pinhole_like(p[0], p[1], p[2], p[3], rd * u / r, rd * v / r);
}

struct Model_case
{
  Camera_model model;
  std::vector<double> params;
  Formula formula;
};

std::vector<Model_case> model_cases()
{
  return {
    {Camera_model::simple_pinhole, {500, 320, 240}, simple_pinhole},
    {Camera_model::pinhole, {500, 520, 320, 240}, pinhole},
    {Camera_model::simple_radial, {500, 320, 240, -0.1}, simple_radial},
    {Camera_model::radial, {500, 320, 240, -0.1, 0.02}, radial},
    {Camera_model::opencv, {500, 520, 320, 240, -0.2, 0.05, 0.001, -0.002}, opencv},
    {Camera_model::opencv_fisheye, {300, 310, 320, 240, 0.05, -0.01, 0.002, -0.0005}, opencv_fisheye},
    {Camera_model::full_opencv, {500, 520, 320, 240, -0.2, 0.05, 0.001, -0.002, 0.01, 0.1, -0.02, 0.005}, full_opencv},
    {Camera_model::fov, {300, 310, 320, 240, 0.9}, fov},
    {Camera_model::simple_radial_fisheye, {300, 320, 240, 0.03}, simple_radial_fisheye},
    {Camera_model::radial_fisheye, {300, 320, 240, 0.03, -0.004}, radial_fisheye},
    {Camera_model::thin_prism_fisheye, {300, 310, 320, 240, 0.05, -0.01, 0.001, -0.002, 0.002, -0.0005, 0.001, -0.0015},
     thin_prism_fisheye},
  };
}

// Near the axis, off-axis in each quadrant, far off-axis (about 60 and 75
// degrees: the edge of a fisheye image), on the axis.
const Eigen::Vector3d points[] = {{0.2, -0.1, 2.0}, {1.5, 0.9, 2.0}, {-0.7, 1.1, 1.3}, {-2.0, -1.2, 1.5},
                                  {3.0, -2.0, 1.0}, {0.0, 0.0, 1.0}, {1e-3, -2e-3, 5.0}};

void expect_relative(const Eigen::Vector2d& got, const Eigen::Vector2d& want, double tol, const std::string& what)
{
  EXPECT_LE((got - want).norm(), tol * want.norm()) << what << ": got (" << got.x() << ", " << got.y()
                                                    << "), expected (" << want.x() << ", " << want.y() << ")";
}

TEST(Camera_models, ProjectionIsColmapsFormula)
{
  for (const Model_case& m : model_cases()) {
    const Camera c = make_camera(m.model, m.params);
    for (const Eigen::Vector3d& X : points) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.project(X, px));
      expect_relative(px, m.formula(m.params, X), 1e-12,
                      std::string(sml::camera_model_name(m.model)) + " at (" + std::to_string(X.x()) + ", " +
                        std::to_string(X.y()) + ", " + std::to_string(X.z()) + ")");
    }
    // COLMAP projects only points in front of the camera.
    Eigen::Vector2d px;
    EXPECT_FALSE(c.project(Eigen::Vector3d(0.3, 0.1, 0.0), px)) << sml::camera_model_name(m.model);
    EXPECT_FALSE(c.project(Eigen::Vector3d(0.3, 0.1, -1.0), px)) << sml::camera_model_name(m.model);
  }
}

TEST(Camera_models, FovSeriesAreColmaps)
{
  // Small r (r^2 < 1e-4): COLMAP's series, 2 tan(w/2) (3 - 4 r^2 tan(w/2)^2) / (3 w),
  // which is the exact factor to O(r^4).
  const double w = 0.9, t = std::tan(w / 2);
  const Camera c = make_camera(Camera_model::fov, {300, 310, 320, 240, w});
  const Eigen::Vector3d X(0.004, -0.006, 1.0); // r^2 = 5.2e-5
  const double r2 = 0.004 * 0.004 + 0.006 * 0.006;
  const double series = 2 * t * (3 - 4 * r2 * t * t) / (3 * w);
  Eigen::Vector2d px;
  ASSERT_TRUE(c.project(X, px));
  expect_relative(px, pinhole_like(300, 310, 320, 240, 0.004 * series, -0.006 * series), 1e-12, "FOV, small r");
  expect_relative(px, fov(c.params, X), 1e-10, "FOV, small r, against the exact factor");

  // Small omega (omega^2 < 1e-4): COLMAP uses 1 - w^2/12 + w^2 r^2/3, the
  // series of the inverse factor, so it projects about w^2/6 (relatively)
  // away from the exact model; sml projects as COLMAP does.
  const double ws = 0.008;
  const Camera s = make_camera(Camera_model::fov, {300, 310, 320, 240, ws});
  const Eigen::Vector3d Y(0.9, -0.5, 1.0);
  const double y2 = 0.81 + 0.25;
  const double colmap = 1 - ws * ws / 12 + ws * ws * y2 / 3;
  ASSERT_TRUE(s.project(Y, px));
  expect_relative(px, pinhole_like(300, 310, 320, 240, 0.9 * colmap, -0.5 * colmap), 1e-12, "FOV, small omega");
  EXPECT_GT((px - fov(s.params, Y)).norm(), 1e-3) << "the exact model would differ from COLMAP's series here";
  // ... and the inverse inverts that projection.
  expect_relative(s.undistort(s.distort(Eigen::Vector2d(0.9, -0.5))), Eigen::Vector2d(0.9, -0.5), 1e-12,
                  "FOV, small omega, round trip");
  // omega = 0 is the pinhole.
  const Camera z = make_camera(Camera_model::fov, {300, 310, 320, 240, 0.0});
  EXPECT_FALSE(z.has_distortion());
  ASSERT_TRUE(z.project(Y, px));
  EXPECT_EQ(px, pinhole(z.params, Y));
}

TEST(Camera_models, FisheyeWithoutDistortionIsEquidistantNotPinhole)
{
  // COLMAP's fisheye models map the angle theta to the radius f * theta even
  // with every coefficient zero: they are never the pinhole.
  const Camera f = make_camera(Camera_model::opencv_fisheye, {300, 300, 320, 240, 0, 0, 0, 0});
  EXPECT_TRUE(f.has_distortion());
  Eigen::Vector2d px;
  ASSERT_TRUE(f.project(Eigen::Vector3d(1, 0, 1), px)); // 45 degrees
  EXPECT_NEAR(px.x(), 320 + 300 * M_PI / 4, 1e-12 * 600);
  EXPECT_NEAR(px.y(), 240, 1e-12);
  // The same as the other fisheye models with zero coefficients.
  const Camera s = make_camera(Camera_model::simple_radial_fisheye, {300, 320, 240, 0});
  const Camera r = make_camera(Camera_model::radial_fisheye, {300, 320, 240, 0, 0});
  const Camera t = make_camera(Camera_model::thin_prism_fisheye, {300, 300, 320, 240, 0, 0, 0, 0, 0, 0, 0, 0});
  for (const Eigen::Vector3d& X : points) {
    Eigen::Vector2d a, b, c, d;
    ASSERT_TRUE(f.project(X, a) && s.project(X, b) && r.project(X, c) && t.project(X, d));
    EXPECT_EQ(a, b);
    EXPECT_EQ(a, c);
    EXPECT_EQ(a, d);
  }
}

TEST(Camera_models, HasDistortionOnlyWhenTheProjectionIsNotThePinholes)
{
  for (const Model_case& m : model_cases()) {
    Camera c = make_camera(m.model, m.params);
    const std::string name = sml::camera_model_name(m.model);
    const std::size_t first = m.params[1] == 320 ? 3 : 4; // the first coefficient, after f or fx fy, cx, cy
    EXPECT_EQ(c.has_distortion(), c.params.size() > first || sml::camera_model_is_fisheye(m.model)) << name;
    // Every coefficient zero: only the fisheye models still distort.
    for (std::size_t k = first; k < c.params.size(); ++k) c.params[k] = 0.0;
    EXPECT_EQ(c.has_distortion(), sml::camera_model_is_fisheye(m.model)) << name;
    if (c.has_distortion()) continue;
    // Then the projection and the rays are the pinhole's, bit for bit.
    const Camera p = make_camera(Camera_model::pinhole, {c.fx(), c.fy(), c.cx(), c.cy()});
    for (const Eigen::Vector3d& X : points) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(c.project(X, a) && p.project(X, b));
      EXPECT_EQ(a, b) << name;
      EXPECT_EQ(c.ray(a), p.ray(a)) << name;
      EXPECT_EQ(c.undistort(a), p.undistort(a)) << name;
    }
  }
}

TEST(Camera_models, UndistortInvertsDistort)
{
  for (const Model_case& m : model_cases()) {
    const Camera c = make_camera(m.model, m.params);
    // Fisheye and FOV: up to about 70 degrees from the axis; the others up to
    // the radius where their polynomial is still monotone.
    const bool wide = sml::camera_model_is_fisheye(m.model) || m.model == Camera_model::fov;
    const double reach = wide ? 2.0 : 0.6;
    for (double u : {-1.0, -0.5, 0.0, 0.08, 0.7})
      for (double v : {-0.75, -0.2, 0.0, 0.3, 0.75}) {
        const Eigen::Vector2d n(reach * u, reach * v);
        const Eigen::Vector2d back = c.undistort(c.distort(n));
        EXPECT_LE((back - n).norm(), 1e-11 * std::max(1.0, n.norm()))
          << sml::camera_model_name(m.model) << " at (" << n.x() << ", " << n.y() << ")";
      }
  }
}

TEST(Camera_models, RayAndProjectInvertEachOther)
{
  for (const Model_case& m : model_cases()) {
    const Camera c = make_camera(m.model, m.params);
    const std::string name = sml::camera_model_name(m.model);
    // Points to rays: the ray through the projection of X is X's direction.
    for (const Eigen::Vector3d& X : points) {
      if (!sml::camera_model_is_fisheye(m.model) && m.model != Camera_model::fov && X.head<2>().norm() > 1.5 * X.z())
        continue; // beyond where a perspective polynomial is invertible
      Eigen::Vector2d px;
      ASSERT_TRUE(c.project(X, px));
      const Eigen::Vector3d r = c.ray(px);
      EXPECT_NEAR(r.norm(), 1.0, 1e-12) << name;
      EXPECT_LE(r.cross(X.normalized()).norm(), 1e-11) << name;
      EXPECT_GT(r.dot(X), 0.0) << name;
    }
    // Pixels to points: every pixel centre of a coarse grid over the image
    // projects back onto itself.
    for (int row = 0; row <= 480; row += 48)
      for (int col = 0; col <= 640; col += 64) {
        const Eigen::Vector2d px(col + 0.5, row + 0.5);
        const Eigen::Vector3d r = c.ray(px);
        ASSERT_GT(r.z(), 0.0) << name;
        Eigen::Vector2d back;
        ASSERT_TRUE(c.project(r, back));
        EXPECT_LE((back - px).norm(), 1e-8) << name << " at pixel (" << px.x() << ", " << px.y() << ")";
      }
  }
}

TEST(Camera_models, BeyondNinetyDegreesTheRayLooksBackAndUndistortIsInfinite)
{
  // An equidistant lens of f = 150 px on a 640 x 480 image: the corners are
  // 400 px from the centre, theta = 400 / 150 = 2.67 rad, behind the camera.
  const Camera f = make_camera(Camera_model::opencv_fisheye, {150, 150, 320, 240, 0, 0, 0, 0});
  const Eigen::Vector3d corner = f.ray(Eigen::Vector2d(0, 0));
  EXPECT_LT(corner.z(), 0.0);
  EXPECT_NEAR(corner.norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::acos(corner.z()), 400.0 / 150.0, 1e-9); // the angle from the axis is r / f
  EXPECT_LT(corner.x(), 0.0);
  EXPECT_LT(corner.y(), 0.0);
  const Eigen::Vector2d n = f.undistort(Eigen::Vector2d(-320.0 / 150, -240.0 / 150));
  EXPECT_TRUE(std::isinf(n.x()) && n.x() < 0 && std::isinf(n.y()) && n.y() < 0);
  // At 90 degrees exactly the ray is in the image plane's direction.
  const Eigen::Vector3d side = f.ray(Eigen::Vector2d(320 + 150 * M_PI / 2, 240));
  EXPECT_NEAR(side.z(), 0.0, 1e-12);
  EXPECT_NEAR(side.x(), 1.0, 1e-12);

  // FOV with omega = 1.2: the horizon is at r_d = pi / (2 omega) = 1.31.
  const Camera v = make_camera(Camera_model::fov, {150, 150, 320, 240, 1.2});
  EXPECT_GT(v.ray(Eigen::Vector2d(320 + 150 * 1.25, 240)).z(), 0.0);
  const Eigen::Vector3d back = v.ray(Eigen::Vector2d(0, 0));
  EXPECT_LT(back.z(), 0.0);
  EXPECT_NEAR(back.norm(), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(v.undistort(Eigen::Vector2d(-2, -1.5)).x()));
}

TEST(Camera_models, FocalLengthsPrincipalPointAndScaling)
{
  for (const Model_case& m : model_cases()) {
    const Camera c = make_camera(m.model, m.params);
    const bool one_focal = m.params[1] == 320; // f, cx, cy, ... in these cases
    EXPECT_EQ(c.fx(), m.params[0]);
    EXPECT_EQ(c.fy(), one_focal ? m.params[0] : m.params[1]);
    EXPECT_EQ(c.cx(), 320);
    EXPECT_EQ(c.cy(), 240);
    // Half the size: focal lengths and principal point halved, coefficients
    // kept, and a point lands at half its pixel coordinates.
    const Camera h = c.scaled_to(320, 240);
    EXPECT_EQ(h.fx(), 0.5 * c.fx());
    EXPECT_EQ(h.fy(), 0.5 * c.fy());
    EXPECT_EQ(h.cx(), 160);
    EXPECT_EQ(h.cy(), 120);
    for (std::size_t k = one_focal ? 3 : 4; k < c.params.size(); ++k) EXPECT_EQ(h.params[k], c.params[k]);
    for (const Eigen::Vector3d& X : points) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(c.project(X, a) && h.project(X, b));
      expect_relative(b, 0.5 * a, 1e-14, std::string(sml::camera_model_name(m.model)) + ", scaled");
    }
  }
}

TEST(Camera_models, IdsNamesAndParameterNamesAreColmaps)
{
  // COLMAP's ids (CameraModelId) and names, and the parameter counts of
  // COLMAP's parameter lists.
  const struct
  {
    int id;
    const char* name;
    const char* params;
  } expected[] = {
    {0, "SIMPLE_PINHOLE", "f, cx, cy"},
    {1, "PINHOLE", "fx, fy, cx, cy"},
    {2, "SIMPLE_RADIAL", "f, cx, cy, k"},
    {3, "RADIAL", "f, cx, cy, k1, k2"},
    {4, "OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2"},
    {5, "OPENCV_FISHEYE", "fx, fy, cx, cy, k1, k2, k3, k4"},
    {6, "FULL_OPENCV", "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
    {7, "FOV", "fx, fy, cx, cy, omega"},
    {8, "SIMPLE_RADIAL_FISHEYE", "f, cx, cy, k"},
    {9, "RADIAL_FISHEYE", "f, cx, cy, k1, k2"},
    {10, "THIN_PRISM_FISHEYE", "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1"},
  };
  ASSERT_EQ(sml::camera_models().size(), std::size(expected));
  for (const auto& e : expected) {
    Camera_model m;
    ASSERT_TRUE(sml::camera_model_from_id(e.id, m)) << e.id;
    EXPECT_EQ(sml::camera_model_id(m), e.id);
    EXPECT_STREQ(sml::camera_model_name(m), e.name);
    Camera_model by_name;
    ASSERT_TRUE(sml::parse_camera_model(e.name, by_name));
    EXPECT_EQ(by_name, m);
    EXPECT_STREQ(sml::camera_model_params_info(m), e.params);
    const std::string list = e.params;
    EXPECT_EQ(sml::camera_model_num_params(m), 1 + int(std::count(list.begin(), list.end(), ',')));
    EXPECT_EQ(sml::camera_models()[std::size_t(e.id)], m);
  }
  Camera_model m;
  EXPECT_FALSE(sml::camera_model_from_id(-1, m));
  EXPECT_FALSE(sml::camera_model_from_id(11, m)); // RAD_TAN_THIN_PRISM_FISHEYE and later: not read
  EXPECT_FALSE(sml::parse_camera_model("SIMPLE_FISHEYE", m));
  EXPECT_EQ(sml::camera_model_list(), "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, "
                                      "FULL_OPENCV, FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE or THIN_PRISM_FISHEYE");
  EXPECT_EQ(sml::camera_model_list(true).substr(0, 36), "0 SIMPLE_PINHOLE, 1 PINHOLE, 2 SIMPL");
}

TEST(Camera_models, ParameterProblems)
{
  EXPECT_EQ(sml::camera_params_problem(Camera_model::fov, {300, 310, 320, 240, 0.9}), "");
  EXPECT_EQ(sml::camera_params_problem(Camera_model::fov, {300, 310, 320, 240, -0.9}), "");
  int at = -1;
  EXPECT_NE(sml::camera_params_problem(Camera_model::fov, {300, 310, 320, 240, 3.5}, &at).find("FOV omega"),
            std::string::npos);
  EXPECT_EQ(at, 4);
  EXPECT_NE(sml::camera_params_problem(Camera_model::radial_fisheye, {0, 320, 240, 0, 0}, &at).find("focal"),
            std::string::npos);
  EXPECT_EQ(at, 0);
  EXPECT_NE(sml::camera_params_problem(Camera_model::thin_prism_fisheye, {300, -1, 320, 240, 0, 0, 0, 0, 0, 0, 0, 0}, &at)
              .find("focal"),
            std::string::npos);
  EXPECT_EQ(at, 1);
}

} // namespace

} // namespace sml_camera_models_test
