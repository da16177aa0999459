// SPDX-License-Identifier: GPL-3.0-or-later
// sml bench --segmentation-scene DIR: seconds per megapixel of the
// segmentation stage, and `sml label --images` end to end (a child process per
// run, so that its peak memory is its own).
#include "bench_segmentation.h"

#include "bench_process.h"
#include "command.h"

#include <sml/error.h>
#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>
#include <sml/segmentation.h>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cstdio>
#include <map>

namespace sml::cli {

namespace {

struct Config
{
  int threads = 1;
  int networks = 0;  // 0: one per thread
  Likelihood_image::Storage storage = Likelihood_image::Storage::float16;
  std::string name() const
  {
    return std::to_string(threads) + " thread(s), " + (networks ? std::to_string(networks) + " network" : "network/thread") +
           ", " + (storage == Likelihood_image::Storage::float16 ? "float16" : "float32");
  }
};

struct Sample
{
  double wall = 0, megapixels = 0;
  Network_likelihood_source::Totals totals;
  int networks_created = 0;
};

Sample segment_photos(const Config& c, const std::filesystem::path& description, const std::vector<Class_info>& classes,
                      const std::vector<View>& views, const std::filesystem::path& images)
{
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, std::size_t(c.threads));
  Segmentation_options o;
  o.max_networks = c.networks;
  o.storage = c.storage;
  auto model = std::make_shared<const Segmentation_model>(description, std::filesystem::path(), classes, o);
  const int C = model->num_classes();
  {
    // The first forward pass of a network allocates its buffers: one photo per
    // thread at once first (each thread makes its copy), not counted.
    const Network_likelihood_source warm(model, images);
    tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, std::size_t(c.threads), 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) warm.load(i % views.size(), views[i % views.size()], C);
      },
      tbb::simple_partitioner());
  }
  const Network_likelihood_source source(model, images);
  Stopwatch wall;
  tbb::parallel_for(
    tbb::blocked_range<std::size_t>(0, views.size(), 1),
    [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) source.load(i, views[i], C);
    },
    tbb::simple_partitioner());
  Sample s;
  s.wall = wall.seconds();
  s.totals = source.totals();
  s.megapixels = s.totals.megapixels;
  s.networks_created = model->networks_created();
  return s;
}

} // namespace

