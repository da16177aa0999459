// SPDX-License-Identifier: GPL-3.0-or-later
// The file-based tiled mode: the plan, one tile's data term, the merge (doc/scale_out.md, "Tile jobs").
#include <sml/internal/tile_jobs.h>

#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tiled_labeling.h>
#include <sml/visibility.h>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace sml::internal {

namespace {

/// The first bytes of a tile result, and its format's version.
const std::string tile_result_magic = "sml tile result";
constexpr std::uint32_t tile_result_version = 1;

std::string tile_list(const std::vector<std::size_t>& tiles)
{
  std::string s;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    if (i > 0) s += ", ";
    if (i == 8 && tiles.size() > 10) {
      s += "... (" + std::to_string(tiles.size() - 8) + " more)";
      break;
    }
    s += std::to_string(tiles[i]);
  }
  return s;
}

} // namespace

std::filesystem::path tile_result_path(const std::filesystem::path& work, std::size_t tile)
{
  return work / "tiles" / (std::to_string(tile) + ".tile");
}

Tile_job_layout tile_job_layout(const Triangle_arrays& triangles, const Face_geometry& geometry,
                                const std::vector<View>& views, const Labeling_options& options,
                                Labeling_report& report)
{
  Tile_job_layout layout;
  const std::size_t F = geometry.normals.size();
  if (std::optional<Tile_plan> plan = labeling_tile_plan(geometry, options, report)) {
    layout.plan = std::move(*plan);
    layout.tiled_solves = true;
  } else  // untiled: one tile of every face (the plan of one cell)
    layout.plan = make_tile_plan(std::vector<Cell_coordinates>(F, Cell_coordinates{0, 0, 0}), 1);
  const std::size_t T = layout.num_tiles();
  layout.boxes.resize(T);
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t i = layout.plan.tile_offsets[t]; i < layout.plan.tile_offsets[t + 1]; ++i)
      for (const std::uint32_t v : triangles.triangles[layout.plan.tile_nodes[i]])
        layout.boxes[t].extend(triangles.points[v]);
  const std::size_t V = views.size();
  layout.sees.assign(V * T, 0);
  tbb::parallel_for(std::size_t(0), V, [&](std::size_t v) {
    for (std::size_t t = 0; t < T; ++t)
      layout.sees[v * T + t] = box_may_be_visible(views[v].camera, views[v].pose, layout.boxes[t]) ? 1 : 0;
  });
  layout.job_of_view.resize(V);
  std::vector<std::size_t> given(T, 0);
  for (std::size_t v = 0; v < V; ++v) {
    std::size_t best = T;
    for (std::size_t t = 0; t < T; ++t)
      if (layout.view_sees(v, t) && (best == T || given[t] < given[best])) best = t;
    if (best == T)  // it may see no tile: any job will do, the least loaded
      best = std::size_t(std::min_element(given.begin(), given.end()) - given.begin());
    layout.job_of_view[v] = std::uint32_t(best);
    ++given[best];
  }
  return layout;
}

void write_tile_plan(const Tile_job_layout& layout, std::size_t num_views, Tile_job& job)
{
  const std::size_t T = layout.num_tiles();
  job.tiles = T;
  job.tile_faces.assign(T, 0);
  job.tile_views.assign(T, 0);
  for (std::size_t t = 0; t < T; ++t) {
    job.tile_faces[t] = layout.plan.tile_offsets[t + 1] - layout.plan.tile_offsets[t];
    for (std::size_t v = 0; v < num_views; ++v) job.tile_views[t] += layout.job_of_view[v] == t ? 1 : 0;
  }
  nlohmann::json plan = {{"format", "sml tile plan"},
                         {"version", 1},
                         {"key", job.key},
                         {"tile_size", layout.plan.tile_size},
                         {"faces", layout.plan.node_tile.size()},
                         {"views", num_views},
                         {"tiles", nlohmann::json::array()}};
  for (std::size_t t = 0; t < T; ++t) {
    const Cell_coordinates& b = layout.plan.tiles[t];
    plan["tiles"].push_back({{"tile", t},
                             {"block", {b[0], b[1], b[2]}},
                             {"faces", job.tile_faces[t]},
                             {"views_read", job.tile_views[t]},
                             {"result", (std::filesystem::path("tiles") / (std::to_string(t) + ".tile")).string()}});
  }
  create_output_folders(job.work / "tiles");
  job.written = job.work / "tiles.json";
  write_file_atomically(job.written, plan.dump(1) + "\n");
}

