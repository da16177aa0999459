// SPDX-License-Identifier: GPL-3.0-or-later
#include "segmentation_args.h"

#include "command.h"
#include "number_checks.h"

#include <algorithm>

namespace sml::cli {

void add_segmentation_options(CLI::App* cmd, Segmentation_args& a, CLI::Option* model)
{
  std::vector<CLI::Option*> added;
  added.push_back(cmd->add_option("--class-map", a.class_map,
                                  "Class map (JSON): network classes to the scene's classes or 'ignore' (default: the "
                                  "one beside the model whose \"model\" is it and whose \"target_classes\" are the "
                                  "scene's classes)"));
  added.push_back(cmd->add_option("--likelihood-scale", a.options.scale,
                                  "Size of the scores: the photo's size times this factor")
                    ->check(finite_number(1e-3, 16.0))
                    ->capture_default_str());
  added.push_back(cmd->add_option("--max-ignored", a.options.max_ignored,
                                  "A pixel whose ignored share (classes mapped to 'ignore') exceeds this has no "
                                  "evidence (all-zero scores)")
                    ->check(finite_number(0.0, 1.0))
                    ->capture_default_str());
  added.push_back(cmd->add_option("--likelihood-dtype", a.dtype, "Storage of the scores in memory and in .npy files")
                    ->check(CLI::IsMember({"float16", "float32"}))
                    ->capture_default_str());
  added.push_back(cmd->add_option("--networks", a.options.max_networks,
                                  "Copies of the network run at once (0: one per thread; 1: one at a time, less "
                                  "memory, slower)")
                    ->check(CLI::Range(0, 1024))
                    ->capture_default_str());
  if (model)
    for (CLI::Option* o : added) o->needs(model);
}

std::filesystem::path classes_file_of(const Segmentation_args& a, const std::filesystem::path& scene,
                                      const std::filesystem::path& flag)
{
  if (!flag.empty()) return flag;
  const std::filesystem::path own = scene / "classes.txt";
  std::error_code ec;
  if (a.images.empty() || a.model.empty() || std::filesystem::exists(own, ec)) return own;
  const std::filesystem::path beside = find_segmentation_model(a.model.string()).parent_path() / "classes.txt";
  if (!std::filesystem::is_regular_file(beside, ec)) return own;  // the usual "missing" error
  log("the scene has no classes.txt: the classes of the segmentation model, " + beside.string());
  return beside;
}

std::shared_ptr<const Segmentation_model> load_segmentation_model(const Segmentation_args& a,
                                                                  const std::vector<Class_info>& classes)
{
  Segmentation_options o = a.options;
  o.storage = a.dtype == "float32" ? Likelihood_image::Storage::float32 : Likelihood_image::Storage::float16;
  const std::filesystem::path description = find_segmentation_model(a.model.string());
  auto model = std::make_shared<const Segmentation_model>(description, a.class_map, classes, o);
  log("segmentation model " + description.string() + " (" + model->description().name + "), class map " +
      model->class_map().file.string() + (a.class_map.empty() ? " (default)" : ""));
  return model;
}

nlohmann::json segmentation_json(const Segmentation_model& model, const Segmentation_args& a)
{
  const Segmentation_model_description& d = model.description();
  nlohmann::json map = nlohmann::json::object();
  for (std::size_t k = 0; k < d.classes.size(); ++k) {
    const int t = model.class_map().target[k];
    map[d.classes[k]] = t;  // a scene class index, or -1: ignored
  }
  return {{"model", a.model.string()},
          {"description", d.file.string()},
          {"network", d.network.string()},
          {"name", d.name},
          {"input", {d.input_width, d.input_height}},
          {"class_map", model.class_map().file.string()},
          {"class_map_default", a.class_map.empty()},
          {"targets", map},
          {"max_ignored", model.options().max_ignored},
          {"likelihood_scale", model.options().scale},
          {"likelihood_dtype", a.dtype},
          {"networks", model.options().max_networks}};
}

// The network's own buffers come from the model description
// (memory.bytes_per_input_pixel). ESPNet's 300 was calibrated with
// /usr/bin/time -v (maximum resident set size) on `sml segment` over
// fountain-P11's 3072x2048 photos at 1152x768, float16: 542 MB with --threads
// 1, 945 MB with --threads 2, so about 400 MB per view in flight, of which
// about 170 MB are the buffers counted below (photo, network input, logits,
// class masses, scores) and the rest, about 260 bytes per input pixel, the
// network's; ESPNetv2's 600 from `sml label --images` on 30 such photos with 2
// threads: 1434 MiB against ESPNet's 983 MiB, about 225 MiB more per network
// (567 bytes per input pixel). Rounded up, to err on the side of refusing.
// Each buffer is counted as if all were alive at once.
std::uint64_t segmentation_peak_bytes(const Segmentation_model& model, const std::vector<View>& views,
                                      unsigned in_flight)
{
  const Segmentation_model_description& d = model.description();
  const std::uint64_t network_bytes_per_input_pixel = std::uint64_t(d.memory_bytes_per_input_pixel);
  const std::uint64_t input = std::uint64_t(d.input_width) * std::uint64_t(d.input_height);
  const std::uint64_t output = d.output_width > 0 && d.output_height > 0
                                 ? std::uint64_t(d.output_width) * std::uint64_t(d.output_height)
                                 : input;  // not in the description: as large as the input
  std::uint64_t photo = 0;
  for (const View& v : views) photo = std::max(photo, std::uint64_t(v.camera.width) * std::uint64_t(v.camera.height));
  const std::uint64_t C = std::uint64_t(model.num_classes());
  const double s = model.options().scale;
  const std::uint64_t scores = std::uint64_t(double(photo) * s * s) * C *
                               (model.options().storage == Likelihood_image::Storage::float32 ? 4 : 2);
  const std::uint64_t per_view = photo * 3 + input * 12 + output * 4 * (std::uint64_t(d.output_channels) + C + 1) +
                                 scores;
  const std::uint64_t views_in_flight = std::max(1u, in_flight);
  const std::uint64_t networks = model.options().max_networks > 0
                                   ? std::min<std::uint64_t>(views_in_flight, std::uint64_t(model.options().max_networks))
                                   : views_in_flight;
  return views_in_flight * per_view + networks * input * network_bytes_per_input_pixel;
}

} // namespace sml::cli
