// SPDX-License-Identifier: GPL-3.0-or-later
// The tiles of a labeling: blocks of the local prior's lattice cells (lattice_tiles.h).
#include <sml/lattice_tiles.h>

#include <sml/error.h>
#include <sml/internal/potts_terms.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tiled_labeling.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

namespace sml {

std::vector<Cell_coordinates> lattice_cells(const std::vector<Eigen::Vector3d>& normals,
                                            const std::vector<Eigen::Vector3d>& centroids,
                                            const Local_prior_options& local, const Scene_frame& frame)
{
  Local_prior_options o = local;
  if (!o.frame) o.frame = frame;
  // The local prior's own binning, with every face unlabelled (nothing is
  // counted): the lattice and the cell of every face are exactly the prior's.
  const std::vector<int> unlabelled(centroids.size(), -1);
  const Local_normal_histograms h = build_local_normal_histograms(normals, centroids, unlabelled, 1, o);
  for (int a = 0; a < 3; ++a)
    if (h.grid_dims[a] > std::numeric_limits<std::int32_t>::max())
      throw Option_error(local.cell_size > 0.0 ? "cell_size" : "cell_fraction",
                         "the lattice has " + std::to_string(h.grid_dims[a]) + " cells along axis " +
                           std::to_string(a) + ", more than tiles can address (2^31 - 1); expected a larger cell");
  const std::uint64_t nx = std::uint64_t(h.grid_dims[0]), ny = std::uint64_t(h.grid_dims[1]);
  std::vector<Cell_coordinates> cells(centroids.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const std::uint64_t key = h.cell_keys[h.face_cell[f]];  // (iz * ny + iy) * nx + ix
      cells[f] = {std::int32_t(key % nx), std::int32_t((key / nx) % ny), std::int32_t(key / nx / ny)};
    }
  });
  return cells;
}

namespace {

/// The most cells that `cells` span along an axis (at least 1).
std::int32_t largest_extent(const std::vector<Cell_coordinates>& cells)
{
  std::int32_t extent = 1;
  if (cells.empty()) return extent;
  for (int a = 0; a < 3; ++a) {
    std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi = std::numeric_limits<std::int32_t>::min();
    for (const Cell_coordinates& c : cells) {
      lo = std::min(lo, c[a]);
      hi = std::max(hi, c[a]);
    }
    extent = std::max(extent, hi - lo + 1);
  }
  return extent;
}

} // namespace

int automatic_tile_size(const std::vector<Cell_coordinates>& cells, std::size_t faces_per_tile)
{
  if (faces_per_tile == 0) faces_per_tile = 1;
  if (cells.size() <= faces_per_tile) return 0;
  // The distinct cells (few: the non-empty cells of the lattice).
  const std::vector<Cell_coordinates> distinct = count_nodes_per_cell(cells).cells;
  const std::int32_t extent = largest_extent(distinct);
  int best = 0;  // one cell: nothing to tile
  std::vector<Cell_coordinates> blocks;
  for (std::int32_t n = 1; n <= extent; ++n) {
    blocks.clear();
    for (const Cell_coordinates& c : distinct) blocks.push_back({c[0] / n, c[1] / n, c[2] / n});  // cells are >= 0
    std::sort(blocks.begin(), blocks.end());
    const std::size_t tiles = std::size_t(std::unique(blocks.begin(), blocks.end()) - blocks.begin());
    if (tiles < 2) break;                                        // one tile: no larger size tiles anything
    if (n > 1 && cells.size() > faces_per_tile * tiles) break;  // the mean tile is too large
    best = int(n);
  }
  return best;
}

} // namespace sml

