// SPDX-License-Identifier: GPL-3.0-or-later
#include "memory_estimate.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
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

namespace {

/// What a view's scores take in memory while the data term holds them, and
/// the size at which its face-ID and depth buffers are rendered: the scores'
/// own size (Camera::scaled_to), never the camera's.
struct View_scores
{
  std::uint64_t width = 0, height = 0;
  std::uint64_t bytes = 0;  ///< the image in memory, decoding buffers included
};

std::uint32_t big_endian_32(const unsigned char* p)
{
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

/// (H, W) of a .npy file from its header: "'shape': (H, W, C)". False when the
/// header cannot be read that way (the data term will say what is wrong).
bool npy_shape(const std::filesystem::path& path, std::uint64_t& width, std::uint64_t& height)
{
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  const std::size_t key = head.find("'shape'");
  if (key == std::string::npos) return false;
  const std::size_t open = head.find('(', key);
  if (open == std::string::npos) return false;
  char* end = nullptr;
  const char* p = head.c_str() + open + 1;
  const unsigned long long h = std::strtoull(p, &end, 10);
  if (end == p) return false;
  p = end;
  while (*p == ' ' || *p == ',') ++p;
  const unsigned long long w = std::strtoull(p, &end, 10);
  if (end == p) return false;
  width = w;
  height = h;
  return true;
}

/// Width, height and decoded bytes per pixel (channels times bytes per
/// sample, as OpenCV decodes it: a palette PNG becomes BGR) from a PNG's IHDR.
bool png_size(const std::filesystem::path& path, std::uint64_t& width, std::uint64_t& height,
              std::uint64_t& bytes_per_pixel)
{
  std::ifstream in(path, std::ios::binary);
  unsigned char head[26] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  if (in.gcount() != std::streamsize(sizeof head) || std::memcmp(head + 12, "IHDR", 4) != 0) return false;
  width = big_endian_32(head + 16);
  height = big_endian_32(head + 20);
  const int depth = head[24], colour = head[25];
  const std::uint64_t channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 3 ? 3 : colour == 4 ? 2 : 4;
  bytes_per_pixel = channels * (depth == 16 ? 2 : 1);
  return true;
}

View_scores scores_of(const View& v, double network_scale)
{
  View_scores s;
  std::error_code ec;
  if (v.likelihood_path.empty()) {
    // Scores made in memory (a network's, --images): the camera's size times
    // the scale; the network's own buffers are counted by its estimate.
    s.width = std::uint64_t(std::llround(std::max(1.0, v.camera.width * network_scale)));
    s.height = std::uint64_t(std::llround(std::max(1.0, v.camera.height * network_scale)));
    return s;
  }
  const std::uintmax_t size = std::filesystem::file_size(v.likelihood_path, ec);
  const std::uint64_t file_bytes = ec ? 0 : std::uint64_t(size);
  if (v.likelihood_path.extension() == ".npy") {
    s.bytes = file_bytes;  // the body is read as is
    // A header that cannot be read fails in the data term (exit 3); until
    // then, at least a byte per pixel bounds the buffers.
    if (!npy_shape(v.likelihood_path, s.width, s.height)) s.width = file_bytes, s.height = 1;
    return s;
  }
  std::uint64_t decoded = 1;
  if (!png_size(v.likelihood_path, s.width, s.height, decoded)) return s;  // not a PNG: the data term says so
  s.bytes = s.width * s.height * (decoded + 1);  // OpenCV's decoded image, then one label byte per pixel
  return s;
}

} // namespace

// What `sml label` allocates (the code, with the sizes the data term really uses):
//  - once: the mesh, its flat arrays and adjacency, the geometry, the cost tables,
//    the prior's statistics: 130 + 16 C bytes per face, plus the program itself
//    (64 MiB);
//  - the solve: the Potts problem and the solver's flow graph of the faces being
//    solved, 280 bytes per face. Untiled, that is every face once (410 + 16 C per
//    face in all). Tiled, each region in flight (core plus halo, one per thread, the
//    largest first) has its own, so the solved faces are the sum S of the `threads`
//    largest regions; a tiled run also holds the incidence of the edges the regions
//    are restricted from, the plan and the strips: 54 more bytes per face of the mesh
//    (per_tiled_face; the regions read their terms from the cost tables, potts_terms.h).
//    Calibrated 2026-12-25, after that change (--tile-size auto, peaks from
//    /usr/bin/time): 1M faces, 10 views, --threads 2, halo 0 / 1: peaks 446 / 646 MiB,
//    estimates 716 / 991 (1.61 / 1.53x); 4M faces, 30 views, halo 0 with 1 and 2
//    threads, halo 1 with 2: 1265 / 1410 / 2122 MiB, estimates 1710 / 2160 / 3210
//    (1.35 / 1.53 / 1.51x); 20M faces, 60 views, halo 0 (33 tiles), one thread on each
//    of 2 MPI processes: 6149 MiB per process, estimate 8130 (1.32x). Before it, with
//    110 bytes (2026-12-25): 1M faces,
//    10 views, --threads 2, halo 0 / 1: peaks 503 / 675 MiB, estimates 782 / 1060
//    (1.55 / 1.57x); 4M faces, 30 views, halo 0 with 1 and 2 threads, halo 1 with 2:
//    1477 / 1623 / 2324 MiB, estimates 1980 / 2430 / 3470 (1.34 / 1.50 / 1.49x); 20M
//    faces, 60 views, halo 0, one thread on each of 2 MPI processes: 7210 MiB per
//    process, estimate 9470 (1.31x). Until then the estimate counted max(F, S) solved
//    faces, so tiles never lowered it. A step of `sml tiles` that solves nothing (plan,
//    run --tile K) counts none.
//    Calibrated with /usr/bin/time -v (maximum resident set size) on synthesized street
//    scenes (C = 4), 10 views of 1600x1200, --threads 2, 2026-12-18, after the flow
//    graph's reverse arcs became 4-byte indices (alpha_expansion.cpp): untiled, 250k /
//    1M / 4M / 20M faces peak at 214 / 611 / 2180 / 10361 MiB, estimates 319 / 870 /
//    3070 / 14800 (1.41-1.49x); tiled, 4M faces, --tile-size auto (33 tiles of one cell)
//    --halo 4, regions of the whole scene (S = 8M): peak 3573 MiB, 365 bytes per extra
//    solved face above the untiled peak, estimate 4410 (1.23x). `tiles run` of the tile
//    with the most views: 307 MiB (1M faces, 6 of 40 views) and 962 MiB (4M, 1 of 10),
//    estimates 536 and 1740 (1.75 / 1.8x). History: 700 + 16 C per face until
//    2026-12-17 (1.8x the peaks; it refused a 20M-facet run that fits in 24 GiB), then
//    480 + 16 C with 350 of it the solve's, whatever the tiling (tiled runs: 700 + 16 C
//    until 2026-12-18).
//  - per view in flight (--threads of them): the scores in memory (a .npy file's body;
//    a PNG decoded, then a byte per pixel), the face-ID and depth buffers, 8 bytes per
//    pixel AT THE SCORES' SIZE (accumulate_class_evidence renders each view with the
//    camera scaled to its likelihood image: a 100000x75000 camera with 320x240 maps
//    renders 320x240), the rasterizer's projected vertices and their stamps (28 bytes
//    per vertex), the faces it looks at, their row ranges and the flags (13 per face;
//    Raster_scratch, kept from view to view), the slot map (4 per face) and the view's
//    sums (at most every face: 8 + 8 C bytes);
//  - after the data term, --overlays renders one view at a time: its scores, buffers
//    and three RGB panels (about 20 bytes per pixel of the scores).
// The total gets 25% of headroom, so that the estimate errs on the side of refusing. (It
// also covers the file's coordinates that a mesh whose recentring would not give them back
// keeps, 24 bytes per vertex, about 12 per face: scene_format.md, "Recentring".)
// test/robustness/memory_estimate_test.cpp compares it with measured peaks.
namespace {

/// What a tiled run holds beside the regions' graphs, per face of the mesh:
/// the incidence of the edges the regions are restricted from, the tile plan
/// and the seam strips. (110 until the regions were read from the cost tables
/// (potts_terms.h) instead of a whole Potts_problem: 56 bytes a face less with
/// 4 classes, measured 2026-12-25.)
constexpr std::uint64_t per_tiled_face = 54;

/// The estimate with `solved(F)` faces in the solve's graphs at a time (0: no
/// solve) and `extra_per_face` more bytes for every face of the mesh.
template <class Solved_faces>
std::uint64_t estimate_peak_bytes(const Scene& scene, unsigned threads, double network_scale, Solved_faces solved_faces,
                                  std::uint64_t extra_per_face = 0)
{
  const std::uint64_t faces = scene.mesh.number_of_faces();
  const std::uint64_t vertices = scene.mesh.number_of_vertices();
  const std::uint64_t classes = static_cast<std::uint64_t>(std::max(1, scene.num_classes()));
  const std::uint64_t per_view_mesh = 28 * vertices + (13 + 4 + 8 + 8 * classes) * faces;
  std::uint64_t largest_view = 0, largest_overlay = 0;
  for (const View& v : scene.views) {
    const View_scores s = scores_of(v, network_scale);
    const std::uint64_t pixels = s.width * s.height;
    largest_view = std::max(largest_view, s.bytes + 8 * pixels + per_view_mesh);
    largest_overlay = std::max(largest_overlay, s.bytes + 20 * pixels);
  }
  const std::uint64_t in_flight = std::max<std::uint64_t>(1, std::min<std::uint64_t>(threads, scene.views.size()));
  const std::uint64_t solved = solved_faces(faces);
  const std::uint64_t base = 64ull << 20;
  const std::uint64_t per_solved_face = 280, per_face = 130 + 16 * classes + extra_per_face;
  const std::uint64_t peak =
    base + per_face * faces + per_solved_face * solved + std::max(in_flight * largest_view, largest_overlay);
  return peak + peak / 4;
}

} // namespace

std::uint64_t estimate_label_peak_bytes(const Scene& scene, unsigned threads, double network_scale,
                                        const Tile_plan_sizes* tiles)
{
  if (!tiles) return estimate_peak_bytes(scene, threads, network_scale, [](std::uint64_t faces) { return faces; });
  return estimate_peak_bytes(
    scene, threads, network_scale,
    [&](std::uint64_t) {
      std::vector<std::size_t> regions = tiles->region_sizes;
      const std::size_t k = std::min<std::size_t>(std::max(1u, threads), regions.size());
      std::partial_sort(regions.begin(), regions.begin() + std::ptrdiff_t(k), regions.end(), std::greater<>());
      std::uint64_t in_regions = 0;
      for (std::size_t i = 0; i < k; ++i) in_regions += regions[i];
      return in_regions;
    },
    per_tiled_face);
}

std::uint64_t estimate_tile_job_peak_bytes(const Scene& scene, unsigned threads, double network_scale)
{
  return estimate_peak_bytes(scene, threads, network_scale, [](std::uint64_t) { return std::uint64_t(0); });
}

std::string memory_refusal(const Scene& scene, std::uint64_t need, std::uint64_t limit, unsigned threads,
                           const std::string& what)
{
  std::ostringstream s;
  s << scene.mesh_path.string() << ": this job needs about " << format_bytes(need) << " ("
    << scene.mesh.number_of_faces() << " faces, " << scene.views.size() << " views, " << threads << " in flight"
    << (what.empty() ? "" : ", " + what) << "), more than --max-memory " << format_bytes(limit)
    << "; use fewer --threads, a smaller mesh or smaller likelihood images, or raise --max-memory";
  return s.str();
}

std::string format_bytes(std::uint64_t bytes)
{
  std::ostringstream s;
  s.precision(3);
  s << double(bytes) / double(1ull << 20) << " MiB";
  return s.str();
}

} // namespace sml::cli
