// SPDX-License-Identifier: GPL-3.0-or-later
// sml segment --scene DIR --images DIR --model FILE [--class-map FILE] [--out DIR] ... (sml segment --help)
// The scores of every view made from its photo by a segmentation network,
// written as likelihoods/<stem>.npy: the files `sml label` then reads.
#include "command.h"
#include "progress.h"
#include "segmentation_args.h"

#include <sml/atomic_file.h>
#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>
#include <sml/segmentation.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <fstream>
#include <mutex>

namespace sml::cli {

namespace {

/// Share of the pixels with evidence, and of each class's argmax among them.
nlohmann::json score_summary(const Likelihood_image& im, const std::vector<Class_info>& classes)
{
  std::vector<std::size_t> count(classes.size(), 0);
  std::size_t evidence = 0;
  for (int y = 0; y < im.height(); ++y)
    for (int x = 0; x < im.width(); ++x) {
      const int c = im.argmax(x, y);
      if (c < 0) continue;
      ++evidence;
      ++count[std::size_t(c)];
    }
  const double pixels = double(im.width()) * double(im.height());
  nlohmann::json shares = nlohmann::json::object();
  for (std::size_t c = 0; c < classes.size(); ++c)
    shares[classes[c].name] = evidence > 0 ? double(count[c]) / double(evidence) : 0.0;
  return {{"evidence_share", double(evidence) / pixels}, {"argmax_share", shares}};
}

} // namespace

Run add_segment_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path scene, out, cameras, classes;
    Segmentation_args seg;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
    "segment", "Make each view's likelihoods from its photo with a segmentation network (OpenCV DNN)");
  cmd->add_option("--scene", a->scene, "Scene folder (doc/scene_format.md): classes.txt and sparse/ are read")
    ->required();
  cmd->add_option("--images", a->seg.images,
                  "Photos folder: the photo of a view is IMAGES/NAME (NAME of images.txt; default SCENE/images)");
  a->seg.model = default_segmentation_model;
  cmd->add_option("--model,--segmentation-model", a->seg.model,
                  "Model description (JSON, doc/manual.md), or the name of an installed model")
    ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder of the <stem>.npy files (default SCENE/likelihoods)");
  cmd->add_option("--cameras", a->cameras, "COLMAP model folder (text or binary) instead of SCENE/sparse");
  cmd->add_option("--classes", a->classes,
                  "Classes file instead of SCENE/classes.txt (default without SCENE/classes.txt: the one beside the "
                  "model)");
  add_segmentation_options(cmd, a->seg);  // --model has a default here

  return [a]() {
    Stopwatch total;
    if (a->seg.images.empty()) a->seg.images = a->scene / "images";
    const std::filesystem::path classes_file = classes_file_of(a->seg, a->scene, a->classes);
    const std::vector<Class_info> classes = read_classes(classes_file);
    const std::filesystem::path sparse = a->cameras.empty() ? a->scene / "sparse" : a->cameras;
    const std::vector<View> views = read_colmap_model(sparse);
    if (views.empty()) throw Input_error(sparse, "no image: expected at least one calibrated view");
    const std::shared_ptr<const Segmentation_model> model = load_segmentation_model(a->seg, classes);
    const Network_likelihood_source source(model, a->seg.images);
    const std::filesystem::path out = a->out.empty() ? a->scene / "likelihoods" : a->out;
    make_output_dir(out);
    log("segmenting " + std::to_string(views.size()) + " views into " + out.string());

    // All files or none: written into a staging folder inside --out, moved
    // into place when every view is done. Views run in parallel, one per
    // thread, each with its own copy of the network.
    Staged_output_folder staged(out);
    std::vector<nlohmann::json> reports(views.size());
    std::mutex progress_mutex;
    Progress progress("segmentation, views");
    std::size_t done = 0;
    tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, views.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const View& view = views[i];
          Stopwatch clock;
          const std::optional<Likelihood_image> scores = source.load(i, view, int(classes.size()));
          const double seconds = clock.lap();
          const std::filesystem::path file = staged.path(view.stem + ".npy");
          create_output_folders(file.parent_path());
          write_likelihood_npy(file, *scores);
          reports[i] = {{"name", view.name},
                        {"image", source.origin(i, view).string()},
                        {"likelihoods", staged.final_path(file).string()},
                        {"width", scores->width()},
                        {"height", scores->height()},
                        {"seconds", {{"segment", seconds}, {"write", clock.lap()}}}};
          reports[i].update(score_summary(*scores, classes));
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress.update(++done, views.size());
        }
      },
      tbb::simple_partitioner());
    progress.finish();

    nlohmann::json report;
    report["command"] = "segment";
    report["inputs"] = {{"scene", a->scene.string()},
                        {"classes_file", classes_file.string()},
                        {"images", a->seg.images.string()},
                        {"views", views.size()}};
    report["parameters"] = segmentation_json(*model, a->seg);
    report["parameters"]["networks_created"] = model->networks_created();
    report["views"] = reports;
    report["seconds"] = {{"total", total.seconds()}};
    write_json(staged.path("segmentation.json"), report);
    staged.commit();
    log("wrote " + std::to_string(views.size()) + " likelihood files in " + std::to_string(total.seconds()) + " s");
    return int(exit_ok);
  };
}

} // namespace sml::cli
