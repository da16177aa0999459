// SPDX-License-Identifier: GPL-3.0-or-later
#include "memory_estimate.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sml::cli {

std::uint64_t default_memory_limit()
{
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemTotal:") return kb * 1024 / 10 * 8;
  return 0;
}

std::uint64_t parse_memory_size(const std::string& text)
{
  std::size_t end = 0;
  double value = 0;
  try {
    value = std::stod(text, &end);
  } catch (const std::exception&) {
    throw CLI::ValidationError("--max-memory", "expected a size such as 4G, 500M or 1000000, got " + text);
  }
  const std::string suffix = text.substr(end);
  double scale = 1;
  if (suffix == "K" || suffix == "k") scale = 1024.0;
  else if (suffix == "M" || suffix == "m") scale = 1024.0 * 1024;
  else if (suffix == "G" || suffix == "g") scale = 1024.0 * 1024 * 1024;
  else if (suffix == "T" || suffix == "t") scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!suffix.empty())
    throw CLI::ValidationError("--max-memory", "unknown unit '" + suffix + "', expected K, M, G or T");
  if (!(value > 0) || !std::isfinite(value)) throw CLI::ValidationError("--max-memory", "must be positive, got " + text);
  return static_cast<std::uint64_t>(value * scale);
}

// Calibrated with /usr/bin/time -v (maximum resident set size) on synthesized
// street scenes, --threads 2 (see doc/manual.md, "Memory"):
//   20k / 100k / 400k faces, 2 views of 320x240 uint8: 63 / 113 / 301 MB -> ~640 bytes per face;
//   20k faces, 2 views float32 1600x1200 / 3200x2400: 143 / 413 MB -> per view in flight,
//   the likelihood image plus 8 bytes per pixel (face-ID and depth buffers).
// The constants round these up (700 B/face, 64 MB base) and the total gets 25%
// of headroom, so that the estimate errs on the side of refusing.
std::uint64_t estimate_label_peak_bytes(const Scene& scene, unsigned threads)
{
  const std::uint64_t faces = scene.mesh.number_of_faces();
  const std::uint64_t classes = static_cast<std::uint64_t>(std::max(1, scene.num_classes()));
  std::uint64_t largest_view = 0;
  for (const View& v : scene.views) {
    const std::uint64_t pixels = std::uint64_t(v.camera.width) * std::uint64_t(v.camera.height);
    std::uint64_t image = 0;
    std::error_code ec;
    if (!v.likelihood_path.empty()) {
      const std::uintmax_t size = std::filesystem::file_size(v.likelihood_path, ec);
      image = ec ? 0 : std::uint64_t(size);
      if (v.likelihood_path.extension() != ".npy") image = std::max(image, pixels); // decoded PNG: a byte per pixel
    }
    largest_view = std::max(largest_view, image + 8 * pixels);
  }
  const std::uint64_t in_flight = std::max<std::uint64_t>(1, std::min<std::uint64_t>(threads, scene.views.size()));
  const std::uint64_t base = 64ull << 20;
  const std::uint64_t per_face = 700 + 16 * classes;
  const std::uint64_t peak = base + per_face * faces + in_flight * largest_view;
  return peak + peak / 4;
}

std::string format_bytes(std::uint64_t bytes)
{
  std::ostringstream s;
  s.precision(3);
  s << double(bytes) / double(1ull << 20) << " MiB";
  return s.str();
}

} // namespace sml::cli
