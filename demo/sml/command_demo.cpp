// SPDX-License-Identifier: GPL-3.0-or-later
// sml demo --out DIR: the main job on the built-in default scene —
// synthesize a street scene, label it with the paper's method, evaluate.
#include "command.h"
#include "report_json.h"
#include "synth_args.h"

#include <sml/evaluation.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>

#include <iostream>

namespace sml::cli {

Run add_demo_command(CLI::App& app)
{
  auto a = std::make_shared<Synth_args>();
  a->faces = 200000;
  a->views = 8;
  a->width = 800;
  a->height = 600;
  CLI::App* cmd = app.add_subcommand("demo", "Synthesize the default scene, label it (mrf, default prior) and evaluate");
  cmd->add_option("--out", a->out, "Output folder (scene/, labels/, eval/)")->required();
  add_synth_options(*cmd, *a);
  return [a]() {
    Stopwatch clock;
    const std::filesystem::path scene_dir = a->out / "scene", label_dir = a->out / "labels", eval_dir = a->out / "eval";
    make_output_dir(scene_dir);
    make_output_dir(label_dir);
    make_output_dir(eval_dir);
    const synth::Synth_options so = a->options();
    const synth::Synth_summary s = synth::synthesize_scene(so, scene_dir);
    write_json(scene_dir / "synth.json", synth_summary_json(so, s));
    log("1/3 synthesized " + std::string(synth::preset_name(so.preset)) + ": " + std::to_string(s.faces) + " faces, " +
        std::to_string(s.views) + " views (" + std::to_string(clock.lap()) + " s)");

    const Scene scene = read_scene(scene_dir);
    Labeling_options o;
    const Scene_labeling result = label_scene(scene, o);
    write_labeled_ply(label_dir / "labeled.ply", scene.mesh, scene.origin, result.labels, scene.classes);
    write_face_labels(label_dir / "labels.txt", result.labels);
    nlohmann::json report;
    report["command"] = "demo";
    report["parameters"] = labeling_options_json(o, result.report);
    report["result"] = labeling_report_json(result.report, o);
    write_json(label_dir / "report.json", report);
    log(std::string("2/3 labeled with the ") + prior_name(o.prior) + " prior: energy " + std::to_string(result.report.fine.energy) + " (" +
        std::to_string(clock.lap()) + " s)");

    Evaluation_options eo;
    eo.out_dir = eval_dir;
    eo.labels_path = label_dir / "labels.txt";
    const Visibility_context visibility(scene.mesh);
    const Evaluation evaluation = evaluate_labels(scene, visibility, result.labels, eo);
    log("3/3 evaluated " + std::to_string(evaluation.views.size()) + " views (" + std::to_string(clock.lap()) +
        " s); outputs in " + a->out.string());
    std::cout << format_evaluation_table(evaluation, scene.classes);
    return int(exit_ok);
  };
}

} // namespace sml::cli
