// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP camera models against values worked out by hand, and the pose.
#include <sml/camera.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_camera_test {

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

// Every case projects X = (0.2, -0.1, 2): normalized u = 0.1, v = -0.05,
// r2 = u^2 + v^2 = 0.0125.
const Eigen::Vector3d X(0.2, -0.1, 2.0);

Eigen::Vector2d projected(const Camera& c, const Eigen::Vector3d& x = X)
{
  Eigen::Vector2d p;
  EXPECT_TRUE(c.project(x, p));
  return p;
}

TEST(Camera, SimplePinholeProjection)
{
  // f = 500, c = (320, 240): (500 * 0.1 + 320, 500 * -0.05 + 240) = (370, 215).
  const Camera c = make_camera(Camera_model::simple_pinhole, {500, 320, 240});
  const Eigen::Vector2d p = projected(c);
  EXPECT_DOUBLE_EQ(p.x(), 370.0);
  EXPECT_DOUBLE_EQ(p.y(), 215.0);
  EXPECT_FALSE(c.has_distortion());
  EXPECT_DOUBLE_EQ(c.fy(), 500.0);
}

TEST(Camera, PinholeProjection)
{
  // fx = 500, fy = 520: y = 520 * -0.05 + 240 = 214.
  const Camera c = make_camera(Camera_model::pinhole, {500, 520, 320, 240});
  const Eigen::Vector2d p = projected(c);
  EXPECT_DOUBLE_EQ(p.x(), 370.0);
  EXPECT_DOUBLE_EQ(p.y(), 214.0);
  EXPECT_DOUBLE_EQ(c.cx(), 320.0);
  EXPECT_DOUBLE_EQ(c.cy(), 240.0);
}

TEST(Camera, SimpleRadialProjection)
{
  // k = 0.1: factor 1 + 0.1 * 0.0125 = 1.00125; u' = 0.100125, v' = -0.0500625;
  // (500 * 0.100125 + 320, 500 * -0.0500625 + 240) = (370.0625, 214.96875).
  const Camera c = make_camera(Camera_model::simple_radial, {500, 320, 240, 0.1});
  const Eigen::Vector2d p = projected(c);
  EXPECT_NEAR(p.x(), 370.0625, 1e-10);
  EXPECT_NEAR(p.y(), 214.96875, 1e-10);
  EXPECT_TRUE(c.has_distortion());
}

TEST(Camera, RadialProjection)
{
  // k1 = 0.1, k2 = -0.05: radial = 0.1 * 0.0125 - 0.05 * 0.0125^2 = 0.0012421875;
  // u' = 0.1 * 1.0012421875 = 0.10012421875 -> x = 370.062109375;
  // v' = -0.05 * 1.0012421875 = -0.050062109375 -> y = 214.9689453125.
  const Camera c = make_camera(Camera_model::radial, {500, 320, 240, 0.1, -0.05});
  const Eigen::Vector2d p = projected(c);
  EXPECT_NEAR(p.x(), 370.062109375, 1e-10);
  EXPECT_NEAR(p.y(), 214.9689453125, 1e-10);
}

TEST(Camera, OpenCvProjection)
{
  // fx 500, fy 520, k1 0.1, k2 -0.05, p1 0.01, p2 -0.02; radial = 0.0012421875, uv = -0.005.
  // du = u radial + 2 p1 uv + p2 (r2 + 2 u^2) = 0.00012421875 - 0.0001 - 0.00065 = -0.00062578125
  // dv = v radial + 2 p2 uv + p1 (r2 + 2 v^2) = -0.000062109375 + 0.0002 + 0.000175 = 0.000312890625
  // x = 500 * 0.09937421875 + 320 = 369.687109375
  // y = 520 * -0.049687109375 + 240 = 214.162703125
  const Camera c = make_camera(Camera_model::opencv, {500, 520, 320, 240, 0.1, -0.05, 0.01, -0.02});
  const Eigen::Vector2d p = projected(c);
  EXPECT_NEAR(p.x(), 369.687109375, 1e-10);
  EXPECT_NEAR(p.y(), 214.162703125, 1e-10);
}

TEST(Camera, PointsBehindTheCameraDoNotProject)
{
  const Camera c = make_camera(Camera_model::pinhole, {500, 520, 320, 240});
  Eigen::Vector2d p;
  EXPECT_FALSE(c.project(Eigen::Vector3d(0.1, 0.1, 0.0), p));
  EXPECT_FALSE(c.project(Eigen::Vector3d(0.1, 0.1, -1.0), p));
}

std::vector<Camera> distorted_cameras()
{
  return {make_camera(Camera_model::simple_radial, {500, 320, 240, -0.2}),
          make_camera(Camera_model::radial, {500, 320, 240, 0.1, -0.05}),
          make_camera(Camera_model::opencv, {500, 520, 320, 240, -0.25, 0.07, 0.001, -0.002})};
}

TEST(Camera, UndistortInvertsDistort)
{
  for (const Camera& c : distorted_cameras())
    for (double u : {-0.6, -0.3, 0.0, 0.05, 0.4})
      for (double v : {-0.45, -0.1, 0.0, 0.2, 0.45}) {
        const Eigen::Vector2d n(u, v);
        const Eigen::Vector2d back = c.undistort(c.distort(n));
        EXPECT_NEAR(back.x(), u, 1e-10) << sml::camera_model_name(c.model);
        EXPECT_NEAR(back.y(), v, 1e-10) << sml::camera_model_name(c.model);
      }
}

