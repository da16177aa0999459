// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/evaluation.h>

#include <sml/atomic_file.h>

#include <cstdio>
#include <string>

namespace sml {
namespace {

/// A score, or null when nothing was scored (no pixel, no face).
nlohmann::json score_or_null(double value, std::uint64_t scored)
{
  return scored > 0 ? nlohmann::json(value) : nlohmann::json(nullptr);
}

std::string class_name(const std::vector<Class_info>& classes, int c)
{
  return c < int(classes.size()) ? classes[std::size_t(c)].name : "class " + std::to_string(c);
}

nlohmann::json scores_json(const Class_scores& s)
{
  if (!s.present) return {{"precision", nullptr}, {"recall", nullptr}, {"f1", nullptr}, {"iou", nullptr},
                          {"accuracy", nullptr}};
  return {{"precision", s.precision}, {"recall", s.recall}, {"f1", s.f1}, {"iou", s.iou}, {"accuracy", s.accuracy}};
}

nlohmann::json metrics_json(const Label_metrics& m, const std::vector<Class_info>& classes)
{
  nlohmann::json per_class = nlohmann::json::array();
  for (std::size_t c = 0; c < m.classes.size(); ++c) {
    const Class_scores& s = m.classes[c];
    nlohmann::json j = scores_json(s);
    j["index"] = c;
    j["name"] = class_name(classes, int(c));
    j["present"] = s.present;
    j["support"] = s.support;
    j["predicted"] = s.predicted;
    j["true_positives"] = s.true_positives;
    j["false_positives"] = s.false_positives;
    j["false_negatives"] = s.false_negatives;
    j["true_negatives"] = s.true_negatives;
    per_class.push_back(std::move(j));
  }
  const int C = m.confusion.num_classes();
  nlohmann::json counts = nlohmann::json::array(), unlabeled = nlohmann::json::array();
  for (int g = 0; g < C; ++g) {
    nlohmann::json row = nlohmann::json::array();
    for (int p = 0; p < C; ++p) row.push_back(m.confusion.at(g, p));
    counts.push_back(std::move(row));
    unlabeled.push_back(m.confusion.unlabeled(g));
  }
  // Nothing scored: the scores are null, never a 0 that reads like a result.
  return {{"total", m.total},
          {"correct", m.correct},
          {"accuracy", score_or_null(m.accuracy, m.total)},
          {"mean_iou", score_or_null(m.mean_iou, m.total)},
          {"mean_iou_convention", "mean over the classes present in the ground truth or the prediction"},
          {"mean_iou_gt_classes", score_or_null(m.mean_iou_gt_classes, m.total)},
          {"num_present_classes", m.num_present_classes},
          {"num_gt_classes", m.num_gt_classes},
          {"per_class", std::move(per_class)},
          {"overall", scores_json(m.overall)},
          {"average", scores_json(m.average)},
          {"confusion_matrix", {{"rows", "ground truth"}, {"columns", "prediction"}, {"counts", std::move(counts)},
                                {"unlabeled", std::move(unlabeled)}}}};
}

nlohmann::json view_json(const View_evaluation& v, const std::vector<Class_info>& classes)
{
  const Confusion_matrix& m = v.confusion;
  nlohmann::json per_class = nlohmann::json::array();
  for (int c = 0; c < m.num_classes(); ++c)
    per_class.push_back({{"index", c}, {"name", class_name(classes, c)}, {"gt_pixels", m.gt_count(c)},
                         {"predicted_pixels", m.predicted_count(c)}, {"correct_pixels", m.at(c, c)}});
  const Label_metrics metrics = compute_metrics(m);
  return {{"view_index", v.view_index},
          {"stem", v.stem},
          {"width", v.width},
          {"height", v.height},
          {"scored_pixels", metrics.total},
          {"correct_pixels", metrics.correct},
          {"void_pixels", v.void_pixels},
          {"background_pixels", v.background_pixels},
          {"unlabeled_pixels", v.unlabeled_pixels},
          {"pixel_accuracy", score_or_null(metrics.accuracy, metrics.total)},
          {"mean_iou", score_or_null(metrics.mean_iou, metrics.total)},
          {"image", v.image_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(v.image_path.string())},
          {"per_class", std::move(per_class)}};
}

std::string cell(double value, bool present)
{
  char buf[32];
  if (present)
    std::snprintf(buf, sizeof buf, " %9.4f", value);
  else
    std::snprintf(buf, sizeof buf, " %9s", "-");
  return buf;
}

std::string row(const std::string& name, const Class_scores& s, const std::string& support)
{
  char head[64];
  std::snprintf(head, sizeof head, "%-20.20s", name.c_str());
  std::string r = head;
  r += cell(s.precision, s.present) + cell(s.recall, s.present) + cell(s.f1, s.present) + cell(s.iou, s.present) +
       cell(s.accuracy, s.present);
  char tail[32];
  std::snprintf(tail, sizeof tail, " %13s\n", support.c_str());
  return r + tail;
}

} // namespace

nlohmann::json evaluation_to_json(const Evaluation& evaluation, const std::vector<Class_info>& classes)
{
  nlohmann::json views = nlohmann::json::array();
  for (const View_evaluation& v : evaluation.views) views.push_back(view_json(v, classes));
  nlohmann::json j;
  const std::uint64_t scored = evaluation.pixels.total;
  j["pixel_accuracy"] = score_or_null(evaluation.pixels.accuracy, scored);
  j["mean_iou"] = score_or_null(evaluation.pixels.mean_iou, scored);
  j["mean_iou_convention"] = "mean over the classes present in the ground truth or the prediction";
  j["mean_iou_gt_classes"] = score_or_null(evaluation.pixels.mean_iou_gt_classes, scored);
  j["face_accuracy"] = evaluation.faces ? nlohmann::json(evaluation.faces->accuracy) : nlohmann::json(nullptr);
  j["face_mean_iou"] = evaluation.faces ? nlohmann::json(evaluation.faces->mean_iou) : nlohmann::json(nullptr);
  j["face_mean_iou_gt_classes"] =
    evaluation.faces ? nlohmann::json(evaluation.faces->mean_iou_gt_classes) : nlohmann::json(nullptr);
  j["pixels"] = metrics_json(evaluation.pixels, classes);
  j["faces"] = evaluation.faces ? metrics_json(*evaluation.faces, classes) : nlohmann::json(nullptr);
  j["views"] = std::move(views);
  return j;
}

std::string format_evaluation_table(const Evaluation& evaluation, const std::vector<Class_info>& classes)
{
  const Label_metrics& m = evaluation.pixels;
  char head[160];
  std::snprintf(head, sizeof head, "%-20s %9s %9s %9s %9s %9s %13s\n", "class (pixels)", "precision", "recall", "F1",
                "IoU", "accuracy", "support");
  std::string t = head;
  for (std::size_t c = 0; c < m.classes.size(); ++c)
    t += row(class_name(classes, int(c)), m.classes[c], std::to_string(m.classes[c].support));
  t += row("overall", m.overall, std::to_string(m.num_present_classes) + " classes");
  t += row("average", m.average, std::to_string(m.total));

  std::uint64_t void_pixels = 0, background = 0, unlabeled = 0;
  for (const View_evaluation& v : evaluation.views) {
    void_pixels += v.void_pixels;
    background += v.background_pixels;
    unlabeled += v.unlabeled_pixels;
  }
  char line[256];
  if (m.total == 0)
    std::snprintf(line, sizeof line,
                  "pixel accuracy -        mean IoU -        (no pixel scored in %zu views: no gt/ image, or only "
                  "void; not scored: %llu void, %llu background; %llu on unlabeled faces)\n",
                  evaluation.views.size(), static_cast<unsigned long long>(void_pixels),
                  static_cast<unsigned long long>(background), static_cast<unsigned long long>(unlabeled));
  else
    std::snprintf(line, sizeof line,
                  "pixel accuracy %.4f   mean IoU %.4f over the %d classes in the ground truth or the prediction, "
                  "%.4f over the %d of the ground truth\n  (%llu pixels scored in %zu views; not scored: %llu void, "
                  "%llu background; %llu on unlabeled faces)\n",
                  m.accuracy, m.mean_iou, m.num_present_classes, m.mean_iou_gt_classes, m.num_gt_classes,
                  static_cast<unsigned long long>(m.total), evaluation.views.size(),
                  static_cast<unsigned long long>(void_pixels), static_cast<unsigned long long>(background),
                  static_cast<unsigned long long>(unlabeled));
  t += line;
  if (evaluation.faces) {
    const Label_metrics& f = *evaluation.faces;
    std::snprintf(line, sizeof line,
                  "face accuracy  %.4f   face mean IoU %.4f (ground truth or prediction), %.4f (ground truth)   "
                  "(%llu faces scored)\n",
                  f.accuracy, f.mean_iou, f.mean_iou_gt_classes, static_cast<unsigned long long>(f.total));
  } else {
    std::snprintf(line, sizeof line, "face accuracy  -        face mean IoU -        (no gt_faces.txt)\n");
  }
  t += line;
  return t;
}

void write_evaluation_json(const std::filesystem::path& path, const Evaluation& evaluation,
                           const std::vector<Class_info>& classes)
{
  Atomic_output_file out(path);
  out.stream() << evaluation_to_json(evaluation, classes).dump(2) << '\n';
  out.commit();
}

} // namespace sml
