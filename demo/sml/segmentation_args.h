// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_SEGMENTATION_ARGS_H
#define SML_DEMO_SEGMENTATION_ARGS_H

// The options of the segmentation network, shared by `sml segment` and
// `sml label --images DIR --segmentation-model FILE`, bound to a default
// Segmentation_options so that the program's defaults are the library's.

#include <sml/scene.h>
#include <sml/segmentation.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace sml::cli {

struct Segmentation_args
{
  std::filesystem::path images, model, class_map;
  Segmentation_options options;
  std::string dtype = options.storage == Likelihood_image::Storage::float32 ? "float32" : "float16";
};

/// Registers --class-map, --likelihood-scale, --max-ignored, --likelihood-dtype
/// and --networks on `cmd`; each needs `model` when it is given.
void add_segmentation_options(CLI::App* cmd, Segmentation_args& a, CLI::Option* model = nullptr);

/// The classes file of a run: `flag` when given; else SCENE/classes.txt, except
/// when the scores come from a network (`a.images` given) and the scene has
/// none: then the `classes.txt` beside the model (the classes its default class
/// map is for), logged as such.
std::filesystem::path classes_file_of(const Segmentation_args& a, const std::filesystem::path& scene,
                                      const std::filesystem::path& flag);

/// The model for the scene's `classes` with the options of the flags (the
/// class map: --class-map, else the default one beside the model); logs which.
std::shared_ptr<const Segmentation_model> load_segmentation_model(const Segmentation_args& a,
                                                                  const std::vector<Class_info>& classes);

/// The model, the class map and the options, for report.json.
nlohmann::json segmentation_json(const Segmentation_model& model, const Segmentation_args& a);

/// What the segmentation of one view adds to the peak memory of a run that
/// segments `in_flight` views at once (the photo, its float copy, the network's
/// input and output, the network's own buffers, the scores), for the largest
/// camera of `views`.
std::uint64_t segmentation_peak_bytes(const Segmentation_model& model, const std::vector<View>& views,
                                      unsigned in_flight);

} // namespace sml::cli

#endif // SML_DEMO_SEGMENTATION_ARGS_H
