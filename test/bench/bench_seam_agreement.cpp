// SPDX-License-Identifier: GPL-3.0-or-later
// Seam-agreement benchmark (issue 15, doc/experiments/seam_agreement_4m.md):
// how far the labels of a tiled `sml label` run agree with a reference run
// (the untiled one), binned by the distance of each face to the nearest seam
// of the tile plan.
//
//   bench_seam_agreement --scene SCENE --reference REF/labels.txt OTHER/labels.txt ...
//       [--seen VOID/labels.txt] [--tile-size auto|N] [--cell-fraction F | --cell-size S] [--up X Y Z] [--json]
//
// The scene is read as `sml label` reads it (sml::read_scene), the face
// geometry is the program's (compute_face_geometry of the mesh and its
// halfedge adjacency), and the tile plan is the program's own
// (sml::internal::labeling_tile_plan with these label options and the up
// vector from the cameras, or --up), so the tiles are those the labeled runs
// used when they were given the same --tile-size and cell options.
//
// A face is a *seam face* (distance 0) when one of its adjacent faces lies in
// another tile; every other face's distance is its number of edge hops over
// the face adjacency to the nearest seam face (multi-source breadth-first
// search). Faces whose connected component has no seam face are counted in the
// last bin and also reported apart ("unreached").
//
// Per labels file: agreement with the reference by face count and by face
// area, overall and in the bins 0, 1, 2-3, 4-7, 8-15, 16-31, 32+ hops; the
// worst bin (lowest agreement) by count and by area. With --seen (the
// labels.txt of an `sml label --unseen void` run, whose -1 faces are those no
// view with evidence sees) the same figures over the seen faces too: an unseen
// face has a uniform data cost, so its label is decided by the smoothness term
// alone and often ties. A table, or JSON with --json. A benchmark that prints figures, not a test: it is not registered
// with ctest.

#include <sml/error.h>
#include <sml/internal/tiled_labeling.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/mesh.h>
#include <sml/priors/scene_frame.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace sml;

/// The bins of the seam distance: [lower, upper] hops, the last one open.
struct Distance_bin
{
  std::uint32_t lower = 0, upper = 0;
  std::string name;
};

const std::vector<Distance_bin>& distance_bins()
{
  static const std::vector<Distance_bin> bins = {
    {0, 0, "0"},      {1, 1, "1"},        {2, 3, "2-3"}, {4, 7, "4-7"}, {8, 15, "8-15"}, {16, 31, "16-31"},
    {32, std::numeric_limits<std::uint32_t>::max(), "32+"}};
  return bins;
}

constexpr std::uint32_t unreached = std::numeric_limits<std::uint32_t>::max();

std::size_t bin_of_distance(std::uint32_t d)
{
  const std::vector<Distance_bin>& bins = distance_bins();
  for (std::size_t b = 0; b < bins.size(); ++b)
    if (d >= bins[b].lower && d <= bins[b].upper) return b;
  return bins.size() - 1;
}

/// The face adjacency as CSR: the neighbours of face f are
/// `neighbours[offsets[f] .. offsets[f + 1])` (self-loops left out).
struct Face_neighbours
{
  std::vector<std::size_t> offsets;
  std::vector<std::uint32_t> neighbours;
};

Face_neighbours face_neighbours(const std::vector<std::array<std::uint32_t, 2>>& adjacency, std::size_t F)
{
  Face_neighbours n;
  n.offsets.assign(F + 1, 0);
  for (const auto& e : adjacency)
    if (e[0] != e[1]) {
      ++n.offsets[e[0] + 1];
      ++n.offsets[e[1] + 1];
    }
  for (std::size_t f = 0; f < F; ++f) n.offsets[f + 1] += n.offsets[f];
  n.neighbours.resize(n.offsets[F]);
  std::vector<std::size_t> next(n.offsets.begin(), n.offsets.end() - 1);
  for (const auto& e : adjacency)
    if (e[0] != e[1]) {
      n.neighbours[next[e[0]]++] = e[1];
      n.neighbours[next[e[1]]++] = e[0];
    }
  return n;
}

