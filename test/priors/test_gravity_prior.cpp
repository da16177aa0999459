// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/gravity_prior.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_gravity_prior_test {

namespace {

using Eigen::Vector3d;
using sml::Class_orientation;

TEST(GravityPrior, GroundPrefersUpWallPrefersHorizontalOtherIndifferent)
{
  const std::vector<Class_orientation> classes = {Class_orientation::up, Class_orientation::horizontal,
                                                  Class_orientation::none, Class_orientation::down};
  const std::vector<Vector3d> normals = {Vector3d::UnitZ(), Vector3d(2, 0, 0), -Vector3d::UnitZ(),
                                         Vector3d(1, 0, 1), Vector3d::Zero()};
  const std::vector<float> c = sml::gravity_prior(normals, classes);
  ASSERT_EQ(c.size(), normals.size() * 4);
  const auto at = [&](std::size_t f, int l) { return c[f * 4 + l]; };
  // A facet facing up: ground free, wall fully penalised.
  EXPECT_FLOAT_EQ(at(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(at(0, 1), 1.0f);
  EXPECT_FLOAT_EQ(at(0, 3), 1.0f);
  // A vertical facet (normal along +x, not unit): wall free, ground half.
  EXPECT_FLOAT_EQ(at(1, 1), 0.0f);
  EXPECT_FLOAT_EQ(at(1, 0), 0.5f);
  // Facing down: the "down" class is free, ground pays the most.
  EXPECT_FLOAT_EQ(at(2, 0), 1.0f);
  EXPECT_FLOAT_EQ(at(2, 3), 0.0f);
  // 45 degrees: in between.
  EXPECT_NEAR(at(3, 0), 0.5 * (1 - std::sqrt(0.5)), 1e-6);
  EXPECT_NEAR(at(3, 1), std::sqrt(0.5), 1e-6);
  for (std::size_t f = 0; f < normals.size(); ++f) EXPECT_EQ(at(f, 2), 0.0f); // none: indifferent
  for (int l = 0; l < 4; ++l) EXPECT_EQ(at(4, l), 0.0f);                       // no normal: nothing
}

TEST(GravityPrior, FollowsTheGivenUpVector)
{
  const std::vector<Class_orientation> classes = {Class_orientation::up, Class_orientation::horizontal};
  const std::vector<Vector3d> normals = {Vector3d::UnitY(), Vector3d::UnitZ()};
  const std::vector<float> c = sml::gravity_prior(normals, classes, Vector3d(0, 5, 0));
  EXPECT_FLOAT_EQ(c[0], 0.0f); // +y is up now
  EXPECT_FLOAT_EQ(c[1], 1.0f);
  EXPECT_FLOAT_EQ(c[2], 0.5f); // +z is horizontal now
  EXPECT_FLOAT_EQ(c[3], 0.0f);
  EXPECT_THROW(sml::gravity_prior(normals, classes, Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(sml::gravity_prior(normals, {}), std::invalid_argument);
}

TEST(GravityPrior, ClassOrientationsFromClassesTxt)
{
  EXPECT_EQ(sml::default_class_orientation("Ground"), Class_orientation::up);
  EXPECT_EQ(sml::default_class_orientation("wall"), Class_orientation::horizontal);
  EXPECT_EQ(sml::default_class_orientation("vegetation"), Class_orientation::none);
  std::vector<sml::Class_info> classes(3);
  classes[0].name = "ground";
  classes[1].name = "wall";
  classes[1].orientation = Class_orientation::none; // the 6th column wins over the name
  classes[2].name = "roof";
  classes[2].orientation = Class_orientation::up;
  const auto o = sml::class_orientations(classes);
  EXPECT_EQ(o, (std::vector<Class_orientation>{Class_orientation::up, Class_orientation::none, Class_orientation::up}));
}

} // namespace

} // namespace sml_gravity_prior_test