TEST(Camera, RayThroughTheProjectionIsParallelToThePoint)
{
  std::vector<Camera> cameras = distorted_cameras();
  cameras.push_back(make_camera(Camera_model::pinhole, {500, 520, 320, 240}));
  for (const Camera& c : cameras)
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.2, -0.1, 2.0), Eigen::Vector3d(-3, 2, 7),
                                     Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1.5, 1.1, 3)}) {
      const Eigen::Vector3d r = c.ray(projected(c, x));
      EXPECT_NEAR(r.norm(), 1.0, 1e-12);
      EXPECT_NEAR(r.cross(x.normalized()).norm(), 0.0, 1e-9) << sml::camera_model_name(c.model);
      EXPECT_GT(r.dot(x), 0.0);
    }
  // The centre of the top-left pixel of an ideal camera with c = (0.5, 0.5)
  // is on the optical axis.
  const Camera c = make_camera(Camera_model::simple_pinhole, {100, 0.5, 0.5});
  EXPECT_NEAR((c.ray(Eigen::Vector2d(0.5, 0.5)) - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(Camera, ScaledToScalesTheIntrinsics)
{
  const Camera p = make_camera(Camera_model::opencv, {500, 520, 320, 240, 0.1, -0.05, 0.01, -0.02}, 640, 480);
  const Camera half = p.scaled_to(320, 240);
  EXPECT_EQ(half.width, 320);
  EXPECT_EQ(half.height, 240);
  const std::vector<double> expected{250, 260, 160, 120, 0.1, -0.05, 0.01, -0.02};
  ASSERT_EQ(half.params.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_DOUBLE_EQ(half.params[i], expected[i]) << i;
  // Continuous pixel coordinates scale with the image: the same point lands
  // at half the coordinates (the top-left corner (0, 0) is fixed).
  const Eigen::Vector2d a = projected(p), b = projected(half);
  EXPECT_NEAR(b.x(), 0.5 * a.x(), 1e-10);
  EXPECT_NEAR(b.y(), 0.5 * a.y(), 1e-10);

  const Camera r = make_camera(Camera_model::simple_radial, {500, 320, 240, 0.1}, 640, 480);
  const Camera quarter = r.scaled_to(160, 120);
  EXPECT_DOUBLE_EQ(quarter.params[0], 125.0);
  EXPECT_DOUBLE_EQ(quarter.params[1], 80.0);
  EXPECT_DOUBLE_EQ(quarter.params[2], 60.0);
  EXPECT_DOUBLE_EQ(quarter.params[3], 0.1);
  EXPECT_THROW(make_camera(Camera_model::pinhole, {1, 1, 0, 0}, 0, 0).scaled_to(10, 10), std::invalid_argument);
}

TEST(Camera, ModelNamesAndParameterCounts)
{
  const std::pair<const char*, int> expected[] = {
    {"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4}, {"SIMPLE_RADIAL", 4}, {"RADIAL", 5}, {"OPENCV", 8}};
  for (const auto& e : expected) {
    Camera_model m;
    ASSERT_TRUE(sml::parse_camera_model(e.first, m)) << e.first;
    EXPECT_STREQ(sml::camera_model_name(m), e.first);
    EXPECT_EQ(sml::camera_model_num_params(m), e.second);
  }
  Camera_model m;
  EXPECT_FALSE(sml::parse_camera_model("RAD_TAN_THIN_PRISM_FISHEYE", m)); // COLMAP's id 11: not supported
  EXPECT_FALSE(sml::parse_camera_model("pinhole", m));
}

void expect_matrix_near(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b)
{
  EXPECT_NEAR((a - b).cwiseAbs().maxCoeff(), 0.0, 1e-12) << a << "\n vs\n" << b;
}

TEST(Pose, FromColmapQuaternion)
{
  const double h = std::sqrt(0.5);
  Eigen::Matrix3d rz; // 90 degrees about z: q = (cos 45, 0, 0, sin 45); x -> y, y -> -x
  rz << 0, -1, 0,
        1, 0, 0,
        0, 0, 1;
  expect_matrix_near(sml::pose_from_colmap(h, 0, 0, h, Eigen::Vector3d::Zero()).R, rz);
  // Not normalized: the same rotation.
  expect_matrix_near(sml::pose_from_colmap(2 * h, 0, 0, 2 * h, Eigen::Vector3d::Zero()).R, rz);
  // 180 degrees about x: q = (0, 1, 0, 0).
  expect_matrix_near(sml::pose_from_colmap(0, 1, 0, 0, Eigen::Vector3d::Zero()).R,
                     Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
  // 120 degrees about (1, 1, 1): q = (1/2, 1/2, 1/2, 1/2) maps x -> y -> z -> x.
  Eigen::Matrix3d cyc;
  cyc << 0, 0, 1,
         1, 0, 0,
         0, 1, 0;
  const sml::Pose pose = sml::pose_from_colmap(0.5, 0.5, 0.5, 0.5, Eigen::Vector3d(1, 2, 3));
  expect_matrix_near(pose.R, cyc);
  // x_cam = R X + t, and the centre maps to the camera origin.
  EXPECT_NEAR((pose.to_camera(Eigen::Vector3d(1, 0, 0)) - Eigen::Vector3d(1, 3, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(pose.to_camera(pose.center()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pose.center() - Eigen::Vector3d(-2, -3, -1)).norm(), 0.0, 1e-12);
  // Recentring: X' = X - o sees the same camera coordinates.
  const Eigen::Vector3d o(100, -50, 7), Xw(101, -48, 10);
  EXPECT_NEAR((pose.recentred(o).to_camera(Xw - o) - pose.to_camera(Xw)).norm(), 0.0, 1e-12);
}

} // namespace

} // namespace sml_camera_test
