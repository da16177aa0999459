// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/global_normal_prior.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_global_normal_prior_test {

namespace {

using Eigen::Vector3d;

Vector3d random_direction(std::mt19937_64& rng)
{
  std::normal_distribution<double> g;
  return Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// Class 0: normals within a few degrees of +z. Class 1: all over the sphere.
struct Tight_and_spread
{
  std::vector<Vector3d> normals;
  std::vector<int> labels;
  Tight_and_spread(std::size_t n, unsigned seed)
  {
    std::mt19937_64 rng(seed);
    for (std::size_t i = 0; i < n; ++i) {
      normals.push_back((Vector3d::UnitZ() + 0.05 * random_direction(rng)).normalized());
      labels.push_back(0);
      normals.push_back(random_direction(rng));
      labels.push_back(1);
    }
  }
};

TEST(GlobalNormalPrior, TightClassPullsSimilarFacets)
{
  Tight_and_spread scene(2000, 1);
  std::vector<sml::Class_normal_statistics> stats;
  const std::size_t up = scene.normals.size();
  scene.normals.push_back(Vector3d::UnitZ());
  scene.normals.push_back(Vector3d(std::sin(0.1), 0, std::cos(0.1))); // 6 degrees off
  scene.normals.push_back(Vector3d::UnitX());
  scene.normals.push_back(Vector3d::Zero());
  scene.labels.insert(scene.labels.end(), 4, -1);
  const auto c = sml::global_normal_prior(scene.normals, scene.labels, 2, sml::Global_prior_options(), &stats);
  ASSERT_EQ(stats.size(), 2u);
  EXPECT_TRUE(stats[0].informative);
  EXPECT_FALSE(stats[1].informative);
  EXPECT_GT(stats[0].mean_direction.z(), 0.999);
  EXPECT_LT(stats[0].angular_deviation, 0.1);
  EXPECT_GT(stats[1].angular_deviation, 1.2);
  const auto at = [&](std::size_t f, int l) { return c[f * 2 + l]; };
  EXPECT_LT(at(up, 0), 0.05f); // close to the tight class's mean: nearly free
  EXPECT_GT(at(up, 1), 3.0f);
  EXPECT_LT(at(up + 1, 0), at(up + 1, 1));
  EXPECT_LT(at(up + 2, 1), at(up + 2, 0)); // far from it: the spread class is the better explanation
  EXPECT_EQ(at(up + 3, 0), 0.0f);
  EXPECT_EQ(at(up + 3, 1), 0.0f);
  for (float v : c) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, float(-std::log(1e-3)) + 1e-6f);
  }
}

TEST(GlobalNormalPrior, SpreadClassesExpressNoPreference)
{
  // Class 0 split between two opposite walls (mean resultant ~0), class 1 uniform.
  std::mt19937_64 rng(2);
  std::vector<Vector3d> normals;
  std::vector<int> labels;
  for (int i = 0; i < 1000; ++i) {
    normals.push_back(i % 2 ? Vector3d(1, 0, 0) : Vector3d(-1, 0, 0));
    labels.push_back(0);
    normals.push_back(random_direction(rng));
    labels.push_back(1);
  }
  std::vector<sml::Class_normal_statistics> stats;
  const auto c = sml::global_normal_prior(normals, labels, 2, sml::Global_prior_options(), &stats);
  EXPECT_FALSE(stats[0].informative);
  EXPECT_FALSE(stats[1].informative);
  for (float v : c) EXPECT_FLOAT_EQ(v, float(std::log(2.0)));
  // The same split class, with a threshold that admits it, still has only a weak pull.
  sml::Global_prior_options loose;
  loose.max_angular_deviation = 1.5;
  const auto s = sml::class_normal_statistics(normals, labels, 2, loose);
  EXPECT_LT(s[0].concentration, 0.2);
}

TEST(GlobalNormalPrior, AbsentClassAndWeights)
{
  std::vector<Vector3d> normals = {Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::UnitZ()};
  std::vector<int> labels = {0, 0, -1};
  // Unweighted, class 0 is split between +z and +x (R = 0.707); weighted 99:1 it is tight on +z.
  const auto plain = sml::class_normal_statistics(normals, labels, 2);
  const auto weighted = sml::class_normal_statistics(normals, labels, 2, sml::Global_prior_options(), {99.0, 1.0, 5.0});
  EXPECT_NEAR(plain[0].mean_resultant_length, std::sqrt(0.5), 1e-12);
  EXPECT_GT(weighted[0].mean_resultant_length, 0.99);
  EXPECT_DOUBLE_EQ(weighted[0].weight, 100.0);
  EXPECT_EQ(plain[1].weight, 0.0);
  EXPECT_FALSE(plain[1].informative);
  EXPECT_THROW(sml::class_normal_statistics(normals, {0, 2, 0}, 2), std::invalid_argument);
  EXPECT_THROW(sml::class_normal_statistics(normals, labels, 2, sml::Global_prior_options(), {1.0}),
               std::invalid_argument);
}

TEST(GlobalNormalPrior, SameBytesWhateverTheThreadCount)
{
  const Tight_and_spread scene(100000, 9);
  std::vector<float> reference;
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const auto c = sml::global_normal_prior(scene.normals, scene.labels, 2);
    if (reference.empty()) { reference = c; continue; }
    ASSERT_EQ(c.size(), reference.size());
    EXPECT_EQ(0, std::memcmp(c.data(), reference.data(), c.size() * sizeof(float)));
  }
}

} // namespace

} // namespace sml_global_normal_prior_test
