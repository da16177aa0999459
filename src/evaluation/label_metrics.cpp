// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/evaluation.h>

#include <stdexcept>
#include <string>

namespace sml {
namespace {

// A ratio whose denominator is zero is 0 (doc/metrics.md): for a present
// class this only happens to the precision of a class never predicted and to
// the recall of a class absent from the ground truth.
double ratio(std::uint64_t num, std::uint64_t den) { return den == 0 ? 0.0 : double(num) / double(den); }

Class_scores class_scores(const Confusion_matrix& m, int c, std::uint64_t total)
{
  Class_scores s;
  s.true_positives = m.at(c, c);
  s.support = m.gt_count(c);
  s.predicted = m.predicted_count(c);
  s.false_negatives = s.support - s.true_positives;
  s.false_positives = s.predicted - s.true_positives;
  s.true_negatives = total - s.true_positives - s.false_negatives - s.false_positives;
  s.present = s.support + s.predicted > 0;
  if (!s.present) return s;
  s.precision = ratio(s.true_positives, s.predicted);
  s.recall = ratio(s.true_positives, s.support);
  // 2TP / (2TP + FP + FN) is the harmonic mean of precision and recall
  // wherever both are defined, and stays defined (0) when one of them is not.
  s.f1 = ratio(2 * s.true_positives, 2 * s.true_positives + s.false_positives + s.false_negatives);
  s.iou = ratio(s.true_positives, s.true_positives + s.false_positives + s.false_negatives);
  s.accuracy = ratio(s.true_positives + s.true_negatives, total);
  return s;
}

void add_scaled(Class_scores& sum, const Class_scores& s, double w)
{
  sum.precision += w * s.precision;
  sum.recall += w * s.recall;
  sum.f1 += w * s.f1;
  sum.iou += w * s.iou;
  sum.accuracy += w * s.accuracy;
}

void scale(Class_scores& s, double w)
{
  s.precision *= w;
  s.recall *= w;
  s.f1 *= w;
  s.iou *= w;
  s.accuracy *= w;
}

} // namespace

Label_metrics compute_metrics(const Confusion_matrix& confusion)
{
  Label_metrics r;
  r.confusion = confusion;
  const int C = confusion.num_classes();
  r.total = confusion.total();
  r.correct = confusion.correct();
  r.accuracy = ratio(r.correct, r.total);
  r.classes.reserve(std::size_t(C));
  // Sums in class order: deterministic.
  for (int c = 0; c < C; ++c) {
    r.classes.push_back(class_scores(confusion, c, r.total));
    const Class_scores& s = r.classes.back();
    if (!s.present) continue;
    ++r.num_present_classes;
    if (s.support > 0) {
      ++r.num_gt_classes;
      r.mean_iou_gt_classes += s.iou;
    }
    add_scaled(r.overall, s, 1.0);
    add_scaled(r.average, s, double(s.support));
  }
  if (r.num_present_classes > 0) scale(r.overall, 1.0 / r.num_present_classes);
  if (r.total > 0) scale(r.average, 1.0 / double(r.total));
  r.overall.support = r.average.support = r.total;
  r.overall.present = r.average.present = r.num_present_classes > 0;
  r.mean_iou = r.overall.iou;
  if (r.num_gt_classes > 0) r.mean_iou_gt_classes /= r.num_gt_classes;
  return r;
}

Label_metrics face_metrics(const std::vector<int>& gt, const std::vector<int>& pred, int num_classes)
{
  if (gt.size() != pred.size())
    throw std::invalid_argument("face_metrics: " + std::to_string(gt.size()) + " ground-truth labels but " +
                                std::to_string(pred.size()) + " predicted labels");
  Confusion_matrix m(num_classes);
  for (std::size_t f = 0; f < gt.size(); ++f) {
    const int g = gt[f], p = pred[f];
    if (g < -1 || g >= num_classes || p < -1 || p >= num_classes)
      throw std::invalid_argument("face_metrics: face " + std::to_string(f) + " has ground truth " +
                                  std::to_string(g) + " and prediction " + std::to_string(p) +
                                  "; labels must be in [-1, " + std::to_string(num_classes) + ")");
    if (g >= 0) m.add(g, p);
  }
  return compute_metrics(m);
}

} // namespace sml