/// Hops from every face to the nearest face with a neighbour in another tile
/// (`unreached` where its component has none).
std::vector<std::uint32_t> seam_distances(const Face_neighbours& n, const std::vector<std::uint32_t>& face_tile)
{
  const std::size_t F = face_tile.size();
  std::vector<std::uint32_t> distance(F, unreached);
  std::vector<std::uint32_t> queue;
  queue.reserve(F);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t k = n.offsets[f]; k < n.offsets[f + 1]; ++k)
      if (face_tile[n.neighbours[k]] != face_tile[f]) {
        distance[f] = 0;
        queue.push_back(std::uint32_t(f));
        break;
      }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t f = queue[head];
    for (std::size_t k = n.offsets[f]; k < n.offsets[f + 1]; ++k) {
      const std::uint32_t g = n.neighbours[k];
      if (distance[g] == unreached) {
        distance[g] = distance[f] + 1;
        queue.push_back(g);
      }
    }
  }
  return distance;
}

/// Faces and area of one bin, and how many of them agree.
struct Agreement_count
{
  std::size_t faces = 0, agreeing_faces = 0;
  double area = 0.0, agreeing_area = 0.0;

  double by_count() const { return faces ? double(agreeing_faces) / double(faces) : 1.0; }
  double by_area() const { return area > 0.0 ? agreeing_area / area : 1.0; }
};

/// Agreement over some faces: overall and per distance bin.
struct Binned_agreement
{
  Agreement_count overall;
  std::vector<Agreement_count> bins = std::vector<Agreement_count>(distance_bins().size());
  Agreement_count unreached;  ///< the faces of components without a seam face (also in the last bin)
  std::size_t worst_by_count = 0, worst_by_area = 0;  ///< bin indices, among the non-empty bins

  void add(std::size_t bin, bool same, double area, bool is_unreached)
  {
    for (Agreement_count* c : {&bins[bin], &overall, is_unreached ? &unreached : nullptr}) {
      if (!c) continue;
      ++c->faces;
      c->area += area;
      if (same) {
        ++c->agreeing_faces;
        c->agreeing_area += area;
      }
    }
  }

  void find_worst()
  {
    bool first = true;
    for (std::size_t b = 0; b < bins.size(); ++b) {
      if (bins[b].faces == 0) continue;
      if (first || bins[b].by_count() < bins[worst_by_count].by_count()) worst_by_count = b;
      if (first || bins[b].by_area() < bins[worst_by_area].by_area()) worst_by_area = b;
      first = false;
    }
  }
};

struct File_agreement
{
  std::string path;
  Binned_agreement all;   ///< every face
  Binned_agreement seen;  ///< the faces some view with evidence sees (with --seen; else empty)
};

/// `seen`: empty, or per face whether a view with evidence sees it.
File_agreement agreement(const std::string& path, const std::vector<int>& reference, const std::vector<int>& labels,
                         const std::vector<double>& areas, const std::vector<std::uint32_t>& distance,
                         const std::vector<std::size_t>& face_bin, const std::vector<bool>& seen)
{
  File_agreement a;
  a.path = path;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const bool same = labels[f] == reference[f];
    a.all.add(face_bin[f], same, areas[f], distance[f] == unreached);
    if (!seen.empty() && seen[f]) a.seen.add(face_bin[f], same, areas[f], distance[f] == unreached);
  }
  a.all.find_worst();
  a.seen.find_worst();
  return a;
}

