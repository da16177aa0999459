// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/robust_normal_prior.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_robust_normal_prior_test {

namespace {

using sml::Local_prior_options;
using sml::Robust_prior_options;
using Eigen::Vector3d;

constexpr int L = 2;

// Faces with their data costs, built from the normalised probabilities of the two classes.
struct Faces
{
  std::vector<Vector3d> normals, centroids;
  std::vector<int> labels;
  std::vector<float> data;

  void add(const Vector3d& n, const Vector3d& c, int label, double p0)
  {
    normals.push_back(n);
    centroids.push_back(c);
    labels.push_back(label);
    data.push_back(float(-std::log(p0)));
    data.push_back(float(-std::log(1.0 - p0)));
  }
  void add_many(int count, const Vector3d& n, const Vector3d& c, int label, double p0)
  {
    for (int i = 0; i < count; ++i) add(n, c + Vector3d(1e-3 * i, 0, 0), label, p0);
  }
};

float cost(const std::vector<float>& costs, std::size_t face, int label) { return costs[face * L + label]; }

TEST(Robust_face_weights, margin_of_the_normalised_data_term)
{
  // p = (0.7, 0.2, 0.1): margin 0.5; uniform: 0; unlabeled: 0
  const std::vector<float> costs = {float(-std::log(0.7)), float(-std::log(0.2)), float(-std::log(0.1)),
                                    1.0f, 1.0f, 1.0f,
                                    float(-std::log(0.7)), float(-std::log(0.2)), float(-std::log(0.1))};
  Robust_prior_options o;
  o.confidence_exponent = 1.0;
  std::vector<double> w = sml::robust_face_weights(costs, {0, 2, -1}, 3, o);
  EXPECT_NEAR(w[0], 0.5, 1e-6);
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_EQ(w[2], 0.0);
  o.confidence_exponent = 2.0;
  w = sml::robust_face_weights(costs, {0, 2, -1}, 3, o);
  EXPECT_NEAR(w[0], 0.25, 1e-6);
  o.confidence_exponent = 0.0; // the paper's counts
  w = sml::robust_face_weights(costs, {0, 2, -1}, 3, o);
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[1], 1.0);
  EXPECT_EQ(w[2], 0.0);
  o.require_agreement = true; // face 1's coarse label 2 is not its data argmin (0 on ties)
  w = sml::robust_face_weights(costs, {1, 2, -1}, 3, o);
  EXPECT_EQ(w[0], 0.0);
  EXPECT_EQ(w[1], 0.0);
  w = sml::robust_face_weights(costs, {0, 0, -1}, 3, o);
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[1], 1.0);
}

// One cell. Class 0: one confident upward facet. Class 1: five upward facets it
// won only by smoothing (data barely prefers it), plus confident vertical ones.
// Counting every facet 1 (the paper), "up" belongs to class 1; weighted by
// confidence, to class 0.
TEST(Robust_normal_prior, a_confident_facet_outweighs_unconfident_ones)
{
  Faces s;
  const Vector3d c(0, 0, 0);
  s.add(Vector3d::UnitZ(), c, 0, 0.99);
  s.add_many(5, Vector3d::UnitZ(), c, 1, 0.48);
  s.add_many(20, Vector3d::UnitX(), c, 1, 0.01);
  s.add_many(20, Vector3d::UnitX(), c, 0, 0.99); // class 0 also has vertical facets, so both classes are frequent
  Local_prior_options local;
  local.cell_size = 10.0;
  Robust_prior_options robust;
  robust.pseudo_count = 0.0;

  robust.confidence_exponent = 0.0;
  const std::vector<float> paper = sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, local, robust);
  EXPECT_LT(cost(paper, 0, 1), cost(paper, 0, 0));
  robust.confidence_exponent = 1.0;
  const std::vector<float> weighted =
    sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, local, robust);
  EXPECT_LT(cost(weighted, 0, 0), cost(weighted, 0, 1));
}

