// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_LATTICE_TILES_H
#define SML_LATTICE_TILES_H

/// \file lattice_tiles.h
/// The tiles of a labeling (doc/scale_out.md): blocks of the local prior's
/// lattice cells (local_normal_prior.h: cubes of edge `Local_prior_options::
/// cell_size`, or `cell_fraction` of the centroids' largest extent, in the
/// scene frame, a cell centred on the per-axis median of the centroids). A
/// face belongs to the cell of its centroid (half-open intervals, the cell the
/// local prior counts it in), and a tile is a block of `tile_size` cells per
/// side, so tiles depend on the scene, the cell size and the tile size only,
/// never on the number of threads or processes.

#include <sml/mrf/tiled_solve.h>
#include <sml/priors/local_normal_prior.h>
#include <sml/priors/scene_frame.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace sml {

/// The lattice cell of every face: the local prior's cell of its centroid, in
/// the lattice's integer coordinates (0 at the lattice's minimum corner).
/// \param normals, centroids the faces' (as the local prior takes them)
/// \param local the cell size options (`cell_size`, `cell_fraction`; the bins are not used)
/// \param frame the scene frame (ignored when `local.frame` is set)
/// \throws Option_error when the lattice has more than 2^31 - 1 cells along an axis
std::vector<Cell_coordinates> lattice_cells(const std::vector<Eigen::Vector3d>& normals,
                                            const std::vector<Eigen::Vector3d>& centroids,
                                            const Local_prior_options& local, const Scene_frame& frame);

/// Faces per tile that the automatic tile size aims at (2^18): large enough
/// that a tile's halo is a small share of its work, small enough that a
/// million faces make a few tiles per core of a small machine.
constexpr std::size_t automatic_tile_faces = std::size_t(1) << 18;

/// The automatic tile size of these cells: 0 (untiled) when there are at
/// most `faces_per_tile` faces or every face is in one cell, else the largest
/// number of cells per tile side for which the non-empty tiles hold at most
/// `faces_per_tile` faces on average (1 when single cells hold more). A
/// function of the scene only.
int automatic_tile_size(const std::vector<Cell_coordinates>& cells, std::size_t faces_per_tile = automatic_tile_faces);

} // namespace sml

#endif // SML_LATTICE_TILES_H
