// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_MEMORY_ESTIMATE_H
#define SML_DEMO_MEMORY_ESTIMATE_H

// --max-memory: the peak of a `label` run, estimated from the mesh size and
// the likelihood images, checked before the data term so that a job that
// would not fit fails early with exit code 5 instead of being killed.

#include <sml/labeling_options.h>
#include <sml/scene.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace sml::cli {

/// 80% of MemTotal (/proc/meminfo), or 0 when unknown (no limit).
std::uint64_t default_memory_limit();

/// Parses "123", "500M", "8G", "1.5G" (bytes, powers of 1024); throws CLI::ValidationError.
std::uint64_t parse_memory_size(const std::string& text);

/// Estimated peak resident bytes of `sml label` on `scene` with `threads`
/// views in flight (memory_estimate.cpp and doc/bad_input.md give and justify
/// the formula). Each view counts at the size of its scores (read from the
/// .npy header or the PNG's IHDR), at which the data term renders it; a view
/// without a likelihood file (scores made by a network) at its camera's size
/// times `network_scale` (--likelihood-scale). `tiles`: the solves run by
/// these tiles (Labeling_options::tiles_planned, tiles_fit): their regions in
/// flight (the `threads` largest) and what a tiled run holds beside them; with
/// no region (an empty Tile_plan_sizes), the least any tiled run needs. Null:
/// untiled.
std::uint64_t estimate_label_peak_bytes(const Scene& scene, unsigned threads, double network_scale = 1.0,
                                        const Tile_plan_sizes* tiles = nullptr);

/// The same for a step of `sml tiles` that solves nothing (`plan`, `run
/// --tile K`): the mesh, the geometry and the views in flight, without the
/// solve's share.
std::uint64_t estimate_tile_job_peak_bytes(const Scene& scene, unsigned threads, double network_scale = 1.0);

/// A job that the estimate puts above the bound (exit code 5).
class Memory_bound_error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// The refusal's message: "<mesh>: this job needs about N MiB (F faces, V
/// views, T in flight[, what]), more than --max-memory L; use ...".
std::string memory_refusal(const Scene& scene, std::uint64_t need, std::uint64_t limit, unsigned threads,
                           const std::string& what = {});

std::string format_bytes(std::uint64_t bytes);

} // namespace sml::cli

#endif // SML_DEMO_MEMORY_ESTIMATE_H