TEST(Robust_normal_prior, without_weights_and_blending_it_is_the_local_prior)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Faces s;
  for (int i = 0; i < 3000; ++i)
    s.add(Vector3d(u(rng), u(rng), u(rng)), Vector3d(10 * u(rng), 10 * u(rng), 3 * u(rng)), i % 7 == 0 ? -1 : int(i % 3 == 0),
          0.5 + 0.49 * u(rng));
  Local_prior_options local;
  local.cell_fraction = 0.3;
  Robust_prior_options robust;
  robust.confidence_exponent = 0.0;
  robust.pseudo_count = 0.0;
  for (auto norm : {sml::Histogram_normalization::per_cell, sml::Histogram_normalization::per_class}) {
    local.normalization = norm;
    const std::vector<float> a = sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, local, robust);
    const std::vector<float> b = sml::local_normal_prior(s.normals, s.centroids, s.labels, L, local);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-4) << i;
  }
}

// Cell A (x < 10) holds only class 0; class 1 is horizontal (walls) in cell B.
// The local prior gives class 1 the floor in A whatever the orientation; the
// blended prior gives it the scene's orientations, cheaper for a wall than for a floor.
TEST(Robust_normal_prior, a_class_absent_from_the_cell_gets_the_scene_orientations)
{
  Faces s;
  s.add_many(30, Vector3d::UnitZ(), Vector3d(1, 1, 1), 0, 0.95);
  s.add(Vector3d::UnitX(), Vector3d(2, 1, 1), 0, 0.95);
  s.add(Vector3d::UnitZ(), Vector3d(3, 1, 1), 0, 0.95);
  s.add_many(30, Vector3d::UnitX(), Vector3d(15, 1, 1), 1, 0.05);
  s.add_many(30, Vector3d::UnitZ(), Vector3d(16, 1, 1), 0, 0.95);
  Local_prior_options local;
  local.cell_size = 10.0;
  Robust_prior_options robust;
  robust.pseudo_count = 0.0;
  const float cap = float(-std::log(local.epsilon));
  const std::vector<float> hard = sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, local, robust);
  EXPECT_FLOAT_EQ(cost(hard, 30, 1), cap);
  EXPECT_FLOAT_EQ(cost(hard, 31, 1), cap);
  robust.pseudo_count = 20.0;
  for (bool multiscale : {false, true}) {
    robust.multiscale = multiscale;
    const std::vector<float> soft = sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, local, robust);
    EXPECT_LT(cost(soft, 30, 1), cap);               // a wall in A may be class 1
    EXPECT_LT(cost(soft, 30, 1), cost(soft, 31, 1)); // more than a floor in A
    EXPECT_LT(cost(soft, 31, 0), cost(soft, 31, 1)); // and the floor stays class 0
  }
}

TEST(Robust_normal_prior, same_bytes_for_any_thread_count)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Faces s;
  for (int i = 0; i < 60000; ++i)
    s.add(Vector3d(u(rng), u(rng), u(rng)), Vector3d(50 * u(rng), 50 * u(rng), 10 * u(rng)), int(u(rng) > 0.2),
          0.5 + 0.5 * u(rng));
  s.normals[5] = Vector3d::Zero();
  std::vector<std::vector<float>> runs;
  for (int threads : {1, 2, 4}) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    runs.push_back(sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L));
  }
  for (std::size_t r = 1; r < runs.size(); ++r) {
    ASSERT_EQ(runs[r].size(), runs[0].size());
    EXPECT_EQ(0, std::memcmp(runs[r].data(), runs[0].data(), runs[0].size() * sizeof(float)));
  }
  EXPECT_EQ(runs[0][5 * L], 0.0f);
  EXPECT_EQ(runs[0][5 * L + 1], 0.0f);
}

TEST(Robust_normal_prior, rejects_bad_input)
{
  Faces s;
  s.add(Vector3d::UnitZ(), Vector3d::Zero(), 0, 0.9);
  std::vector<float> short_data(1, 0.0f);
  EXPECT_THROW(sml::robust_normal_prior(s.normals, s.centroids, s.labels, short_data, L), std::invalid_argument);
  EXPECT_THROW(sml::robust_normal_prior(s.normals, s.centroids, {2}, s.data, L), std::invalid_argument);
  Robust_prior_options bad;
  bad.pseudo_count = -1.0;
  EXPECT_THROW(sml::robust_normal_prior(s.normals, s.centroids, s.labels, s.data, L, Local_prior_options(), bad),
               std::invalid_argument);
  bad = Robust_prior_options();
  bad.confidence_exponent = std::nan("");
  EXPECT_THROW(sml::robust_face_weights(s.data, s.labels, L, bad), std::invalid_argument);
}

} // namespace

} // namespace sml_robust_normal_prior_test
