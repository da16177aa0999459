// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/evaluation.h>

#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include "evaluation/view_comparison.h"
#include <sml/internal/label_pictures.h>

#include <opencv2/imgcodecs.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <exception>
#include <stdexcept>
#include <string>

namespace sml {
namespace {

std::string size_string(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void check_labels(const std::vector<int>& labels, std::size_t num_faces, int C, const std::filesystem::path& file)
{
  auto fail = [&](std::size_t line, const std::string& message) {
    if (file.empty()) throw std::invalid_argument("labels: " + message);
    throw Input_error(file, line, message);
  };
  if (labels.size() != num_faces)
    fail(0, std::to_string(labels.size()) + " labels for a mesh of " + std::to_string(num_faces) + " faces");
  for (std::size_t f = 0; f < labels.size(); ++f)
    if (labels[f] < -1 || labels[f] >= C)
      fail(0, "face " + std::to_string(f) + " has label " + std::to_string(labels[f]) + "; expected -1 (unlabeled) or 0.." +
                  std::to_string(C - 1));
}

void check_gt_faces(const Scene& scene, std::size_t num_faces)
{
  const std::filesystem::path file = scene.root / "gt_faces.txt";
  const int C = scene.num_classes();
  if (scene.gt_faces.size() != num_faces)
    throw Input_error(file, std::to_string(scene.gt_faces.size()) + " values for a mesh of " +
                                std::to_string(num_faces) + " faces");
  for (std::size_t f = 0; f < scene.gt_faces.size(); ++f)
    if (scene.gt_faces[f] < -1 || scene.gt_faces[f] >= C)
      throw Input_error(file, f + 1, "value " + std::to_string(scene.gt_faces[f]) +
                                         "; expected -1 (void) or 0.." + std::to_string(C - 1));
}

// Reads and validates the gt image of a view; returns the camera at its resolution.
Camera read_ground_truth(const View& view, int C, std::vector<std::uint8_t>& gt)
{
  int w = 0, h = 0;
  gt = read_label_png(view.gt_path, 0, 0, &w, &h);
  const Camera& cam = view.camera;
  if (w != cam.width || h != cam.height) {
    if (!internal::is_uniform_scaling(cam.width, cam.height, w, h))
      throw Input_error(view.gt_path, "the image is " + size_string(w, h) + "; expected the size of camera " +
                                          std::to_string(cam.id) + ", " + size_string(cam.width, cam.height) +
                                          ", or that size scaled by one factor");
  }
  for (std::size_t i = 0; i < gt.size(); ++i)
    if (gt[i] >= C && gt[i] != 255)
      throw Input_error(view.gt_path, "pixel (" + std::to_string(i % std::size_t(w)) + ", " +
                                          std::to_string(i / std::size_t(w)) + ") has value " + std::to_string(gt[i]) +
                                          "; expected a class index 0.." + std::to_string(C - 1) + " or 255 (void)");
  return (w == cam.width && h == cam.height) ? cam : cam.scaled_to(w, h);
}

void write_panels(const std::filesystem::path& path, const cv::Mat& panels)
{
  internal::write_picture_png(path, panels);
}

} // namespace

Evaluation evaluate_labels(const Scene& scene, const Visibility_context& visibility, const std::vector<int>& labels,
                           const Evaluation_options& options)
{
  const int C = scene.num_classes();
  const std::size_t num_faces = visibility.triangles().num_faces();
  check_labels(labels, num_faces, C, options.labels_path);
  if (!scene.gt_faces.empty()) check_gt_faces(scene, num_faces);

  const bool write_images = !options.out_dir.empty() && options.write_view_images;
  if (!options.out_dir.empty()) create_output_folders(options.out_dir);

  std::vector<std::array<std::uint8_t, 3>> colours;
  for (const Class_info& c : scene.classes) colours.push_back(c.rgb);
  Visibility_options vis = options.visibility;
  vis.record_subpixel_faces = false;

  Evaluation result;
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    if (scene.views[v].gt_path.empty()) continue;
    View_evaluation e;
    e.view_index = v;
    e.stem = scene.views[v].stem;
    result.views.push_back(std::move(e));
  }

  // One task per view; each keeps its own buffers and counts. A failure is
  // kept per view and the first in view order is rethrown, so the error
  // reported does not depend on the scheduling either.
  std::vector<std::exception_ptr> errors(result.views.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, result.views.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      try {
        View_evaluation& e = result.views[i];
        const View& view = scene.views[e.view_index];
        std::vector<std::uint8_t> gt;
        const Camera camera = read_ground_truth(view, C, gt);
        e.width = camera.width;
        e.height = camera.height;
        const Face_id_buffer buffer = visibility.render(camera, view.pose, vis);
        cv::Mat panels;
        internal::compare_view(e.width, e.height, gt.data(), buffer.face.data(), labels, colours, e,
                               write_images ? &panels : nullptr);
        if (write_images) {
          const std::filesystem::path path = options.out_dir / (e.stem + "_eval.png");
          write_panels(path, panels);
          e.image_path = path;
        }
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& error : errors)
    if (error) {
      // No partial output: the per-view images this run already wrote go too
      // (a bad gt image of a later view must not leave the earlier ones behind).
      for (const View_evaluation& e : result.views)
        if (!e.image_path.empty()) {
          std::error_code ec;
          std::filesystem::remove(e.image_path, ec);
        }
      std::rethrow_exception(error);
    }

  Confusion_matrix pixels(C);
  for (const View_evaluation& e : result.views) pixels += e.confusion;
  result.pixels = compute_metrics(pixels);
  if (!scene.gt_faces.empty()) result.faces = face_metrics(scene.gt_faces, labels, C);

  if (!options.out_dir.empty() && options.write_report) {
    write_evaluation_json(options.out_dir / "evaluation.json", result, scene.classes);
    write_file_atomically(options.out_dir / "evaluation.txt", format_evaluation_table(result, scene.classes));
  }
  return result;
}

} // namespace sml
