// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_BENCH_SEGMENTATION_H
#define SML_DEMO_BENCH_SEGMENTATION_H

// sml bench --segmentation-scene DIR: the segmentation stage in seconds per
// megapixel (threads, one network per thread or one shared, float16 or
// float32 scores) and `sml label --images` end to end on a real scene.

#include <sml/segmentation.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace sml::cli {

struct Segmentation_bench_args
{
  std::filesystem::path scene;   ///< classes.txt, sparse/, a mesh and the photos
  std::filesystem::path images;  ///< the photos (empty: SCENE/images)
  std::string model = default_segmentation_model;
  std::size_t photos = 10;       ///< photos segmented per configuration (the first ones by name)
  std::vector<int> threads{1, 2};
  int repeat = 1;
  bool label = true;             ///< also time `sml label --images` on the whole scene
  std::filesystem::path cache;   ///< where the label runs write
};

/// Prints the tables and returns the measurements (for --json).
nlohmann::json run_segmentation_bench(const Segmentation_bench_args& a, const std::string& exe);

} // namespace sml::cli

#endif // SML_DEMO_BENCH_SEGMENTATION_H