namespace {

/// The header of a tile result: what it is, for which plan, tile and sizes.
Message tile_result_header(const Tile_job& job, std::size_t tiles, std::size_t faces, int classes,
                           std::size_t views)
{
  Message_writer w;
  w.string(tile_result_magic).value(tile_result_version).string(job.key);
  w.value(std::uint64_t(job.tile)).value(std::uint64_t(tiles)).value(std::uint64_t(faces));
  w.value(std::int32_t(classes)).value(std::uint64_t(views));
  return w.take();
}

void write_bytes(std::ostream& out, const Message& bytes)
{
  const std::uint64_t n = bytes.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

/// The next length-prefixed block of `in`, or false at the end of the file.
bool read_bytes(std::istream& in, Message& bytes, std::uint64_t limit)
{
  std::uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) return false;
  if (n > limit) throw std::runtime_error("a block longer than the file");
  bytes.resize(std::size_t(n));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(n))) throw std::runtime_error("cut short");
  return true;
}

} // namespace

void run_tile_job(const Triangle_arrays& triangles, const std::vector<View>& views,
                  const std::vector<Class_info>& classes, const Data_term_options& data,
                  const Tile_job_layout& layout, Tile_job& job)
{
  const std::size_t T = layout.num_tiles(), K = job.tile, V = views.size();
  job.tiles = T;
  if (K >= T)
    throw Option_error("tile", "expected a tile of the plan, 0 to " + std::to_string(T - 1) + " (" +
                                 std::to_string(T) + " tiles), found " + std::to_string(K));
  Data_term_options part = data;
  part.views_read.assign(V, 0);
  for (std::size_t v = 0; v < V; ++v) {
    part.views_read[v] = layout.job_of_view[v] == K ? 1 : 0;
    job.views_read += part.views_read[v];
  }
  job.tile_faces.assign(1, layout.plan.tile_offsets[K + 1] - layout.plan.tile_offsets[K]);
  create_output_folders(job.work / "tiles");
  job.written = tile_result_path(job.work, K);
  // The file: the header, then one block per view of this job, in view order.
  write_through_temporary(job.written, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    write_bytes(out, tile_result_header(job, T, triangles.num_faces(), int(classes.size()), V));
    part.view_sink = [&](View_evidence&& e) {
      if (!part.views_read[e.view]) return;  // another job's view
      Message_writer w;
      w.value(std::uint64_t(e.view));
      write_view_coverage(w, e.coverage);
      w.value(std::uint8_t(e.has_evidence)).vector(e.faces).vector(e.mass).vector(e.area);
      write_bytes(out, w.take());
    };
    class_evidence_of_triangles(triangles, views, classes, part);
    out.flush();
    return bool(out);
  });
}

