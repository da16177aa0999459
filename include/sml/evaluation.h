// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_EVALUATION_H
#define SML_EVALUATION_H

/// \file evaluation.h
/// Scoring a face labeling against ground truth: the labeled mesh is rendered
/// into every view that has a gt/ image and compared pixel by pixel, and the
/// labels are compared face by face with gt_faces.txt when it exists. Every
/// formula is defined in doc/metrics.md.

#include <sml/scene.h>
#include <sml/visibility.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sml {

/// Counts of (ground truth, prediction) pairs: a C x C matrix, ground truth
/// in rows, prediction in columns, plus one extra count per ground-truth class
/// for the samples that have no prediction (a face labeled -1). Those count as
/// misses of their ground-truth class and as false positives of no class.
class Confusion_matrix
{
public:
  /// An empty matrix over `num_classes` classes.
  explicit Confusion_matrix(int num_classes = 0);

  int num_classes() const { return m_num_classes; }

  /// Adds `n` samples of ground truth `gt` (0..C-1) predicted as `predicted`
  /// (0..C-1, or -1 for unlabeled). No range check: the callers validate.
  void add(int gt, int predicted, std::uint64_t n = 1)
  {
    if (predicted < 0)
      m_unlabeled[std::size_t(gt)] += n;
    else
      m_counts[std::size_t(gt) * std::size_t(m_num_classes) + std::size_t(predicted)] += n;
  }

  /// Samples of ground truth `gt` predicted as `predicted`.
  std::uint64_t at(int gt, int predicted) const
  {
    return m_counts[std::size_t(gt) * std::size_t(m_num_classes) + std::size_t(predicted)];
  }
  /// Samples of ground truth `gt` with no prediction.
  std::uint64_t unlabeled(int gt) const { return m_unlabeled[std::size_t(gt)]; }

  /// Samples whose ground truth is `gt` (its support), unlabeled ones included.
  std::uint64_t gt_count(int gt) const;
  /// Samples predicted as `predicted`.
  std::uint64_t predicted_count(int predicted) const;
  /// All samples, unlabeled ones included.
  std::uint64_t total() const;
  /// Samples on the diagonal.
  std::uint64_t correct() const;

  /// Adds the counts of `other`, which must have the same number of classes.
  /// \throws std::invalid_argument when it has not.
  Confusion_matrix& operator+=(const Confusion_matrix& other);

  /// Row-major C x C counts.
  const std::vector<std::uint64_t>& counts() const { return m_counts; }

private:
  int m_num_classes = 0;
  std::vector<std::uint64_t> m_counts;
  std::vector<std::uint64_t> m_unlabeled;
};

/// One-vs-rest scores of one class (doc/metrics.md). A class absent from both
/// the ground truth and the prediction is not `present`: its scores are 0 and
/// it is left out of every mean.
struct Class_scores
{
  double precision = 0;
  double recall = 0;
  double f1 = 0;
  double iou = 0;
  double accuracy = 0;             ///< (TP + TN) / N
  std::uint64_t support = 0;       ///< TP + FN: samples of this class in the ground truth
  std::uint64_t predicted = 0;     ///< TP + FP
  std::uint64_t true_positives = 0;
  std::uint64_t false_positives = 0;
  std::uint64_t false_negatives = 0;
  std::uint64_t true_negatives = 0;
  bool present = false;            ///< support + predicted > 0
};

/// Everything derived from one confusion matrix.
struct Label_metrics
{
  Confusion_matrix confusion;
  std::vector<Class_scores> classes;   ///< one per class, in class order
  /// Unweighted mean of each score over the present classes (the paper's "overall").
  Class_scores overall;
  /// Mean of each score over the classes weighted by their support (the paper's "average").
  Class_scores average;
  double accuracy = 0;                 ///< correct / total (pixel or face accuracy)
  double mean_iou = 0;                 ///< = overall.iou: over the classes in the ground truth or the prediction
  /// Mean IoU over the classes of the ground truth only (support > 0): the
  /// other common convention, which does not count a class predicted but absent
  /// from the ground truth (its IoU is 0 in mean_iou).
  double mean_iou_gt_classes = 0;
  int num_gt_classes = 0;              ///< classes with support > 0
  std::uint64_t total = 0;             ///< scored samples
  std::uint64_t correct = 0;
  int num_present_classes = 0;
};

