// SPDX-License-Identifier: GPL-3.0-or-later
// The up direction from the cameras and the priors' scene frame (scene_frame.h).
#include <sml/priors/local_normal_prior.h>
#include <sml/priors/scene_frame.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_scene_frame_test {

namespace {

using Eigen::Vector3d;

/// A view at heading `heading` (radians about `up`), pitched down by `pitch`
/// and rolled by `roll` about its optical axis, COLMAP axes (x right, y down, z forward).
sml::View view(const Vector3d& up, const Vector3d& north, double heading, double pitch, double roll = 0.0)
{
  const Vector3d east = up.cross(north);
  const Vector3d horizontal = std::cos(heading) * north + std::sin(heading) * east;
  const Vector3d forward = (std::cos(pitch) * horizontal - std::sin(pitch) * up).normalized();
  Vector3d right = horizontal.cross(up).normalized();  // level: horizontal whatever the pitch (also straight down)
  Vector3d down = forward.cross(right);
  const Eigen::AngleAxisd r(roll, forward);
  right = r * right;
  down = r * down;
  sml::View v;
  v.pose.R.row(0) = right.transpose();
  v.pose.R.row(1) = down.transpose();
  v.pose.R.row(2) = forward.transpose();
  return v;
}

const Vector3d y_down_up(0.0, -1.0, 0.0), y_down_north(0.0, 0.0, 1.0);

TEST(Up_estimate, UprightViewsGiveUpWhateverTheirPitch)
{
  std::vector<sml::View> views;
  for (int i = 0; i < 8; ++i) views.push_back(view(y_down_up, y_down_north, 0.7 * i, i % 4 == 2 ? 0.9 : 0.05 * i));
  const sml::Up_estimate e = sml::estimate_up_from_views(views);
  EXPECT_TRUE(e.trusted) << e.note;
  EXPECT_EQ(e.source, sml::Up_source::cameras);
  EXPECT_LT((e.up - y_down_up).norm(), 1e-9);
  EXPECT_EQ(e.views, 8u);
  EXPECT_EQ(e.inliers, 8u);
  EXPECT_LT(e.median_roll, 1e-6);
  EXPECT_GT(e.max_angle, 45.0);  // the drone views' image-ups lean by their pitch
}

TEST(Up_estimate, PortraitMinorityIsDroppedAndReported)
{
  std::vector<sml::View> views;
  for (int i = 0; i < 6; ++i) views.push_back(view(y_down_up, y_down_north, 0.5 * i, 0.1, 0.01 * (i % 3 - 1)));
  views.push_back(view(y_down_up, y_down_north, 1.0, 0.1, M_PI / 2));
  views.push_back(view(y_down_up, y_down_north, 2.0, 0.0, -M_PI / 2));
  const sml::Up_estimate e = sml::estimate_up_from_views(views);
  EXPECT_TRUE(e.trusted) << e.note;
  EXPECT_EQ(e.inliers, 6u);
  EXPECT_LT(std::acos(std::min(1.0, e.up.dot(y_down_up))), 0.02);
  EXPECT_GT(e.max_roll, 80.0);
}

TEST(Up_estimate, InconsistentViewsFallBackToPlusZ)
{
  std::vector<sml::View> views;
  for (int i = 0; i < 6; ++i) views.push_back(view(y_down_up, y_down_north, 0.9 * i, 0.1, (i % 2 ? 1 : -1) * 0.8));
  const sml::Up_estimate e = sml::estimate_up_from_views(views);
  EXPECT_FALSE(e.trusted);
  EXPECT_EQ(e.source, sml::Up_source::fallback);
  EXPECT_EQ(e.up, Vector3d::UnitZ());
  EXPECT_FALSE(e.note.empty());
  EXPECT_STREQ(sml::up_source_word(e.source), "default");
}

TEST(Up_estimate, NadirSurveyUsesTheOpticalAxes)
{
  // A drone looking straight down, flying lines of alternating heading and turning between them:
  // its image-ups are horizontal, its right axes too.
  const Vector3d up = Vector3d(0.2, 0.1, -1.0).normalized(), north = up.unitOrthogonal();
  std::vector<sml::View> views;
  for (int i = 0; i < 10; ++i) views.push_back(view(up, north, (i % 2 ? M_PI : 0.0) + 0.3 * (i / 3), M_PI / 2));
  const sml::Up_estimate e = sml::estimate_up_from_views(views);
  EXPECT_TRUE(e.trusted) << e.note;
  EXPECT_LT((e.up - up).norm(), 1e-9);
  EXPECT_NEAR(e.median_angle, 90.0, 1e-6);
}

TEST(Up_estimate, OneViewOrNoneIsNotTrusted)
{
  EXPECT_FALSE(sml::estimate_up_from_views({}).trusted);
  EXPECT_FALSE(sml::estimate_up_from_views({view(y_down_up, y_down_north, 0.0, 0.0)}).trusted);
  const sml::Up_estimate user = sml::labeling_up(Vector3d(0, 0, -2), nullptr);
  EXPECT_EQ(user.source, sml::Up_source::user);
  EXPECT_EQ(user.up, Vector3d(0, 0, -1));
}

/// Walls of a block turned by `yaw` about z, a ground, in a frame turned by Q.
struct Toy
{
  std::vector<Vector3d> normals, centroids;
  std::vector<double> areas;
};

Toy toy_scene(const Eigen::Matrix3d& Q, const Vector3d& b)
{
  Toy t;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double yaw = 0.3;
  const Vector3d w1(std::cos(yaw), std::sin(yaw), 0.0), w2(-std::sin(yaw), std::cos(yaw), 0.0);
  for (int i = 0; i < 4000; ++i) {
    Vector3d n, c;
    switch (i % 5) {
      case 0: n = w1; c = 12.0 * w1 + 3.0 * u(rng) * w2 + Vector3d(0, 0, 4 + 3 * u(rng)); break;
      case 1: n = -w1; c = -8.0 * w1 + 3.0 * u(rng) * w2 + Vector3d(0, 0, 4 + 3 * u(rng)); break;
      case 2: n = w2; c = 3.0 * w2 + 10.0 * u(rng) * w1 + Vector3d(0, 0, 4 + 3 * u(rng)); break;
      case 3: n = -w2; c = -3.0 * w2 + 10.0 * u(rng) * w1 + Vector3d(0, 0, 4 + 3 * u(rng)); break;
      default: n = Vector3d(0.05 * u(rng), 0.05 * u(rng), 1.0).normalized(); c = Vector3d(14 * u(rng), 9 * u(rng), 0.0);
    }
    t.normals.push_back(Q * n);
    t.centroids.push_back(Q * c + b);
    t.areas.push_back(1.0 + 0.5 * u(rng));
  }
  return t;
}

TEST(Scene_frame, FollowsTheWallsAndTurnsWithTheScene)
{
  const Toy t = toy_scene(Eigen::Matrix3d::Identity(), Vector3d::Zero());
  const sml::Scene_frame f = sml::scene_frame(t.normals, t.centroids, t.areas, Vector3d::UnitZ());
  EXPECT_EQ(f.reference, "walls");
  EXPECT_GT(f.wall_alignment, 0.99);
  // e1 is a wall normal: the long axis of the block (w1, its walls 20 apart), on the skewed side.
  EXPECT_NEAR(std::abs(f.e1.dot(Vector3d(std::cos(0.3), std::sin(0.3), 0.0))), 1.0, 1e-12);
  EXPECT_NEAR(f.e1.cross(f.e2).dot(f.up), 1.0, 1e-12);
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    const Eigen::Matrix3d Q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    const Toy r = toy_scene(Q, Vector3d(100.0, -20.0, 3.0));
    const sml::Scene_frame fr = sml::scene_frame(r.normals, r.centroids, r.areas, Q * Vector3d::UnitZ());
    EXPECT_LT((fr.e1 - Q * f.e1).norm(), 1e-9) << seed;
    EXPECT_LT((fr.up - Q * f.up).norm(), 1e-12) << seed;
  }
}