std::string json_string(const std::string& s)
{
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void print_json_count(const Agreement_count& c)
{
  std::printf("{\"faces\": %zu, \"agreeing_faces\": %zu, \"area\": %.17g, \"agreeing_area\": %.17g, "
              "\"by_count\": %.17g, \"by_area\": %.17g}",
              c.faces, c.agreeing_faces, c.area, c.agreeing_area, c.by_count(), c.by_area());
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int main(int argc, char** argv)
{
  CLI::App app("Agreement of labels.txt files with a reference, binned by the distance to the tile seams "
               "(issue 15)");
  std::filesystem::path scene_dir, reference_path;
  std::vector<std::filesystem::path> label_paths;
  std::string tile_size = "auto";
  sml::Labeling_options o;
  std::vector<double> up;
  std::filesystem::path seen_path;
  bool json = false;
  app.add_option("--scene", scene_dir, "Scene folder (the one the labels were computed on)")->required();
  app.add_option("--reference", reference_path, "labels.txt of the reference run (the untiled one)")->required();
  app.add_option("labels", label_paths, "labels.txt files compared with the reference")->required();
  app.add_option("--tile-size", tile_size, "The tiles whose seams are measured, as `sml label --tile-size` (>= 1 or auto)")
    ->capture_default_str();
  auto* cs = app.add_option("--cell-size", o.local.cell_size, "As `sml label --cell-size`");
  app.add_option("--cell-fraction", o.local.cell_fraction, "As `sml label --cell-fraction`")
    ->excludes(cs)
    ->capture_default_str();
  app.add_option("--seen", seen_path,
                 "labels.txt of an `sml label --unseen void` run of this scene: its -1 faces are the unseen ones; "
                 "agreement is then also given over the seen faces")
    ->check(CLI::ExistingFile);
  app.add_option("--up", up, "As `sml label --up` (default: from the cameras)")->expected(3);
  app.add_flag("--json", json, "Print JSON instead of a table");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto t0 = std::chrono::steady_clock::now();
    if (tile_size == "auto") {
      o.tiling.tile_size = sml::Labeling_options::Tiling::automatic;
    } else {
      o.tiling.tile_size = std::stoi(tile_size);
      if (o.tiling.tile_size < 1) throw std::invalid_argument("--tile-size: expected auto or N >= 1");
    }
    if (!up.empty()) o.up = Eigen::Vector3d(up[0], up[1], up[2]);

    sml::Scene_read_options read_options;
    read_options.read_ground_truth = false;
    read_options.require_likelihoods = false;
    const sml::Scene scene = sml::read_scene(scene_dir, read_options);
    const sml::Triangle_arrays triangles = sml::make_triangle_arrays(scene.mesh);
    const sml::Face_geometry geometry = sml::compute_face_geometry(scene.mesh, triangles);
    const std::size_t F = geometry.centroids.size();

    // The program's plan: the same up vector (labeling_up, as run_labeling) and labeling_tile_plan.
    sml::Labeling_report report;
    report.up = sml::labeling_up(o.up, &scene.views);
    const std::optional<sml::Tile_plan> plan = sml::internal::labeling_tile_plan(geometry, o, report);
    if (!plan) {
      std::cerr << "bench_seam_agreement: --tile-size " << tile_size << " leaves this scene of " << F
                << " faces untiled: there is no seam to measure\n";
      return 2;
    }
    const Face_neighbours neighbours = face_neighbours(geometry.adjacency, F);
    const std::vector<std::uint32_t> distance = seam_distances(neighbours, plan->node_tile);
    std::vector<std::size_t> face_bin(F);
    std::size_t unreached_faces = 0, seam_faces = 0;
    std::uint32_t largest_distance = 0;
    for (std::size_t f = 0; f < F; ++f) {
      face_bin[f] = bin_of_distance(distance[f]);
      if (distance[f] == 0) ++seam_faces;
      if (distance[f] == unreached)
        ++unreached_faces;
      else
        largest_distance = std::max(largest_distance, distance[f]);
    }
    const double setup_seconds = seconds_since(t0);

    const std::vector<int> reference = sml::read_face_labels(reference_path, F);
    std::vector<bool> seen;
    std::size_t seen_faces = 0;
    if (!seen_path.empty()) {
      const std::vector<int> void_labels = sml::read_face_labels(seen_path, F);
      seen.resize(F);
      for (std::size_t f = 0; f < F; ++f) {
        seen[f] = void_labels[f] >= 0;
        seen_faces += seen[f] ? 1 : 0;
      }
    }
    std::vector<File_agreement> files;
    for (const std::filesystem::path& p : label_paths)
      files.push_back(agreement(p.string(), reference, sml::read_face_labels(p, F), geometry.areas, distance, face_bin, seen));

    const std::vector<Distance_bin>& bins = distance_bins();
    if (json) {
      const auto print_binned = [&](const Binned_agreement& b) {
        std::printf("{\"overall\": ");
        print_json_count(b.overall);
        std::printf(",\n    \"bins\": [");
        for (std::size_t k = 0; k < b.bins.size(); ++k) {
          std::printf("%s\n     ", k ? "," : "");
          print_json_count(b.bins[k]);
        }
        std::printf("],\n    \"unreached\": ");
        print_json_count(b.unreached);
        std::printf(",\n    \"worst_bin_by_count\": %s, \"worst_bin_by_area\": %s}",
                    json_string(bins[b.worst_by_count].name).c_str(), json_string(bins[b.worst_by_area].name).c_str());
      };
      std::printf("{\"scene\": %s, \"faces\": %zu, \"edges\": %zu, \"reference\": %s, \"seen_from\": %s,\n",
                  json_string(scene_dir.string()).c_str(), F, geometry.adjacency.size(),
                  json_string(reference_path.string()).c_str(),
                  seen.empty() ? "null" : json_string(seen_path.string()).c_str());
      std::printf(" \"seen_faces\": %zu,\n", seen_faces);
      std::printf(" \"tiling\": {\"tile_size\": %d, \"tiles\": %zu, \"seam_faces\": %zu, \"largest_distance\": %u, "
                  "\"unreached_faces\": %zu},\n",
                  plan->tile_size, plan->num_tiles(), seam_faces, largest_distance, unreached_faces);
      std::printf(" \"bins\": [");
      for (std::size_t b = 0; b < bins.size(); ++b) std::printf("%s%s", b ? ", " : "", json_string(bins[b].name).c_str());
      std::printf("],\n \"setup_seconds\": %.3f,\n \"files\": [", setup_seconds);
      for (std::size_t i = 0; i < files.size(); ++i) {
        std::printf("%s\n  {\"path\": %s,\n   \"all\": ", i ? "," : "", json_string(files[i].path).c_str());
        print_binned(files[i].all);
        std::printf(",\n   \"seen\": ");
        if (seen.empty())
          std::printf("null");
        else
          print_binned(files[i].seen);
        std::printf("}");
      }
      std::printf("]}\n");
      return 0;
    }

    // The faces per bin do not depend on the file: from the first (there is at least one).
    std::printf("scene %s: %zu faces, %zu edges; tile size %d: %zu tiles, %zu seam faces; seam distance up to %u "
                "hops, %zu faces unreached (counted in 32+); setup %.1f s\n",
                scene_dir.string().c_str(), F, geometry.adjacency.size(), plan->tile_size, plan->num_tiles(),
                seam_faces, largest_distance, unreached_faces, setup_seconds);
    std::printf("reference %s\n", reference_path.string().c_str());
    if (!seen.empty()) std::printf("seen faces (from %s): %zu\n", seen_path.string().c_str(), seen_faces);
    const auto print_counts = [&](const char* what, const Binned_agreement& b) {
      std::printf("%-18s", (std::string(what) + " faces").c_str());
      for (const Agreement_count& c : b.bins) std::printf(" %10zu", c.faces);
      std::printf(" %10zu\n%-18s", b.overall.faces, (std::string(what) + " area %").c_str());
      for (const Agreement_count& c : b.bins) std::printf(" %10.3f", 100.0 * c.area / b.overall.area);
      std::printf(" %10.3f\n", 100.0);
    };
    const auto print_agreement = [&](const char* what, const Binned_agreement& b) {
      std::printf("%-18s", (std::string("  ") + what + " by count %").c_str());
      for (const Agreement_count& c : b.bins) std::printf(" %10.4f", 100.0 * c.by_count());
      std::printf(" %10.4f\n%-18s", 100.0 * b.overall.by_count(), (std::string("  ") + what + " by area %").c_str());
      for (const Agreement_count& c : b.bins) std::printf(" %10.4f", 100.0 * c.by_area());
      std::printf(" %10.4f\n%-18s", 100.0 * b.overall.by_area(), (std::string("  ") + what + " differing").c_str());
      for (const Agreement_count& c : b.bins) std::printf(" %10zu", c.faces - c.agreeing_faces);
      std::printf(" %10zu\n  %s worst bin: %s by count, %s by area\n", b.overall.faces - b.overall.agreeing_faces,
                  what, bins[b.worst_by_count].name.c_str(), bins[b.worst_by_area].name.c_str());
      std::printf("  %s unreached (in 32+): %zu faces, %zu differing, %.4f%% by count, %.4f%% by area\n", what,
                  b.unreached.faces, b.unreached.faces - b.unreached.agreeing_faces, 100.0 * b.unreached.by_count(),
                  100.0 * b.unreached.by_area());
    };
    std::printf("%-18s", "hops");
    for (const Distance_bin& b : bins) std::printf(" %10s", b.name.c_str());
    std::printf(" %10s\n", "all");
    print_counts("all", files.front().all);
    if (!seen.empty()) print_counts("seen", files.front().seen);
    for (const File_agreement& a : files) {
      std::printf("%s\n", a.path.c_str());
      print_agreement("all", a.all);
      if (!seen.empty()) print_agreement("seen", a.seen);
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_seam_agreement: error: " << e.what() << "\n";
    return 1;
  }
}
