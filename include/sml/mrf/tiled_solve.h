// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MRF_TILED_SOLVE_H
#define SML_MRF_TILED_SOLVE_H

/// \file tiled_solve.h
/// A Potts problem solved in tiles (doc/scale_out.md): the nodes are binned
/// into the cells of an integer lattice, tiles are cubic blocks of
/// `tile_size` cells per side, and the solve runs in steps over the whole
/// labeling:
///
///  1. *tiles*: every tile solves its core plus a halo of `halo` cells with
///     the nodes outside that region fixed at the starting labeling (their
///     Potts terms become unary terms of the region's boundary nodes) and keeps
///     the labels of its core. Tiles read only the starting labeling and write
///     only their own core, so they run in parallel in any order;
///  2. *seams*: for every pair of tiles that share an edge, the strip of nodes
///     within `seam_width` graph hops of their common boundary (inside the two
///     tiles) is re-solved with everything outside it fixed. Strips are
///     coloured greedily in a fixed order so that two strips of one colour
///     share no node and no edge; the strips of one colour run in parallel,
///     colours one after the other. A strip's solve cannot raise the energy
///     of the whole labeling (the solver never raises its own, and the
///     strips of a colour do not interact), and is checked anyway;
///  3. *cores*: every tile's core is solved again, now with its neighbours at
///     their current labels instead of the start (which pinned the outside of
///     every region to it), in batches of cores that share no node and no edge
///     (coloured as the strips); then the seam strips once more.
///
/// After every step the energy of the whole labeling is computed; a step that
/// would raise it is undone (its labels are not kept) and reported as such.
/// The tiles, the strips, their colours and every solve depend only on the
/// problem, the lattice cells and the options, never on the number of threads
/// or on the scheduling, so the labels are the same for any thread count. With
/// one tile the solve is the untiled one, bit for bit (same subproblem, same
/// node and edge order, same start).
///
/// The pieces are public so that a process that holds one tile (a cluster
/// worker, a scheduler's job) can call them: `make_tile_plan` (the plan, a
/// function of the cells and the tile size only), `tile_region` and
/// `solve_region` (the tile worker: one region solved with fixed boundary
/// labels), `seam_strips` and `seam_batches`.

#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/potts_problem.h>
#include <sml/mrf/potts_solver.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sml {

/// Integer coordinates of a lattice cell (any origin).
using Cell_coordinates = std::array<std::int32_t, 3>;

/// How a problem is tiled.
struct Tiling_options
{
  /// Lattice cells per tile side (>= 1).
  int tile_size = 1;
  /// Cells of halo around each tile's core (>= 0): a node belongs to a tile's
  /// region when its cell is within `halo` cells of the tile's block along every
  /// axis (the block grown by `halo` cells on each side).
  int halo = 1;
  /// Width of the seam strips in graph hops (>= 0; 0: no seam step). A strip
  /// holds the nodes of two adjacent tiles at most this many edges away from
  /// a node of the other tile.
  int seam_width = 8;
};

/// The tiles of a problem: which tile every node belongs to. A function of the
/// cells and the tile size only.
struct Tile_plan
{
  int tile_size = 1;
  /// The lattice cell of every node.
  std::vector<Cell_coordinates> node_cells;
  /// The block coordinates (cell coordinates divided by `tile_size`, rounded
  /// down) of every tile holding at least one node, in increasing (z, y, x)
  /// order: tile `t` is `tiles[t]`.
  std::vector<Cell_coordinates> tiles;
  /// The tile of every node (an index into `tiles`).
  std::vector<std::uint32_t> node_tile;
  /// Nodes of every tile in increasing order, CSR: tile `t` has
  /// `tile_nodes[tile_offsets[t] .. tile_offsets[t + 1])`.
  std::vector<std::size_t> tile_offsets;
  std::vector<std::uint32_t> tile_nodes;

  std::size_t num_tiles() const { return tiles.size(); }
  /// Number of nodes (the core) of tile `t`.
  std::size_t tile_core_size(std::size_t t) const { return tile_offsets[t + 1] - tile_offsets[t]; }
};

/// The tiles of `node_cells` for blocks of `tile_size` cells per side.
/// \throws std::invalid_argument when `tile_size < 1` or there are more than 2^32 - 1 nodes
Tile_plan make_tile_plan(std::vector<Cell_coordinates> node_cells, int tile_size);

/// The edges of every node of a problem, CSR (built once per problem structure).
struct Potts_incidence
{
  std::vector<std::size_t> offsets;   ///< num_nodes + 1
  std::vector<std::uint32_t> edges;   ///< edge indices, increasing per node; a self-loop is listed once
};

/// The incidence of `problem`'s edges.
Potts_incidence make_potts_incidence(const Potts_problem& problem);

/// The nodes (increasing) of tile `t`'s core plus halo: those whose cell lies
/// in the tile's block grown by `halo` cells on every side.
std::vector<std::uint32_t> tile_region(const Tile_plan& plan, std::size_t t, int halo);

/// The number of nodes of every tile's region (`tile_region(plan, t, halo).size()`
/// for every tile `t`, in tile order), from the nodes per cell, without listing
/// any region: what the solve of each tile will hold, known before it runs (the
/// program's memory bound).
/// \throws std::invalid_argument when `halo < 0`
std::vector<std::size_t> tile_region_sizes(const Tile_plan& plan, int halo);

