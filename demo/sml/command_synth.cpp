// SPDX-License-Identifier: GPL-3.0-or-later
// sml synth --preset street --out DIR [--seed --difficulty --faces --views --width --height --dtype]
#include "command.h"
#include "synth_args.h"

#include <sml/atomic_file.h>

#include <iostream>

namespace sml::cli {

Run add_synth_command(CLI::App& app)
{
  auto a = std::make_shared<Synth_args>();
  CLI::App* cmd = app.add_subcommand("synth", "Synthesize a scene folder with ground truth and noisy likelihoods");
  cmd->add_option("--out", a->out, "Scene folder to write")->required();
  add_synth_options(*cmd, *a);
  return [a]() {
    Stopwatch clock;
    const synth::Synth_options o = a->options();
    make_output_dir(a->out);
    // The whole scene or nothing: written into a staging folder, moved into --out at the end.
    // Plain files and folders (not links into a versioned set): a scene is an input that
    // other commands write into (segment's likelihoods/) and users copy and archive.
    Staged_output_folder staged(a->out, Output_layout::plain);
    const synth::Synth_summary s = synth::synthesize_scene(o, staged.staging());
    log("synthesized " + std::string(synth::preset_name(o.preset)) + ": " + std::to_string(s.faces) + " faces, " +
        std::to_string(s.views) + " views in " + std::to_string(clock.seconds()) + " s; argmax face accuracy " +
        std::to_string(s.argmax_face_accuracy));
    nlohmann::json j = synth_summary_json(o, s);
    write_json(staged.path("synth.json"), j);
    staged.commit();
    return int(exit_ok);
  };
}

} // namespace sml::cli