TEST(Scene_frame, LocalPriorCostsDoNotDependOnTheFrame)
{
  const Toy t = toy_scene(Eigen::Matrix3d::Identity(), Vector3d::Zero());
  std::vector<int> labels(t.normals.size());
  for (std::size_t f = 0; f < labels.size(); ++f) labels[f] = f % 5 == 4 ? 0 : int(1 + f % 2);
  sml::Local_prior_options o;
  o.cell_size = 4.0;
  o.frame = sml::scene_frame(t.normals, t.centroids, t.areas, Vector3d::UnitZ());
  const std::vector<float> reference = sml::local_normal_prior(t.normals, t.centroids, labels, 3, o);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Toy r = toy_scene(Q, Vector3d(7.0, 8.0, -9.0));
  o.frame = sml::scene_frame(r.normals, r.centroids, r.areas, Q * Vector3d::UnitZ());
  const std::vector<float> turned = sml::local_normal_prior(r.normals, r.centroids, labels, 3, o);
  ASSERT_EQ(turned.size(), reference.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < turned.size(); ++i) different += std::abs(turned[i] - reference[i]) > 1e-4f ? 1 : 0;
  EXPECT_EQ(different, 0u);
  // Without the frame, the file's axes: the same scene turned gives other costs.
  sml::Local_prior_options axes = o;
  axes.frame.reset();
  const std::vector<float> a = sml::local_normal_prior(t.normals, t.centroids, labels, 3, axes);
  const std::vector<float> b = sml::local_normal_prior(r.normals, r.centroids, labels, 3, axes);
  std::size_t differ_without = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ_without += std::abs(a[i] - b[i]) > 1e-4f ? 1 : 0;
  EXPECT_GT(differ_without, 0u);
}

} // namespace

} // namespace sml_scene_frame_test