/// The non-empty cells of `node_cells` with their numbers of nodes, in (z, y, x)
/// order: all that the sizes of any tile plan of these nodes depend on.
struct Cell_counts
{
  std::vector<Cell_coordinates> cells;
  std::vector<std::size_t> nodes;  ///< per cell
};

/// The cells and counts of `node_cells` (one pass, then the distinct cells sorted).
Cell_counts count_nodes_per_cell(const std::vector<Cell_coordinates>& node_cells);

/// The sizes of the tiles make_tile_plan(node_cells, tile_size) makes, from
/// the counts of count_nodes_per_cell(node_cells) alone (no per-node work: a
/// few thousand cells for millions of nodes): every tile's core
/// (`tile_core_size`) and region with `halo` (`tile_region_sizes`), in tile
/// order. For choosing a tile size among many.
/// \throws std::invalid_argument when `tile_size < 1` or `halo < 0`
void tile_sizes_of_counts(const Cell_counts& counts, int tile_size, int halo, std::vector<std::size_t>& core_sizes,
                          std::vector<std::size_t>& region_sizes);

/// The subproblem of the nodes `region` (increasing, without repetition) with
/// every other node fixed at `labels`: node `i` is `region[i]`, the edges with
/// both ends in the region are kept in their order, and an edge (v, u) with u
/// outside adds its weight to the unary cost of every label of v other than
/// `labels[u]` (the constant part is dropped).
Potts_problem restrict_potts_problem(const Potts_problem& problem, const Potts_incidence& incidence,
                                     const std::vector<std::uint32_t>& region, const std::vector<int>& labels);

/// What one region's solve did.
struct Region_solve
{
  std::vector<int> labels;        ///< the region's labels, in the order of `region`
  Alpha_expansion_result result;  ///< the solver's report on the subproblem
};

/// The tile worker: solves the nodes `region` with every other node fixed at
/// `labels`, starting from `labels` on the region.
Region_solve solve_region(const Potts_problem& problem, const Potts_incidence& incidence,
                          const std::vector<std::uint32_t>& region, const std::vector<int>& labels,
                          const Potts_solver& solver, const Alpha_expansion_options& options, Solve_stage stage);

/// A seam strip: the nodes (increasing) near the common boundary of tiles `a < b`.
struct Seam_strip
{
  std::uint32_t a = 0, b = 0;
  std::vector<std::uint32_t> nodes;
};

/// The seam strips of every pair of tiles joined by an edge, in increasing
/// (a, b) order; a strip holds the nodes of a and b at most `seam_width` hops
/// (through edges inside a and b) from a node of the other tile. Empty when
/// `seam_width` is 0.
std::vector<Seam_strip> seam_strips(const Potts_problem& problem, const Potts_incidence& incidence,
                                    const Tile_plan& plan, int seam_width);

/// The strips grouped into batches that may run in parallel: a greedy
/// colouring in strip order, two strips conflicting when they share a node or
/// an edge joins them. Batch `k` lists the indices of the strips of colour `k`.
std::vector<std::vector<std::size_t>> seam_batches(const Potts_problem& problem,
                                                   const std::vector<Seam_strip>& strips);

/// One step of a tiled solve, for the report.
struct Tiled_solve_step
{
  std::string name;            ///< "tiles", "seams k", "cores k" or "seams again k" (batch k, from 1)
  std::size_t regions = 0;     ///< subproblems solved in the step
  std::size_t nodes = 0;       ///< nodes of those subproblems, summed (halo and strips included)
  double energy = 0.0;         ///< energy of the whole labeling after the step (the kept one)
  bool accepted = true;        ///< false: the step would have raised the energy and was undone
  double seconds = 0.0;
};

/// What a tiled solve did.
struct Tiled_solve_report
{
  bool tiled = false;          ///< false: the problem was solved untiled (the other fields are empty)
  Tiling_options options;
  std::size_t tiles = 0;
  std::size_t largest_tile = 0;     ///< nodes of the largest core
  std::size_t largest_region = 0;   ///< nodes of the largest core plus halo
  std::size_t seam_strips = 0;
  std::size_t seam_batches = 0;
  double initial_energy = 0.0;      ///< energy of the starting labeling
  std::vector<Tiled_solve_step> steps;
};

/// Solves `problem` in the tiles of `plan` (see the file's description).
/// \param labels in: the start (empty: the argmin of the unaries, as the
///        untiled solver); out: the labels found
/// \param solver the solver of every subproblem (sml's alpha-expansion or any other)
/// \param report if not null, receives the tiles and the energy of every step
/// \returns the solve as one result: `initial_energy` and `energy` of the whole
///          labeling, `expansions` and `accepted_expansions` summed over the
///          subproblems, `sweeps` the most any subproblem ran, no `sweep_energies`
///          (the steps' energies are in `report`), the wall seconds
/// \throws std::invalid_argument when the plan does not fit the problem or the options are out of range
Alpha_expansion_result tiled_solve(const Potts_problem& problem, std::vector<int>& labels, const Tile_plan& plan,
                                   const Tiling_options& tiling, const Potts_solver& solver,
                                   const Alpha_expansion_options& options, Solve_stage stage,
                                   Tiled_solve_report* report = nullptr);

} // namespace sml

#endif // SML_MRF_TILED_SOLVE_H
