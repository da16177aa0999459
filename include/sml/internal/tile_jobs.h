// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_TILE_JOBS_H
#define SML_INTERNAL_TILE_JOBS_H

/// \file tile_jobs.h
/// Internal: the file-based tiled mode for schedulers (`sml tiles plan`,
/// `sml tiles run --tile K`, `sml tiles merge`; doc/scale_out.md, "Tile jobs").
/// Not part of the stable API.
///
/// The tiles are the tiled solve's (labeling_tile_plan: blocks of the local
/// prior's lattice cells, one tile when the labeling is untiled). The plan
/// gives every view to one tile's job: a tile the view may see
/// (box_may_be_visible on the box of the tile's faces), the one with the
/// fewest views so far, so that the jobs share the views evenly and each view
/// is read once. A job reads its views, renders each against the whole mesh
/// (every occluder) and writes each view's part of the data term
/// (View_evidence: the faces it sees, their sums and areas) to
/// `WORK/tiles/K.tile`. The merge adds the parts in scene view order
/// (add_view_evidence), the additions of one run, so its data term is the
/// untiled one bit for bit; it then runs the rest of the stage sequence
/// (run_labeling), so `sml tiles merge` writes what `sml label` with the same
/// options writes.

#include <sml/data_term.h>
#include <sml/labeling_options.h>
#include <sml/mrf/tiled_solve.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sml::internal {

/// One step of the file-based mode, and what it did (filled by run_labeling).
struct Tile_job
{
  enum class Step { plan, run, merge };
  Step step = Step::plan;
  /// The work folder: `tiles.json` (the plan's tiles), `tiles/K.tile` (results).
  std::filesystem::path work;
  /// The tile of Step::run.
  std::size_t tile = 0;
  /// What the plan was made from (the digest of the labeling's arguments):
  /// written into every result, and a result of another key is refused.
  std::string key;

  // Filled by the step:
  std::size_t tiles = 0;                    ///< tiles of the plan
  std::vector<std::size_t> tile_faces;      ///< faces of every tile
  std::vector<std::size_t> tile_views;      ///< views given to every tile's job
  std::size_t views_read = 0;               ///< run: views the job read
  std::filesystem::path written;            ///< run: the result file; plan: tiles.json
};

/// The tiles of a labeling as the tile jobs see them.
struct Tile_job_layout
{
  Tile_plan plan;
  /// Whether `plan` is the solves' tiles (labeling_tile_plan); false: the
  /// labeling is untiled and `plan` is one tile of every face.
  bool tiled_solves = false;
  /// Per tile, the box of its faces' vertices.
  std::vector<Eigen::AlignedBox3d> boxes;
  /// Per view and tile (view-major), whether the view may see the tile.
  std::vector<std::uint8_t> sees;
  /// Per view, the tile whose job reads it: among the tiles it may see, the
  /// one with the fewest views so far (ties: the lowest), in view order; a
  /// view that may see none goes to the job with the fewest views. A function
  /// of the scene and the plan only.
  std::vector<std::uint32_t> job_of_view;

  std::size_t num_tiles() const { return plan.tiles.size(); }
  bool view_sees(std::size_t view, std::size_t tile) const { return sees[view * num_tiles() + tile] != 0; }
};

/// The layout of a labeling's tiles: labeling_tile_plan, or one tile of every
/// face when the labeling is untiled.
Tile_job_layout tile_job_layout(const Triangle_arrays& triangles, const Face_geometry& geometry,
                                const std::vector<View>& views, const Labeling_options& options,
                                Labeling_report& report);

/// Step::plan: writes `job.work / "tiles.json"` (the tiles, their faces and
/// views, the key) and fills `job`.
void write_tile_plan(const Tile_job_layout& layout, std::size_t num_views, Tile_job& job);

/// Step::run: the parts of the data term of the views given to tile
/// `job.tile`, written to `job.work / "tiles" / "K.tile"` through a temporary
/// (a job that fails leaves nothing).
/// \throws Option_error when the tile is not one of the plan's
void run_tile_job(const Triangle_arrays& triangles, const std::vector<View>& views,
                  const std::vector<Class_info>& classes, const Data_term_options& data,
                  const Tile_job_layout& layout, Tile_job& job);

/// Step::merge: every tile's result read back, checked (key, tile, views,
/// sizes) and its views' parts added in scene view order: the whole data term.
/// \throws Input_error naming every tile without a result (with the command
/// that reruns it), or the file and field of a result that does not fit
Class_evidence merge_tile_jobs(const Tile_job_layout& layout, std::size_t num_views, int num_classes,
                               bool count_views, Tile_job& job);

class Message_writer;
class Message_reader;
/// A view's coverage as bytes (the MPI data term's messages, the tile results).
void write_view_coverage(Message_writer& writer, const View_coverage& coverage);
/// \throws std::runtime_error when the bytes end first
View_coverage read_view_coverage(Message_reader& reader);

/// The file of tile `tile`'s result in `work`.
std::filesystem::path tile_result_path(const std::filesystem::path& work, std::size_t tile);

} // namespace sml::internal

#endif // SML_INTERNAL_TILE_JOBS_H
