// SPDX-License-Identifier: GPL-3.0-or-later
// sml evaluate --scene DIR --labels FILE [--out DIR]
#include "command.h"

#include <sml/evaluation.h>
#include <sml/io/scene_io.h>

#include <iostream>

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
    const std::vector<int> labels = read_labels_file(args->labels, scene.mesh.number_of_faces());
    log("loaded " + std::to_string(scene.mesh.number_of_faces()) + " faces, " + std::to_string(scene.views.size()) +
        " views in " + std::to_string(clock.lap()) + " s");

    Evaluation_options options;
    options.labels_path = args->labels;
    if (!args->out.empty()) {
      make_output_dir(args->out);
      options.out_dir = args->out;
    }
    options.write_view_images = !args->no_images && !args->out.empty();
    options.write_report = !args->out.empty();
    options.visibility.backend =
      args->backend == "ray-cast" ? Visibility_backend::ray_cast : Visibility_backend::rasterize;
    const Visibility_context visibility(scene.mesh);
    const Evaluation evaluation = evaluate_labels(scene, visibility, labels, options);
    log("evaluated " + std::to_string(evaluation.views.size()) + " views in " + std::to_string(clock.lap()) + " s");
    std::cout << format_evaluation_table(evaluation, scene.classes);
    return int(exit_ok);
  };
}

} // namespace sml::cli