/// Per-class scores, their means, accuracy and mean IoU of a confusion matrix.
/// With no sample at all every value is 0.
Label_metrics compute_metrics(const Confusion_matrix& confusion);

/// Face metrics: `gt` and `pred` in face order; faces with gt -1 are not
/// scored; a prediction of -1 is a miss of the face's gt class.
/// \throws std::invalid_argument when the sizes differ or a value is outside [-1, C).
Label_metrics face_metrics(const std::vector<int>& gt, const std::vector<int>& pred, int num_classes);

/// Pixel counts of one view with a gt/ image.
struct View_evaluation
{
  std::size_t view_index = 0;       ///< index in Scene::views
  std::string stem;
  int width = 0;                    ///< the resolution of the gt image, at which the mesh was rendered
  int height = 0;
  Confusion_matrix confusion;       ///< scored pixels only
  std::uint64_t void_pixels = 0;        ///< gt 255
  std::uint64_t background_pixels = 0;  ///< gt not void, but no face rendered
  std::uint64_t unlabeled_pixels = 0;   ///< scored, showing a face labeled -1
  std::filesystem::path image_path;     ///< the "<stem>_eval.png" written, empty if none
};

/// The result of evaluate_labels().
struct Evaluation
{
  Label_metrics pixels;                 ///< summed over the views, in view order
  std::optional<Label_metrics> faces;   ///< when Scene::gt_faces is non-empty
  std::vector<View_evaluation> views;   ///< the views with a gt image, in scene order
};

struct Evaluation_options
{
  /// Where the per-view images and the report go; empty: nothing is written.
  std::filesystem::path out_dir;
  /// Write "<stem>_eval.png" per view (ground truth | prediction | errors).
  bool write_view_images = true;
  /// Write "evaluation.json" (evaluation_to_json) and "evaluation.txt"
  /// (format_evaluation_table).
  bool write_report = true;
  /// The labels file, only used to name it in errors about a bad label.
  std::filesystem::path labels_path;
  /// How the mesh is rendered. Sub-pixel faces are never needed here and are
  /// not recorded whatever `record_subpixel_faces` says.
  Visibility_options visibility;
};

/// Renders the labeled mesh into every view of `scene` that has a gt image
/// (at the gt image's resolution), compares it with the ground truth pixel by
/// pixel, scores the faces against Scene::gt_faces, and writes the outputs of
/// `options`. Views are processed in parallel; the result does not depend on
/// the number of threads.
/// \param scene the scene, with gt paths and possibly gt_faces
/// \param visibility a visibility context over `scene.mesh`
/// \param labels one label per face, in [-1, C); -1 is unlabeled
/// \param options output folder and rendering options
/// \returns the metrics and the per-view counts
/// \throws Input_error for a gt image that is missing, unreadable, of a size
///         that is not a uniform scaling of its camera's, or with values that are
///         neither a class index nor 255; for a bad gt_faces value; for a bad
///         label (wrong count, value outside [-1, C)) when `options.labels_path`
///         is set.
/// \throws std::invalid_argument for a bad label when `options.labels_path` is empty.
/// \throws Output_error when an output cannot be written.
Evaluation evaluate_labels(const Scene& scene, const Visibility_context& visibility,
                           const std::vector<int>& labels, const Evaluation_options& options = Evaluation_options());

/// The whole evaluation as JSON: per class scores and counts, overall and
/// average rows, accuracy and mean IoU for pixels and faces, the confusion
/// matrices, and per-view pixel counts (layout in doc/metrics.md).
nlohmann::json evaluation_to_json(const Evaluation& evaluation, const std::vector<Class_info>& classes);

/// A table for the terminal: one row per class, the overall and average rows,
/// then pixel accuracy, mean IoU, face accuracy and face mean IoU.
std::string format_evaluation_table(const Evaluation& evaluation, const std::vector<Class_info>& classes);

/// Writes evaluation_to_json() to `path`, atomically.
void write_evaluation_json(const std::filesystem::path& path, const Evaluation& evaluation,
                           const std::vector<Class_info>& classes);

} // namespace sml

#endif // SML_EVALUATION_H
