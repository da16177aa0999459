// SPDX-License-Identifier: GPL-3.0-or-later
// The file-based tiled mode: the plan, one tile's data term, the merge (doc/scale_out.md, "Tile jobs").
#include <sml/internal/tile_jobs.h>

#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tiled_labeling.h>
#include <sml/visibility.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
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

std::string json_string(const std::string& s)
{
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned char>(c));
      out += esc;
      continue;
    }
    out += c;
  }
  return out + "\"";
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
  if (std::optional<Tile_plan> plan = labeling_tile_plan(geometry, options, report))
    layout.plan = std::move(*plan);
  else  // untiled: one tile of every face (the plan of one cell)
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
  layout.reporter.resize(V);
  for (std::size_t v = 0; v < V; ++v) {
    std::size_t t = 0;
    while (t < T && !layout.view_sees(v, t)) ++t;
    layout.reporter[v] = std::uint32_t(t < T ? t : (T > 0 ? v % T : 0));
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
    for (std::size_t v = 0; v < num_views; ++v) job.tile_views[t] += layout.view_sees(v, t) ? 1 : 0;
  }
  // Plain JSON, written by hand: the library does not link a JSON writer for
  // this alone, and the file is a flat record.
  std::ostringstream out;
  out << "{\n  \"format\": \"sml tile plan\",\n  \"version\": 1,\n  \"key\": " << json_string(job.key)
      << ",\n  \"tile_size\": " << layout.plan.tile_size << ",\n  \"faces\": " << layout.plan.node_tile.size()
      << ",\n  \"views\": " << num_views << ",\n  \"tiles\": [";
  for (std::size_t t = 0; t < T; ++t) {
    const Cell_coordinates& b = layout.plan.tiles[t];
    out << (t ? ",\n" : "\n") << "    {\"tile\": " << t << ", \"block\": [" << b[0] << ", " << b[1] << ", " << b[2]
        << "], \"faces\": " << job.tile_faces[t] << ", \"views\": " << job.tile_views[t]
        << ", \"result\": " << json_string((std::filesystem::path("tiles") / (std::to_string(t) + ".tile")).string()) << "}";
  }
  out << "\n  ]\n}\n";
  create_output_folders(job.work / "tiles");
  job.written = job.work / "tiles.json";
  write_file_atomically(job.written, out.str());
}

void run_tile_job(const Triangle_arrays& triangles, const std::vector<View>& views,
                  const std::vector<Class_info>& classes, const Data_term_options& data,
                  const Tile_job_layout& layout, Tile_job& job)
{
  const std::size_t T = layout.num_tiles(), K = job.tile, V = views.size();
  job.tiles = T;
  if (K >= T)
    throw Option_error("tile", "expected a tile of the plan, 0 to " + std::to_string(T - 1) + " (" +
                                 std::to_string(T) + " tiles), found " + std::to_string(K));
  auto subset = std::make_shared<Data_term_subset>();
  subset->views.assign(V, 0);
  for (std::size_t v = 0; v < V; ++v) {
    subset->views[v] = layout.view_sees(v, K) || layout.reporter[v] == K ? 1 : 0;
    job.views_read += subset->views[v];
  }
  subset->faces.assign(triangles.num_faces(), 0);
  const std::uint32_t* first = layout.plan.tile_nodes.data() + layout.plan.tile_offsets[K];
  const std::uint32_t* last = layout.plan.tile_nodes.data() + layout.plan.tile_offsets[K + 1];
  for (const std::uint32_t* f = first; f != last; ++f) subset->faces[*f] = 1;
  Data_term_options part = data;
  part.subset = subset;
  const Class_evidence ev = class_evidence_of_triangles(triangles, views, classes, part);

  const std::size_t C = std::size_t(ev.num_classes), n = std::size_t(last - first);
  job.tile_faces.assign(1, n);
  std::vector<std::uint32_t> faces(first, last);
  std::vector<double> mass(n * C);
  std::vector<float> area(n);
  std::vector<std::uint32_t> count(ev.view_count.empty() ? 0 : n);
  for (std::size_t i = 0; i < n; ++i) {
    std::copy_n(ev.mass.begin() + std::ptrdiff_t(faces[i] * C), C, mass.begin() + std::ptrdiff_t(i * C));
    area[i] = ev.seen_area[faces[i]];
    if (!count.empty()) count[i] = ev.view_count[faces[i]];
  }
  std::vector<std::uint64_t> reported;
  for (std::size_t v = 0; v < V; ++v)
    if (layout.reporter[v] == K) reported.push_back(v);
  Message_writer w;
  w.string(tile_result_magic).value(tile_result_version).string(job.key);
  w.value(std::uint64_t(K)).value(std::uint64_t(T)).value(std::uint64_t(triangles.num_faces()));
  w.value(std::int32_t(C)).value(std::uint64_t(V));
  w.vector(faces).vector(mass).vector(area).vector(count).vector(reported);
  for (const std::uint64_t v : reported) write_view_coverage(w, ev.views[v]);
  const Message bytes = w.take();
  create_output_folders(job.work / "tiles");
  job.written = tile_result_path(job.work, K);
  write_file_atomically(job.written, std::string(bytes.begin(), bytes.end()));
}

