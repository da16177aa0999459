// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_LABELED_MESH_INPUT_H
#define SML_DEMO_LABELED_MESH_INPUT_H

// The inputs of `sml transfer` and `sml export`: a mesh (a scene folder's, or a
// mesh file), its classes, a labeling of it and the scene's CRS.

#include <sml/io/crs.h>
#include <sml/scene.h>

#include <filesystem>
#include <optional>
#include <vector>

namespace sml::cli {

struct Labeled_mesh_input
{
  Mesh mesh;                         ///< recentred when read from a scene (origin), as read from a mesh file otherwise
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Class_info> classes;
  std::vector<int> labels;           ///< one per face, -1 or a class index
  std::optional<Coordinate_reference_system> crs;
  std::filesystem::path mesh_path, classes_path, sparse_dir;
};

/// `scene` (read_scene without likelihoods or ground truth; its sparse/ model
/// or `cameras`) or `mesh_file` (read_mesh; classes from `classes_file` or the
/// classes.txt beside the mesh; CRS from the crs.txt beside it); `crs_file`
/// instead of the folder's crs.txt. Labels from labels.txt or a labeled.ply,
/// one per face and each -1 or a class index (else Input_error naming the file
/// and the line or face).
Labeled_mesh_input read_labeled_mesh_input(const std::filesystem::path& scene, const std::filesystem::path& mesh_file,
                                           const std::filesystem::path& labels_file,
                                           const std::filesystem::path& classes_file,
                                           const std::filesystem::path& crs_file,
                                           const std::filesystem::path& cameras);

} // namespace sml::cli

#endif // SML_DEMO_LABELED_MESH_INPUT_H
