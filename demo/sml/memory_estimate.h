// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_MEMORY_ESTIMATE_H
#define SML_DEMO_MEMORY_ESTIMATE_H

// --max-memory: the peak of a `label` run, estimated from the mesh size and
// the likelihood images, checked before the data term so that a job that
// would not fit fails early with exit code 5 instead of being killed.

#include <sml/scene.h>

#include <cstdint>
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
/// times `network_scale` (--likelihood-scale). `tiled`: the solves run by
/// tiles with a halo (--tile-size other than 0, or a tile job), whose regions
/// in flight cost more (counted by a larger figure per face).
std::uint64_t estimate_label_peak_bytes(const Scene& scene, unsigned threads, double network_scale = 1.0,
                                        bool tiled = false);

std::string format_bytes(std::uint64_t bytes);

} // namespace sml::cli

#endif // SML_DEMO_MEMORY_ESTIMATE_H