Class_evidence merge_tile_jobs(const Tile_job_layout& layout, std::size_t num_views, int num_classes,
                               bool count_views, Tile_job& job)
{
  const std::size_t T = layout.num_tiles(), F = layout.plan.node_tile.size(), C = std::size_t(num_classes);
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
  Class_evidence ev;
  ev.num_classes = num_classes;
  ev.mass.assign(F * C, 0.0);
  ev.seen_area.assign(F, 0.f);
  if (count_views) ev.view_count.assign(F, 0);
  ev.views.resize(num_views);
  std::vector<std::uint8_t> reported(num_views, 0);
  for (std::size_t t = 0; t < T; ++t) {
    const std::filesystem::path path = tile_result_path(job.work, t);
    std::ifstream in(path, std::ios::binary);
    const Message bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) throw Input_error(path, "cannot read the tile result");
    const auto refuse = [&](const std::string& what) {
      throw Input_error(path, what + "; rerun it with: sml tiles run --work " + job.work.string() + " --tile " +
                                std::to_string(t));
    };
    try {
      Message_reader r(bytes);
      if (r.string() != tile_result_magic) refuse("not a tile result of sml (its first bytes)");
      if (const std::uint32_t version = r.value<std::uint32_t>(); version != tile_result_version)
        refuse("format version " + std::to_string(version) + ", expected " + std::to_string(tile_result_version));
      if (r.string() != job.key) refuse("made for another plan (key): the plan was made again since");
      const std::uint64_t tile = r.value<std::uint64_t>(), tiles = r.value<std::uint64_t>();
      const std::uint64_t faces_total = r.value<std::uint64_t>();
      const std::int32_t classes = r.value<std::int32_t>();
      const std::uint64_t views = r.value<std::uint64_t>();
      if (tile != t || tiles != T || faces_total != F || classes != num_classes || views != num_views)
        refuse("tile " + std::to_string(tile) + " of " + std::to_string(tiles) + ", " + std::to_string(faces_total) +
               " faces, " + std::to_string(classes) + " classes, " + std::to_string(views) + " views; expected tile " +
               std::to_string(t) + " of " + std::to_string(T) + ", " + std::to_string(F) + " faces, " +
               std::to_string(C) + " classes, " + std::to_string(num_views) + " views");
      const std::vector<std::uint32_t> faces = r.vector<std::uint32_t>();
      const std::vector<double> mass = r.vector<double>();
      const std::vector<float> area = r.vector<float>();
      const std::vector<std::uint32_t> count = r.vector<std::uint32_t>();
      const std::vector<std::uint64_t> views_reported = r.vector<std::uint64_t>();
      const std::size_t n = layout.plan.tile_offsets[t + 1] - layout.plan.tile_offsets[t];
      if (faces.size() != n ||
          !std::equal(faces.begin(), faces.end(), layout.plan.tile_nodes.begin() + std::ptrdiff_t(layout.plan.tile_offsets[t])))
        refuse("its faces are not the plan's tile " + std::to_string(t) + " (" + std::to_string(faces.size()) +
               " faces, the tile has " + std::to_string(n) + ")");
      if (mass.size() != n * C || area.size() != n || count.size() != (count_views ? n : 0))
        refuse("sums of " + std::to_string(mass.size()) + " values, " + std::to_string(area.size()) + " areas and " +
               std::to_string(count.size()) + " view counts for " + std::to_string(n) + " faces and " +
               std::to_string(C) + " classes");
      for (std::size_t i = 0; i < n; ++i) {
        std::copy_n(mass.begin() + std::ptrdiff_t(i * C), C, ev.mass.begin() + std::ptrdiff_t(faces[i] * C));
        ev.seen_area[faces[i]] = area[i];
        if (count_views) ev.view_count[faces[i]] = count[i];
      }
      for (const std::uint64_t v : views_reported) {
        if (v >= num_views || layout.reporter[v] != t || reported[v])
          refuse("it reports view " + std::to_string(v) + ", which the plan gives to tile " +
                 (v < num_views ? std::to_string(layout.reporter[v]) : std::string("none")));
        ev.views[v] = read_view_coverage(r);
        reported[v] = 1;
      }
      if (!r.at_end()) refuse("bytes after its contents");
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const Input_error*>(&e)) throw;
      refuse("truncated (" + std::to_string(bytes.size()) + " bytes)");
    }
  }
  for (std::size_t v = 0; v < num_views; ++v)
    if (!reported[v])
      throw Input_error(tile_result_path(job.work, layout.reporter[v]),
                        "does not report view " + std::to_string(v) + ", which the plan gives it");
  return ev;
}

} // namespace sml::internal
