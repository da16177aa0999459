// SPDX-License-Identifier: GPL-3.0-or-later
// From evidence to costs and labels: data_costs, class_posteriors, and the
// argmax rule for unseen faces (nearest seen neighbour, smallest label on
// ties, the majority of the seen faces for a component no view sees).
#include "data_term/layered_quads.h"
#include "io/io_test_util.h"

#include <sml/data_term.h>
#include <sml/io/likelihood_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_data_costs_test {

namespace {

using namespace sml_test;
constexpr int C = quads_num_classes;

sml::Class_evidence quads_evidence(const Scratch_dir& dir)
{
  const auto path = dir / "view0.npy";
  const std::vector<float> image = quads_likelihood_image();
  sml::write_npy_float32(path, quads_image_size, quads_image_size, C, image.data());
  const sml::Mesh mesh = layered_quads_mesh();
  const sml::Visibility_context context(mesh);
  return sml::accumulate_class_evidence({layered_quads_view(path)}, C, context);
}

TEST(Data_costs, unseen_faces_cost_log_c_and_seen_faces_minus_log_posterior)
{
  Scratch_dir dir;
  const sml::Class_evidence ev = quads_evidence(dir);
  const float epsilon = 1e-4f;
  const std::vector<float> cost = sml::data_costs(ev, epsilon);
  const std::vector<float> p = sml::class_posteriors(ev);
  ASSERT_EQ(cost.size(), 7u * C);
  ASSERT_EQ(p.size(), 7u * C);
  for (int f = 0; f < 7; ++f) {
    const double* m = ev.mass.data() + f * C;
    const double sum = m[0] + m[1] + m[2];
    for (int c = 0; c < C; ++c) {
      if (ev.seen(f)) {
        EXPECT_NEAR(p[f * C + c], m[c] / sum, 1e-6) << "face " << f;
        EXPECT_NEAR(cost[f * C + c], -std::log(m[c] / sum), 1e-5) << "face " << f;
      } else {
        EXPECT_NEAR(cost[f * C + c], std::log(double(C)), 1e-6) << "face " << f;
      }
    }
  }
  // The posteriors are distributions, seen or not.
  for (int f = 0; f < 7; ++f) EXPECT_NEAR(p[f * C] + p[f * C + 1] + p[f * C + 2], 1.0, 1e-6) << "face " << f;
  // The favoured class of a face is its cheapest.
  EXPECT_LT(cost[0 * C + 0], cost[0 * C + 1]);
  EXPECT_LT(cost[4 * C + 1], cost[4 * C + 0]);
}

TEST(Argmax_labels, seen_faces_take_their_largest_sum_unseen_ones_their_neighbours)
{
  Scratch_dir dir;
  const sml::Class_evidence ev = quads_evidence(dir);
  const std::vector<int> labels = sml::argmax_labels(ev, layered_quads_adjacency());
  ASSERT_EQ(labels.size(), 7u);
  // Quad A lies left of u = 14: class 0. Face 4 has 12 of its 16 pixels at
  // u >= 14 (class 1), face 5 only 4.
  EXPECT_EQ(labels[0], 0);
  EXPECT_EQ(labels[1], 0);
  EXPECT_EQ(labels[4], 1);
  EXPECT_EQ(labels[5], 0);
  // Face 6 (outside the image) borders face 4 only: its label, not the majority.
  EXPECT_EQ(labels[6], 1);
  // Quad B is a component no view sees: the majority of the seen faces (three 0, one 1).
  EXPECT_EQ(labels[2], 0);
  EXPECT_EQ(labels[3], 0);
}

TEST(Fill_unlabeled_from_neighbors, nearest_labelled_face_and_smallest_label_on_ties)
{
  // A strip 0-1-2-3-4-5 labelled at both ends (2 and 1); face 6 touches 1 and 4.
  std::vector<int> labels = {2, -1, -1, -1, -1, 1, -1};
  const std::vector<std::array<std::uint32_t, 2>> adjacency = {
    {{0, 1}}, {{1, 2}}, {{2, 3}}, {{3, 4}}, {{4, 5}}, {{1, 6}}, {{6, 4}}};
  sml::fill_unlabeled_from_neighbors(labels, adjacency);
  // Ring 1: 1 <- 2, 4 <- 1. Ring 2: 2 <- 2 (via 1), 3 <- 1 (via 4), and 6
  // is two steps from both labels: the tie goes to the smaller label, 1.
  EXPECT_EQ(labels, (std::vector<int>{2, 2, 2, 1, 1, 1, 1}));
}

TEST(Fill_unlabeled_from_neighbors, a_component_never_seen_takes_the_majority_of_the_seen_faces)
{
  // Seen: faces 0, 1 (label 0) and 2 (label 1). Faces 3..6 hang off face 2
  // and fill with 1; faces 7, 8 form a component nothing reaches. The seen
  // faces vote 0 (two against one), whatever the filled faces say.
  std::vector<int> labels = {0, 0, 1, -1, -1, -1, -1, -1, -1};
  const std::vector<std::array<std::uint32_t, 2>> adjacency = {
    {{0, 1}}, {{1, 2}}, {{2, 3}}, {{3, 4}}, {{4, 5}}, {{5, 6}}, {{7, 8}}};
  sml::fill_unlabeled_from_neighbors(labels, adjacency);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 1, 1, 1, 1, 1, 0, 0}));
}

TEST(Fill_unlabeled_from_neighbors, nothing_labelled_stays_unlabelled)
{
  std::vector<int> labels = {-1, -1};
  sml::fill_unlabeled_from_neighbors(labels, {{{0, 1}}});
  EXPECT_EQ(labels, (std::vector<int>{-1, -1}));
}

} // namespace

} // namespace sml_data_costs_test
