// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_TILED_LABELING_H
#define SML_INTERNAL_TILED_LABELING_H

/// \file tiled_labeling.h
/// Internal: how run_labeling solves its two MRFs, untiled or in the tiles of
/// Labeling_options::tiling (doc/scale_out.md). Not part of the stable API.

#include <sml/labeling_options.h>
#include <sml/internal/potts_terms.h>
#include <sml/mrf/tiled_solve.h>

#include <optional>
#include <vector>

namespace sml::internal {

/// What the solves of `plan` with `halo` hold (Labeling_options::tiles_planned, tiles_fit).
Tile_plan_sizes tile_plan_sizes(const Tile_plan& plan, int halo);

/// The tiles of a labeling's MRFs, or none: `options.tiling.tile_size` 0, or
/// automatic and automatic_tile_size() says untiled, or by_memory without
/// `options.tiles_fit` (by_memory: see Labeling_options::Tiling). When there are tiles, the
/// scene frame they are measured in is computed here (for `report.up`) and
/// stored in `report.frame`, so the priors use the same one.
/// \throws Option_error for a tile size, halo or seam width out of range
std::optional<Tile_plan> labeling_tile_plan(const Face_geometry& geometry, const Labeling_options& options,
                                            Labeling_report& report);

/// Solves the problem of `terms` with `solver`, untiled when `plan` is empty
/// (the whole Potts_problem built, on process 0 only), else by tiled_solve()
/// with `options.tiling`'s halo and seam width, which reads the terms a region
/// at a time; `tiling` receives the tiled solve's report (`tiled` false when untiled).
Alpha_expansion_result solve_labeling_mrf(const Potts_terms& terms, std::vector<int>& labels, Solve_stage stage,
                                          const Potts_solver& solver, const Labeling_options& options,
                                          const std::optional<Tile_plan>& plan, Tiled_solve_report& tiling);

} // namespace sml::internal

#endif // SML_INTERNAL_TILED_LABELING_H