Class_evidence merge_tile_jobs(const Tile_job_layout& layout, std::size_t num_views, int num_classes,
                               bool count_views, Tile_job& job)
{
  const std::size_t T = layout.num_tiles(), F = layout.plan.node_tile.size();
  job.tiles = T;
  std::vector<std::size_t> missing;
  for (std::size_t t = 0; t < T; ++t)
    if (!std::filesystem::is_regular_file(tile_result_path(job.work, t))) missing.push_back(t);
  if (!missing.empty())
    throw Input_error(job.work / "tiles",
                      "no result for tile" + std::string(missing.size() > 1 ? "s " : " ") + tile_list(missing) +
                        " of the plan's " + std::to_string(T) +
                        " (a job that failed or did not run); rerun each alone with: sml tiles run --work " +
                        job.work.string() + " --tile " + std::to_string(missing.front()) +
                        ", then merge again; nothing was written");
  const auto refuse = [&](std::size_t t, const std::string& what) {
    throw Input_error(tile_result_path(job.work, t),
                      what + "; rerun it with: sml tiles run --work " + job.work.string() + " --tile " +
                        std::to_string(t));
  };
  // Every header first, so that a stale or foreign result is found before any work.
  std::vector<std::uint64_t> offset(T, 0), size(T, 0);
  for (std::size_t t = 0; t < T; ++t) {
    const std::filesystem::path path = tile_result_path(job.work, t);
    std::ifstream in(path, std::ios::binary);
    size[t] = std::filesystem::file_size(path);
    Message bytes;
    try {
      if (!read_bytes(in, bytes, size[t])) refuse(t, "empty");
      Message_reader r(bytes);
      if (r.string() != tile_result_magic) refuse(t, "not a tile result of sml (its first bytes)");
      if (const std::uint32_t version = r.value<std::uint32_t>(); version != tile_result_version)
        refuse(t, "format version " + std::to_string(version) + ", expected " + std::to_string(tile_result_version));
      if (r.string() != job.key) refuse(t, "made for another plan (key): the plan was made again since");
      const std::uint64_t tile = r.value<std::uint64_t>(), tiles = r.value<std::uint64_t>();
      const std::uint64_t faces = r.value<std::uint64_t>();
      const std::int32_t classes = r.value<std::int32_t>();
      const std::uint64_t views = r.value<std::uint64_t>();
      if (tile != t || tiles != T || faces != F || classes != num_classes || views != num_views)
        refuse(t, "tile " + std::to_string(tile) + " of " + std::to_string(tiles) + ", " + std::to_string(faces) +
                    " faces, " + std::to_string(classes) + " classes, " + std::to_string(views) +
                    " views; expected tile " + std::to_string(t) + " of " + std::to_string(T) + ", " +
                    std::to_string(F) + " faces, " + std::to_string(num_classes) + " classes, " +
                    std::to_string(num_views) + " views");
    } catch (const Input_error&) {
      throw;
    } catch (const std::runtime_error&) {
      refuse(t, "truncated (" + std::to_string(size[t]) + " bytes)");
    }
    offset[t] = std::uint64_t(in.tellg());
  }
  Class_evidence ev;
  ev.num_classes = num_classes;
  ev.mass.assign(F * std::size_t(num_classes), 0.0);
  ev.seen_area.assign(F, 0.f);
  if (count_views) ev.view_count.assign(F, 0);
  ev.views.resize(num_views);
  // The views' parts in scene order, each from its job's file (read on,
  // block after block: a job's views are in increasing order).
  View_evidence part;
  Message bytes;
  for (std::size_t v = 0; v < num_views; ++v) {
    const std::size_t t = layout.job_of_view[v];
    const std::filesystem::path path = tile_result_path(job.work, t);
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(offset[t]));
    try {
      if (!read_bytes(in, bytes, size[t])) refuse(t, "ends before view " + std::to_string(v) + ", one of its views");
      Message_reader r(bytes);
      part.view = std::size_t(r.value<std::uint64_t>());
      if (part.view != v)
        refuse(t, "holds view " + std::to_string(part.view) + " where the plan has view " + std::to_string(v));
      part.coverage = read_view_coverage(r);
      part.has_evidence = r.value<std::uint8_t>() != 0;
      part.faces = r.vector<std::uint32_t>();
      part.mass = r.vector<double>();
      part.area = r.vector<float>();
      if (!r.at_end()) refuse(t, "the block of view " + std::to_string(v) + " is longer than its contents");
      add_view_evidence(ev, part);
    } catch (const Input_error&) {
      throw;
    } catch (const std::invalid_argument& e) {
      refuse(t, "the part of view " + std::to_string(v) + " does not fit the scene (" + e.what() + ")");
    } catch (const std::runtime_error&) {
      refuse(t, "truncated (" + std::to_string(size[t]) + " bytes)");
    }
    offset[t] = std::uint64_t(in.tellg());
  }
  for (std::size_t t = 0; t < T; ++t)
    if (offset[t] != size[t]) refuse(t, "bytes after the views the plan gives it");
  return ev;
}

} // namespace sml::internal
