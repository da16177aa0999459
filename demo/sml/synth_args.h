// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_SYNTH_ARGS_H
#define SML_DEMO_SYNTH_ARGS_H

// The synthesizer's options on the command line, shared by `sml synth` and `sml demo`.

#include "number_checks.h"

#include <sml/synth/synthesize.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace sml::cli {

struct Synth_args
{
  std::filesystem::path out;
  std::string preset = "street", dtype = "uint8", level;
  std::uint64_t seed = 1;
  double difficulty = 1.0, confusion = 1.0;
  std::size_t faces = 200000;
  int views = 10, width = 1600, height = 1200;

  synth::Synth_options options() const
  {
    synth::Synth_options o;
    synth::parse_preset(preset, o.preset);
    synth::parse_likelihood_dtype(dtype, o.dtype);
    o.seed = seed;
    o.difficulty = difficulty;
    o.confusion = confusion;
    synth::Difficulty_level l;
    if (!level.empty() && synth::parse_difficulty_level(level, l)) o.confusion = synth::level_confusion(o.preset, l);
    o.faces = faces;
    o.views = views;
    o.width = width;
    o.height = height;
    return o;
  }
};

inline void add_synth_options(CLI::App& cmd, Synth_args& a)
{
  cmd.add_option("--preset", a.preset, "street | fountain | courtyard | failure")
    ->check(CLI::IsMember({"street", "fountain", "courtyard", "failure"}))->capture_default_str();
  cmd.add_option("--seed", a.seed, "Random seed (same seed, same scene)")->capture_default_str();
  cmd.add_option("--difficulty", a.difficulty, "Noise of the simulated classifier (1 = default)")
    ->check(finite_number(0.0, 10.0))->capture_default_str();
  CLI::Option* confusion =
    cmd.add_option("--confusion", a.confusion,
                   "Scales only the clustered, view-shared errors of the simulated classifier (3D confusion field, "
                   "class-specific confusions, per-view blobs); 1 = the preset")
      ->check(finite_number(0.0, 10.0))->capture_default_str();
  cmd.add_option("--level", a.level,
                 "base | hard | harder: the preset's calibrated --confusion, argmax pixel accuracy about 0.055 "
                 "(hard) or 0.15 (harder) below the preset's (street 0.61 -> 0.55, 0.46); base = the preset")
    ->check(CLI::IsMember({"base", "hard", "harder"}))->excludes(confusion);
  cmd.add_option("--faces", a.faces, "Approximate number of faces")->check(CLI::Range(std::size_t(100), std::size_t(100000000)))->capture_default_str();
  cmd.add_option("--views", a.views, "Number of views")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd.add_option("--width", a.width, "Image width")->check(CLI::Range(16, 20000))->capture_default_str();
  cmd.add_option("--height", a.height, "Image height")->check(CLI::Range(16, 20000))->capture_default_str();
  cmd.add_option("--dtype", a.dtype, "Likelihood dtype: uint8 | float16 | float32")
    ->check(CLI::IsMember({"uint8", "float16", "float32"}))->capture_default_str();
}

inline nlohmann::json synth_summary_json(const synth::Synth_options& o, const synth::Synth_summary& s)
{
  nlohmann::json seconds = nlohmann::json::object();
  for (const auto& kv : s.seconds) seconds[kv.first] = kv.second;
  return {{"command", "synth"},
          {"parameters",
           {{"preset", synth::preset_name(o.preset)},
            {"seed", o.seed},
            {"difficulty", o.difficulty},
            {"confusion", o.confusion},
            {"faces", o.faces},
            {"views", o.views},
            {"width", o.width},
            {"height", o.height},
            {"dtype", synth::likelihood_dtype_name(o.dtype)}}},
          {"faces", s.faces},
          {"vertices", s.vertices},
          {"views", s.views},
          {"class_faces", s.class_faces},
          {"faces_seen", s.faces_seen},
          {"argmax_face_accuracy", s.argmax_face_accuracy},
          {"argmax_class_recall", s.argmax_class_recall},
          {"labelled_pixels", s.labelled_pixels},
          {"argmax_pixel_accuracy", s.argmax_pixel_accuracy},
          {"seconds", seconds}};
}

} // namespace sml::cli

#endif // SML_DEMO_SYNTH_ARGS_H
