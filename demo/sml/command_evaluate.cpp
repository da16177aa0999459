// SPDX-License-Identifier: GPL-3.0-or-later
// sml evaluate --scene DIR --labels FILE [--out DIR]
#include "command.h"

#include <sml/evaluation.h>
#include <sml/io/scene_io.h>

#include <sml/atomic_file.h>

#include <algorithm>
#include <iostream>
#include <memory>

namespace sml::cli {

Run add_evaluate_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path scene, labels, out;
    bool no_images = false;
    std::string backend = "rasterize";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Score a labeling against the scene's ground truth (gt/ views, gt_faces.txt)");
  cmd->add_option("--scene", args->scene, "Scene folder")->required();
  cmd->add_option("--labels", args->labels, "labels.txt or labeled.ply")->required();
  cmd->add_option("--out", args->out, "Folder for evaluation.json and the per-view PNGs");
  cmd->add_flag("--no-images", args->no_images, "Do not write the per-view PNGs");
  cmd->add_option("--visibility", args->backend, "Visibility backend")
    ->check(CLI::IsMember({"rasterize", "ray-cast"}));

  return [args]() {
    Stopwatch clock;
    Scene_read_options read;
    read.require_likelihoods = false;
    const Scene scene = read_scene(args->scene, read);
    // Nothing to score is an error, not a table of zeros.
    const bool any_gt_view =
      std::any_of(scene.views.begin(), scene.views.end(), [](const View& v) { return !v.gt_path.empty(); });
    if (!any_gt_view && scene.gt_faces.empty())
      throw Input_error(args->scene, "nothing to evaluate: no view has a ground-truth image gt/<stem>.png and there is "
                                     "no gt_faces.txt (doc/scene_format.md)");
    const std::vector<int> labels = read_labels_file(args->labels, scene.mesh.number_of_faces());
    log("loaded " + std::to_string(scene.mesh.number_of_faces()) + " faces, " + std::to_string(scene.views.size()) +
        " views in " + std::to_string(clock.lap()) + " s");

    Evaluation_options options;
    options.labels_path = args->labels;
    // All outputs or none: written into a staging folder, moved into --out at the end.
    std::unique_ptr<Staged_output_folder> staged;
    if (!args->out.empty()) {
      make_output_dir(args->out);
      staged = std::make_unique<Staged_output_folder>(args->out);
      options.out_dir = staged->staging();
    }
    options.write_view_images = !args->no_images && !args->out.empty();
    options.write_report = false; // written below, with the image paths where they end up
    options.visibility.backend =
      args->backend == "ray-cast" ? Visibility_backend::ray_cast : Visibility_backend::rasterize;
    const Visibility_context visibility(scene.mesh);
    Evaluation evaluation = evaluate_labels(scene, visibility, labels, options);
    if (staged) {
      for (View_evaluation& v : evaluation.views)
        if (!v.image_path.empty()) v.image_path = staged->final_path(v.image_path);
      write_evaluation_json(staged->path("evaluation.json"), evaluation, scene.classes);
      write_file_atomically(staged->path("evaluation.txt"), format_evaluation_table(evaluation, scene.classes));
      staged->commit();
    }
    log("evaluated " + std::to_string(evaluation.views.size()) + " views in " + std::to_string(clock.lap()) + " s");
    std::cout << format_evaluation_table(evaluation, scene.classes);
    return int(exit_ok);
  };
}

} // namespace sml::cli
