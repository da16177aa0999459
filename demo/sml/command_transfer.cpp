// SPDX-License-Identifier: GPL-3.0-or-later
// sml transfer (--scene DIR | --mesh FILE) --labels FILE [--points FILE] --out cloud.las [--max-distance D] [--class-map FILE]
#include "command_labels_out.h"
#include "labeled_mesh_input.h"
#include "number_checks.h"

#include <sml/io/las_writer.h>
#include <sml/io/point_cloud_io.h>
#include <sml/io/point_label_transfer.h>

#include <ctime>
#include <iostream>
#include <memory>
#include <sstream>

namespace sml::cli {

Run add_transfer_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path scene, mesh, labels, points, out, class_map, classes, crs, cameras;
    double max_distance = -1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
    "transfer", "Carry face labels to a point cloud (COLMAP points3D, PLY): a classified LAS 1.4 file with ASPRS codes");
  auto* scene = cmd->add_option("--scene", a->scene, "Scene folder: its mesh, classes.txt, crs.txt and sparse/points3D.*");
  auto* mesh = cmd->add_option("--mesh", a->mesh,
                               "Mesh file instead of a scene (coordinates as in the file; classes.txt and crs.txt "
                               "beside it unless --classes, --crs)")
                 ->excludes(scene);
  scene->excludes(mesh);
  cmd->add_option("--labels", a->labels, "labels.txt or labeled.ply of that mesh")->required();
  cmd->add_option("--points", a->points,
                  "points3D.txt, points3D.bin (COLMAP) or a PLY point cloud (default: the scene's sparse/points3D.txt, "
                  "else .bin)");
  cmd->add_option("--out", a->out, "The LAS file to write")->required();
  cmd->add_option("--max-distance", a->max_distance,
                  "A point farther than this from every facet is unclassified (scene units; default: " +
                    internal::short_number(default_transfer_edge_lengths) + " x the mean edge length of the mesh)")
    ->check(finite_number(0.0));
  cmd->add_option("--class-map", a->class_map,
                  "Class name -> ASPRS code file ('NAME CODE' lines); classes it does not name keep the defaults "
                  "(doc/manual.md)");
  cmd->add_option("--classes", a->classes, "Classes file instead of the scene's (or the mesh's folder's) classes.txt");
  cmd->add_option("--crs", a->crs, "CRS file (WKT or EPSG:<code>) instead of the scene's crs.txt");
  cmd->add_option("--cameras", a->cameras, "COLMAP model folder instead of SCENE/sparse (and its points3D)");

  return [a]() {
    Stopwatch total, clock;
    if (a->scene.empty() && a->mesh.empty()) throw CLI::ValidationError("--scene", "give --scene DIR or --mesh FILE");
    if (a->scene.empty() && a->points.empty())
      throw CLI::ValidationError("--points", "with --mesh, give the point cloud with --points");
    const Labeled_mesh_input in =
      read_labeled_mesh_input(a->scene, a->mesh, a->labels, a->classes, a->crs, a->cameras);
    const std::vector<std::uint8_t> codes = asprs_class_codes(in.classes, a->class_map);
    const std::filesystem::path points_path = a->points.empty() ? colmap_points3d_path(in.sparse_dir) : a->points;
    const Point_cloud cloud = read_point_cloud(points_path);
    const double load_seconds = clock.lap();
    log("loaded " + std::to_string(in.mesh.number_of_faces()) + " faces, " + std::to_string(cloud.size()) +
        " points of " + points_path.string() + " in " + std::to_string(load_seconds) + " s");

    const double edge = mean_edge_length(in.mesh);
    const double max_distance = a->max_distance >= 0 ? a->max_distance : default_transfer_edge_lengths * edge;
    std::vector<Eigen::Vector3d> local(cloud.points.size());
    for (std::size_t i = 0; i < local.size(); ++i) local[i] = cloud.points[i] - in.origin;
    clock.lap();
    const std::clock_t cpu_start = std::clock();  // CPU seconds of every thread of the process
    const Point_labels transferred = transfer_face_labels_to_points(in.mesh, in.labels, local, max_distance);
    const double transfer_seconds = clock.lap();
    const double transfer_cpu_seconds = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    local.clear();
    local.shrink_to_fit();

    std::vector<std::uint8_t> classification(cloud.size(), asprs_unclassified);
    std::vector<std::size_t> per_class(in.classes.size(), 0);
    std::size_t unclassified = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const int l = transferred.labels[i];
      if (l >= 0) {
        classification[i] = codes[std::size_t(l)];
        ++per_class[std::size_t(l)];
      } else {
        ++unclassified;
      }
    }
    Las_write_options options;
    options.crs = in.crs;
    options.generating_software = std::string("sml ") + SML_VERSION;
    const std::filesystem::path parent = a->out.parent_path();
    if (!parent.empty()) make_output_dir(parent);
    write_las(a->out, cloud.points, classification, cloud.colors, options);
    const double write_seconds = clock.lap();

    std::ostringstream summary;
    summary << "max distance " << max_distance << (a->max_distance >= 0 ? "" : " (" + internal::short_number(default_transfer_edge_lengths) + " x mean edge " + std::to_string(edge) + ")")
            << "; " << transferred.within_distance << " of " << cloud.size() << " points within it";
    log(summary.str());
    for (std::size_t c = 0; c < in.classes.size(); ++c)
      log("  " + in.classes[c].name + " (ASPRS " + std::to_string(int(codes[c])) + "): " + std::to_string(per_class[c]) +
          " points");
    log("  unclassified (ASPRS 1): " + std::to_string(unclassified) + " points");
    const double millions = double(cloud.size()) / 1e6;
    log("transfer " + std::to_string(transfer_seconds) + " s wall, " + std::to_string(transfer_cpu_seconds) +
        " s CPU (tree " + std::to_string(transferred.build_seconds) + " s, queries " +
        std::to_string(transferred.query_seconds) + " s: " + std::to_string(transferred.query_seconds / millions) +
        " s per million points), write " +
        std::to_string(write_seconds) + " s; wrote " + a->out.string() + " (LAS 1.4, point format " +
        (cloud.has_colors() ? "7" : "6") + (in.crs ? ", CRS " + in.crs->source.string() : ", no CRS") + ") in " +
        std::to_string(total.seconds()) + " s total");
    return int(exit_ok);
  };
}

} // namespace sml::cli
