// SPDX-License-Identifier: GPL-3.0-or-later
// Seconds per megapixel of the segmentation source, with 1 and 2 threads, one
// copy of the network per thread or one behind the pool's lock, float16 or
// float32 scores. A measurement, not a check: skipped unless
// SML_SEGMENTATION_IMAGES names a folder of photos (e.g. fountain-P11's
// images); SML_SEGMENTATION_COUNT photos of it are used (default 10),
// SML_SEGMENTATION_REPEAT rounds (default 1).
//   SML_SEGMENTATION_IMAGES=/path/to/images ./test_segmentation --gtest_filter='Segmentation_speed.*'
#include "segmentation/test_pictures.h"

#include <sml/segmentation.h>

#include <gtest/gtest.h>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <mutex>

namespace {

namespace fs = std::filesystem;

TEST(Segmentation_speed, seconds_per_megapixel)
{
  const char* folder = std::getenv("SML_SEGMENTATION_IMAGES");
  if (!folder) GTEST_SKIP() << "set SML_SEGMENTATION_IMAGES to a folder of photos to measure";
  const std::size_t count = std::getenv("SML_SEGMENTATION_COUNT") ? std::stoul(std::getenv("SML_SEGMENTATION_COUNT")) : 10;
  std::vector<fs::path> photos;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.path().extension() == ".jpg" || e.path().extension() == ".png") photos.push_back(e.path());
  std::sort(photos.begin(), photos.end());
  if (photos.size() > count) photos.resize(count);
  ASSERT_FALSE(photos.empty());

  struct Config
  {
    int threads, networks;
    sml::Likelihood_image::Storage storage;
  };
  using Storage = sml::Likelihood_image::Storage;
  // SML_SEGMENTATION_REPEAT rounds of every configuration, interleaved (the
  // machine's speed drifts between runs).
  const int rounds = std::getenv("SML_SEGMENTATION_REPEAT") ? std::atoi(std::getenv("SML_SEGMENTATION_REPEAT")) : 1;
  std::vector<Config> configs;
  for (int r = 0; r < rounds; ++r)
    for (const Config& c : {Config{1, 0, Storage::float16}, Config{2, 0, Storage::float16},
                            Config{2, 1, Storage::float16}, Config{2, 0, Storage::float32},
                            Config{1, 0, Storage::float32}})
      configs.push_back(c);
  std::cout << std::fixed << std::setprecision(3);
  for (const Config& c : configs) {
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, std::size_t(c.threads));
    sml::Segmentation_options o;
    o.max_networks = c.networks;
    o.storage = c.storage;
    const sml::Segmentation_model model(sml_test::espnet_model(), sml_test::espnet_class_map(),
                                        sml_test::outdoor_classes(), o);
    // The first forward pass of a network allocates its buffers: one photo
    // per thread first, at once (so that each thread's copy is made), not counted.
    tbb::parallel_for(
      tbb::blocked_range<int>(0, c.threads, 1),
      [&](const tbb::blocked_range<int>&) { model.segment_file(photos.front()); }, tbb::simple_partitioner());
    std::mutex mutex;
    sml::Segmentation_timing sum;
    double read = 0, megapixels = 0;
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, photos.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const auto t0 = std::chrono::steady_clock::now();
          const cv::Mat photo = cv::imread(photos[i].string(), cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
          const double r_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          sml::Segmentation_timing t;
          const sml::Likelihood_image im =
            model.segment(photo.data, photo.cols, photo.rows, photo.step, photo.cols, photo.rows, &t);
          std::lock_guard<std::mutex> lock(mutex);
          read += r_s;
          megapixels += photo.cols * double(photo.rows) / 1e6;
          sum.preprocess += t.preprocess;
          sum.wait += t.wait;
          sum.forward += t.forward;
          sum.scores += t.scores;
        }
      },
      tbb::simple_partitioner());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double n = double(photos.size());
    std::cout << "[ speed   ] threads " << c.threads << ", networks " << (c.networks ? std::to_string(c.networks) : "per thread")
              << " (" << model.networks_created() << " made), " << (c.storage == Storage::float16 ? "float16" : "float32")
              << ": " << photos.size() << " photos, " << megapixels << " MP in " << wall << " s = "
              << wall / megapixels << " s/MP; per photo: read " << read / n << ", preprocess " << sum.preprocess / n
              << ", wait " << sum.wait / n << ", forward " << sum.forward / n << ", scores " << sum.scores / n << " s"
              << std::endl;
  }
}

} // namespace