namespace sml::internal {

std::optional<Tile_plan> labeling_tile_plan(const Face_geometry& geometry, const Labeling_options& options,
                                            Labeling_report& report)
{
  using Tiling = Labeling_options::Tiling;
  const Tiling& t = options.tiling;
  if (t.tile_size < 0 && t.tile_size != Tiling::automatic && t.tile_size != Tiling::by_memory)
    throw Option_error("tile_size", "expected 0 (untiled), a number of lattice cells >= 1, automatic or by_memory, found " +
                                      std::to_string(t.tile_size));
  if (t.halo < 0) throw Option_error("halo", "expected a number of lattice cells >= 0, found " + std::to_string(t.halo));
  if (t.seam_width < 0)
    throw Option_error("seam_width", "expected a number of edges >= 0, found " + std::to_string(t.seam_width));
  const std::size_t F = geometry.centroids.size();
  if (t.tile_size == 0 || (t.tile_size == Tiling::automatic && F <= automatic_tile_faces) ||
      (t.tile_size == Tiling::by_memory && !options.tiles_fit))
    return std::nullopt;
  report.frame = scene_frame(geometry.normals, geometry.centroids, geometry.areas, report.up.up);
  std::vector<Cell_coordinates> cells = lattice_cells(geometry.normals, geometry.centroids, options.local, report.frame);
  if (t.tile_size == Tiling::by_memory) {
    // The sizes of every candidate from the nodes per cell (a few thousand
    // cells), not from a plan per candidate, which made the choice take about
    // 2.5 s more at 20M faces (now within the noise of the 3.4 s that the
    // geometry and the plan take there).
    const Cell_counts counts = count_nodes_per_cell(cells);
    const std::int32_t extent = largest_extent(counts.cells);
    // Process 0 chooses and tells the others (several processes: each may
    // see another bound, and they must solve the same tiles); size 1 when none
    // fits, whether it fits or not (one tile on a scene of one cell): the run is
    // never left untiled, and so unchecked, here.
    internal::Process_group& group = internal::current_process_group();
    std::int32_t chosen = 1;
    if (group.rank() == 0) {
      Tile_plan_sizes sizes;
      sizes.halo = t.halo;
      sizes.faces = F;
      for (std::int32_t n = extent; n >= 2; --n) {
        sizes.tile_size = int(n);
        tile_sizes_of_counts(counts, int(n), t.halo, sizes.core_sizes, sizes.region_sizes);
        if (sizes.core_sizes.size() >= 2 && options.tiles_fit(sizes)) {
          chosen = n;
          break;
        }
      }
    }
    if (group.size() > 1) {
      internal::Message_writer w;
      w.value(chosen);
      internal::Message m = w.take();
      group.broadcast(m, 0);
      internal::Message_reader r(m);
      chosen = r.value<std::int32_t>();
    }
    return make_tile_plan(std::move(cells), int(chosen));
  }
  const int size = t.tile_size == Tiling::automatic ? automatic_tile_size(cells) : t.tile_size;
  if (size == 0) return std::nullopt;
  return make_tile_plan(std::move(cells), size);
}

Tile_plan_sizes tile_plan_sizes(const Tile_plan& plan, int halo)
{
  Tile_plan_sizes sizes;
  sizes.tile_size = plan.tile_size;
  sizes.halo = halo;
  sizes.faces = plan.node_tile.size();
  sizes.core_sizes.resize(plan.num_tiles());
  for (std::size_t t = 0; t < plan.num_tiles(); ++t) sizes.core_sizes[t] = plan.tile_core_size(t);
  sizes.region_sizes = tile_region_sizes(plan, halo);
  return sizes;
}

namespace {

/// The untiled solve: by process 0 of current_process_group() (the only one
/// that builds the whole problem), its labels and result then sent to every
/// process (one process: just the solve).
Alpha_expansion_result solve_untiled_on_process_0(const Potts_terms& terms, std::vector<int>& labels,
                                                  Solve_stage stage, const Potts_solver& solver,
                                                  const Alpha_expansion_options& options)
{
  Process_group& group = current_process_group();
  if (group.size() == 1) return solver.solve(terms.problem(), labels, options, stage);
  Alpha_expansion_result r;
  Message m;
  if (group.rank() == 0) {
    r = solver.solve(terms.problem(), labels, options, stage);
    Message_writer w;
    w.vector(labels).value(r.energy).value(r.initial_energy).vector(r.sweep_energies);
    w.value(std::int32_t(r.sweeps)).value(std::int32_t(r.expansions)).value(std::int32_t(r.accepted_expansions));
    w.value(r.seconds);
    m = w.take();
  }
  group.broadcast(m, 0);
  if (group.rank() == 0) return r;
  Message_reader in(m);
  labels = in.vector<int>();
  r.energy = in.value<double>();
  r.initial_energy = in.value<double>();
  r.sweep_energies = in.vector<double>();
  r.sweeps = in.value<std::int32_t>();
  r.expansions = in.value<std::int32_t>();
  r.accepted_expansions = in.value<std::int32_t>();
  r.seconds = in.value<double>();
  return r;
}

} // namespace

Alpha_expansion_result solve_labeling_mrf(const Potts_terms& terms, std::vector<int>& labels, Solve_stage stage,
                                          const Potts_solver& solver, const Labeling_options& options,
                                          const std::optional<Tile_plan>& plan, Tiled_solve_report& tiling)
{
  tiling = Tiled_solve_report();
  if (!plan) return solve_untiled_on_process_0(terms, labels, stage, solver, options.solver);
  Tiling_options o = options.tiling;
  o.tile_size = plan->tile_size;
  return tiled_solve(terms, labels, *plan, o, solver, options.solver, stage, &tiling);
}

} // namespace sml::internal
