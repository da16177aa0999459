// SPDX-License-Identifier: GPL-3.0-or-later
// Metrics on hand-made confusion matrices; every expected value is worked
// out by hand from the counts, written as the fraction it comes from.
#include <sml/evaluation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_label_metrics_test {

namespace {

constexpr double eps = 1e-12;

// gt \ pred   0   1   2   3   unlabeled
//   0        50  10   0   0   0
//   1         5  30   5   0   10
//   2         0   0   0   0   0      (only predicted)
//   3         0   0   0   0   0      (absent)
sml::Confusion_matrix four_class_matrix()
{
  sml::Confusion_matrix m(4);
  m.add(0, 0, 50);
  m.add(0, 1, 10);
  m.add(1, 0, 5);
  m.add(1, 1, 30);
  m.add(1, 2, 5);
  m.add(1, -1, 10);
  return m;
}

TEST(Confusion_matrix, counts_rows_columns_and_unlabeled)
{
  const sml::Confusion_matrix m = four_class_matrix();
  EXPECT_EQ(m.num_classes(), 4);
  EXPECT_EQ(m.at(1, 2), 5u);
  EXPECT_EQ(m.unlabeled(1), 10u);
  EXPECT_EQ(m.gt_count(0), 60u);
  EXPECT_EQ(m.gt_count(1), 50u);
  EXPECT_EQ(m.predicted_count(0), 55u);
  EXPECT_EQ(m.predicted_count(2), 5u);
  EXPECT_EQ(m.total(), 110u);
  EXPECT_EQ(m.correct(), 80u);

  sml::Confusion_matrix sum = m;
  sum += m;
  EXPECT_EQ(sum.total(), 220u);
  EXPECT_EQ(sum.unlabeled(1), 20u);
  EXPECT_EQ(sum.at(0, 1), 20u);
  sml::Confusion_matrix other(3);
  EXPECT_THROW(sum += other, std::invalid_argument);
}

TEST(Label_metrics, per_class_scores_by_hand)
{
  const sml::Label_metrics r = sml::compute_metrics(four_class_matrix());
  ASSERT_EQ(r.classes.size(), 4u);
  EXPECT_EQ(r.total, 110u);
  EXPECT_EQ(r.correct, 80u);
  EXPECT_EQ(r.num_present_classes, 3);

  // Class 0: TP 50, FN 10, FP 5, TN 110 - 65 = 45.
  const sml::Class_scores& c0 = r.classes[0];
  EXPECT_TRUE(c0.present);
  EXPECT_EQ(c0.true_positives, 50u);
  EXPECT_EQ(c0.false_negatives, 10u);
  EXPECT_EQ(c0.false_positives, 5u);
  EXPECT_EQ(c0.true_negatives, 45u);
  EXPECT_EQ(c0.support, 60u);
  EXPECT_NEAR(c0.precision, 50.0 / 55, eps);
  EXPECT_NEAR(c0.recall, 50.0 / 60, eps);
  EXPECT_NEAR(c0.f1, 100.0 / 115, eps);
  EXPECT_NEAR(c0.iou, 50.0 / 65, eps);
  EXPECT_NEAR(c0.accuracy, 95.0 / 110, eps);

  // Class 1: TP 30, FN 20 (5 + 5 + 10 unlabeled), FP 10, TN 50.
  const sml::Class_scores& c1 = r.classes[1];
  EXPECT_EQ(c1.false_negatives, 20u);
  EXPECT_EQ(c1.false_positives, 10u);
  EXPECT_EQ(c1.true_negatives, 50u);
  EXPECT_NEAR(c1.precision, 30.0 / 40, eps);
  EXPECT_NEAR(c1.recall, 30.0 / 50, eps);
  EXPECT_NEAR(c1.f1, 60.0 / 90, eps);
  EXPECT_NEAR(c1.iou, 30.0 / 60, eps);
  EXPECT_NEAR(c1.accuracy, 80.0 / 110, eps);

  // Class 2 is only predicted: TP 0, FN 0, FP 5, TN 105; recall 0/0 -> 0.
  const sml::Class_scores& c2 = r.classes[2];
  EXPECT_TRUE(c2.present);
  EXPECT_EQ(c2.support, 0u);
  EXPECT_EQ(c2.false_positives, 5u);
  EXPECT_EQ(c2.true_negatives, 105u);
  EXPECT_EQ(c2.precision, 0.0);
  EXPECT_EQ(c2.recall, 0.0);
  EXPECT_EQ(c2.f1, 0.0);
  EXPECT_EQ(c2.iou, 0.0);
  EXPECT_NEAR(c2.accuracy, 105.0 / 110, eps);

  // Class 3 is absent from both: not present, all zero, out of the means.
  const sml::Class_scores& c3 = r.classes[3];
  EXPECT_FALSE(c3.present);
  EXPECT_EQ(c3.precision, 0.0);
  EXPECT_EQ(c3.accuracy, 0.0);
}

TEST(Label_metrics, overall_average_accuracy_and_mean_iou_by_hand)
{
  const sml::Label_metrics r = sml::compute_metrics(four_class_matrix());
  // Overall: unweighted mean over the 3 present classes.
  EXPECT_NEAR(r.overall.precision, (50.0 / 55 + 30.0 / 40 + 0.0) / 3, eps);
  EXPECT_NEAR(r.overall.recall, (50.0 / 60 + 30.0 / 50 + 0.0) / 3, eps);
  EXPECT_NEAR(r.overall.f1, (100.0 / 115 + 60.0 / 90 + 0.0) / 3, eps);
  EXPECT_NEAR(r.overall.iou, (50.0 / 65 + 30.0 / 60 + 0.0) / 3, eps);
  EXPECT_NEAR(r.overall.accuracy, (95.0 / 110 + 80.0 / 110 + 105.0 / 110) / 3, eps);
  // Average: weighted by gt support 60, 50, 0 over 110.
  EXPECT_NEAR(r.average.precision, (60 * (50.0 / 55) + 50 * (30.0 / 40)) / 110, eps);
  EXPECT_NEAR(r.average.recall, (60 * (50.0 / 60) + 50 * (30.0 / 50)) / 110, eps);
  EXPECT_NEAR(r.average.f1, (60 * (100.0 / 115) + 50 * (60.0 / 90)) / 110, eps);
  EXPECT_NEAR(r.average.iou, (60 * (50.0 / 65) + 50 * (30.0 / 60)) / 110, eps);
  EXPECT_NEAR(r.average.accuracy, (60 * (95.0 / 110) + 50 * (80.0 / 110)) / 110, eps);
  // Weighted recall is the pixel accuracy: (50 + 30) / 110.
  EXPECT_NEAR(r.average.recall, 80.0 / 110, eps);
  EXPECT_NEAR(r.accuracy, 80.0 / 110, eps);
  EXPECT_NEAR(r.mean_iou, (50.0 / 65 + 30.0 / 60) / 3, eps);
  // The other convention: the two classes of the ground truth only (the third is only predicted).
  EXPECT_EQ(r.num_gt_classes, 2);
  EXPECT_NEAR(r.mean_iou_gt_classes, (50.0 / 65 + 30.0 / 60) / 2, eps);
  EXPECT_FALSE(std::isnan(r.overall.precision));
}

TEST(Label_metrics, all_correct)
{
  sml::Confusion_matrix m(2);
  m.add(0, 0, 3);
  m.add(1, 1, 7);
  const sml::Label_metrics r = sml::compute_metrics(m);
  for (const sml::Class_scores& s : {r.classes[0], r.classes[1], r.overall, r.average}) {
    EXPECT_EQ(s.precision, 1.0);
    EXPECT_EQ(s.recall, 1.0);
    EXPECT_EQ(s.f1, 1.0);
    EXPECT_EQ(s.iou, 1.0);
    EXPECT_EQ(s.accuracy, 1.0);
  }
  EXPECT_EQ(r.accuracy, 1.0);
  EXPECT_EQ(r.mean_iou, 1.0);
}

TEST(Label_metrics, all_wrong)
{
  sml::Confusion_matrix m(2);
  m.add(0, 1, 4);
  m.add(1, 0, 6);
  const sml::Label_metrics r = sml::compute_metrics(m);
  for (const sml::Class_scores& s : {r.classes[0], r.classes[1], r.overall, r.average}) {
    EXPECT_EQ(s.precision, 0.0);
    EXPECT_EQ(s.recall, 0.0);
    EXPECT_EQ(s.f1, 0.0);
    EXPECT_EQ(s.iou, 0.0);
    EXPECT_EQ(s.accuracy, 0.0);  // TP = TN = 0 for both classes
  }
  EXPECT_EQ(r.classes[0].false_positives, 6u);
  EXPECT_EQ(r.classes[0].false_negatives, 4u);
  EXPECT_EQ(r.accuracy, 0.0);
  EXPECT_EQ(r.mean_iou, 0.0);
}

TEST(Label_metrics, nothing_scored_is_all_zero)
{
  const sml::Label_metrics r = sml::compute_metrics(sml::Confusion_matrix(3));
  EXPECT_EQ(r.total, 0u);
  EXPECT_EQ(r.num_present_classes, 0);
  EXPECT_FALSE(r.overall.present);
  EXPECT_EQ(r.accuracy, 0.0);
  EXPECT_EQ(r.mean_iou, 0.0);
  EXPECT_EQ(r.average.f1, 0.0);
}

TEST(Face_metrics, void_faces_and_unlabeled_faces)
{
  // Scored faces 0, 1, 2, 4, 5: (gt, pred) = (0,0) (0,1) (1,1) (1,-1) (2,2).
  // Faces 3 and 6 are void: their predictions 0 and 2 count nowhere.
  const std::vector<int> gt{0, 0, 1, -1, 1, 2, -1};
  const std::vector<int> pred{0, 1, 1, 0, -1, 2, 2};
  const sml::Label_metrics r = sml::face_metrics(gt, pred, 3);
  EXPECT_EQ(r.total, 5u);
  EXPECT_EQ(r.correct, 3u);
  EXPECT_NEAR(r.accuracy, 3.0 / 5, eps);
  EXPECT_EQ(r.confusion.unlabeled(1), 1u);
  EXPECT_EQ(r.classes[2].predicted, 1u);
  EXPECT_EQ(r.classes[0].predicted, 1u);
  // Class 0: TP 1, FN 1, FP 0; class 1: TP 1, FN 1 (the unlabeled face), FP 1; class 2: TP 1.
  EXPECT_NEAR(r.classes[0].iou, 1.0 / 2, eps);
  EXPECT_NEAR(r.classes[1].iou, 1.0 / 3, eps);
  EXPECT_NEAR(r.classes[1].precision, 1.0 / 2, eps);
  EXPECT_NEAR(r.classes[2].iou, 1.0, eps);
  EXPECT_NEAR(r.mean_iou, (1.0 / 2 + 1.0 / 3 + 1.0) / 3, eps);
}

TEST(Face_metrics, rejects_bad_input)
{
  EXPECT_THROW(sml::face_metrics({0, 1}, {0}, 2), std::invalid_argument);
  EXPECT_THROW(sml::face_metrics({0, 2}, {0, 1}, 2), std::invalid_argument);
  EXPECT_THROW(sml::face_metrics({0, 1}, {0, -2}, 2), std::invalid_argument);
}

} // namespace

} // namespace sml_label_metrics_test