nlohmann::json run_segmentation_bench(const Segmentation_bench_args& a, const std::string& exe)
{
  const std::vector<Class_info> classes = read_classes(a.scene / "classes.txt");
  std::vector<View> views = read_colmap_model(a.scene / "sparse");
  if (views.empty()) throw Input_error(a.scene / "sparse", "no image: expected at least one calibrated view");
  const std::filesystem::path images = a.images.empty() ? a.scene / "images" : a.images;
  std::sort(views.begin(), views.end(), [](const View& x, const View& y) { return x.name < y.name; });
  const std::size_t all_views = views.size();
  if (views.size() > a.photos) views.resize(a.photos);
  const std::filesystem::path description = find_segmentation_model(a.model);

  std::vector<Config> configs;
  for (const int t : a.threads) configs.push_back({t, 0, Likelihood_image::Storage::float16});
  if (a.threads.back() > 1) {
    configs.push_back({a.threads.back(), 1, Likelihood_image::Storage::float16});
    configs.push_back({a.threads.back(), 0, Likelihood_image::Storage::float32});
  }
  std::printf("\nsegmentation: %s, %zu photo(s) of %s (%dx%d), %d round(s); load average %s\n",
              description.string().c_str(), views.size(), images.string().c_str(), views.front().camera.width,
              views.front().camera.height, a.repeat, load_average().c_str());
  std::fflush(stdout);
  // Rounds interleave the configurations: the machine's speed drifts.
  std::vector<std::vector<Sample>> samples(configs.size());
  for (int r = 0; r < a.repeat; ++r)
    for (std::size_t k = 0; k < configs.size(); ++k) {
      samples[k].push_back(segment_photos(configs[k], description, classes, views, images));
      log("segmentation " + configs[k].name() + " round " + std::to_string(r + 1) + ": " +
          std::to_string(samples[k].back().wall) + " s");
    }
  nlohmann::json out;
  out["model"] = description.string();
  out["photos"] = views.size();
  out["width"] = views.front().camera.width;
  out["height"] = views.front().camera.height;
  std::map<std::string, double> spm;  // median seconds per megapixel, by config
  for (std::size_t k = 0; k < configs.size(); ++k) {
    std::vector<double> per_mp, read, pre, wait, fwd, sc;
    for (const Sample& s : samples[k]) {
      const double n = double(s.totals.views);
      per_mp.push_back(s.wall / s.megapixels);
      read.push_back(s.totals.read / n);
      pre.push_back(s.totals.network.preprocess / n);
      wait.push_back(s.totals.network.wait / n);
      fwd.push_back(s.totals.network.forward / n);
      sc.push_back(s.totals.network.scores / n);
    }
    const Sample& s = samples[k].front();
    spm[configs[k].name()] = median(per_mp);
    std::printf("  %-42s %6.1f MP: %.4f s/MP (%.2f s per photo); per photo read %.3f, preprocess %.3f, wait %.3f, "
                "forward %.3f, scores %.3f s; %d network(s) made\n",
                configs[k].name().c_str(), s.megapixels, median(per_mp), median(per_mp) * s.megapixels / views.size(),
                median(read), median(pre), median(wait), median(fwd), median(sc), s.networks_created);
    std::vector<double> walls;
    for (const Sample& x : samples[k]) walls.push_back(x.wall);
    out["configurations"].push_back({{"threads", configs[k].threads},
                                     {"networks", configs[k].networks},
                                     {"storage", configs[k].storage == Likelihood_image::Storage::float16 ? "float16"
                                                                                                           : "float32"},
                                     {"megapixels", s.megapixels},
                                     {"walls", walls},
                                     {"seconds_per_megapixel", median(per_mp)},
                                     {"per_photo", {{"read", median(read)}, {"preprocess", median(pre)},
                                                    {"wait", median(wait)}, {"forward", median(fwd)},
                                                    {"scores", median(sc)}}},
                                     {"networks_created", s.networks_created}});
  }
  if (a.threads.size() > 1) {
    // Median of the per-round ratios (the runs of a round are adjacent in time).
    std::vector<double> ratio;
    for (int r = 0; r < a.repeat; ++r) ratio.push_back(samples[0][std::size_t(r)].wall / samples[a.threads.size() - 1][std::size_t(r)].wall);
    std::printf("  speed-up %d -> %d threads: %.2fx\n", a.threads.front(), a.threads.back(), median(ratio));
    out["thread_speedup"] = median(ratio);
  }

  if (a.label) {
    std::printf("\nsml label --images on %s: %zu views, end to end (own process)\n", a.scene.string().c_str(),
                all_views);
    std::fflush(stdout);
    make_output_dir(a.cache);
    for (const int t : a.threads) {
      std::vector<double> walls, cpus, rss, data, seg, solve;
      for (int r = 0; r < a.repeat; ++r) {
        const std::filesystem::path dir = a.cache / ("segmentation_label_t" + std::to_string(t));
        const Child_usage c = run_child({exe, "--quiet", "--threads", std::to_string(t), "label", "--scene",
                                         a.scene.string(), "--images", images.string(), "--segmentation-model",
                                         description.string(), "--out", dir.string()},
                                        a.cache / ("segmentation_label_t" + std::to_string(t) + ".log"));
        if (c.exit_code != 0)
          throw Output_error("sml label --images failed (exit " + std::to_string(c.exit_code) + "), see " +
                             (a.cache / ("segmentation_label_t" + std::to_string(t) + ".log")).string());
        const nlohmann::json report = nlohmann::json::parse(read_text(dir / "report.json"));
        walls.push_back(c.wall);
        cpus.push_back(c.cpu);
        rss.push_back(c.max_rss_mib);
        data.push_back(report["seconds"]["data_term"].get<double>());
        const auto& ss = report["segmentation"]["seconds_summed_over_views"];
        seg.push_back(ss["read"].get<double>() + ss["preprocess"].get<double>() + ss["wait"].get<double>() +
                      ss["forward"].get<double>() + ss["scores"].get<double>());
        const auto& sec = report["seconds"];
        solve.push_back(sec["graph"].get<double>() + sec["coarse"].get<double>() + sec["prior"].get<double>() +
                        sec["fine"].get<double>());
        log("label --images threads " + std::to_string(t) + " run " + std::to_string(r + 1) + ": " +
            std::to_string(c.wall) + " s");
      }
      std::printf("  %d thread(s): wall %.2f s, CPU %.2f s, peak %.0f MiB; data term %.2f s (segmentation summed over "
                  "views %.2f s), graph+solves+prior %.2f s\n",
                  t, median(walls), median(cpus), median(rss), median(data), median(seg), median(solve));
      out["label"].push_back({{"threads", t},
                              {"walls", walls},
                              {"wall", median(walls)},
                              {"cpu", median(cpus)},
                              {"peak_mib", median(rss)},
                              {"data_term", median(data)},
                              {"segmentation_summed", median(seg)},
                              {"solve", median(solve)}});
    }
  }
  return out;
}

} // namespace sml::cli
