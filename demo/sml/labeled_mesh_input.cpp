// SPDX-License-Identifier: GPL-3.0-or-later
#include "labeled_mesh_input.h"

#include <sml/error.h>
#include <sml/io/scene_io.h>

#include <algorithm>

namespace sml::cli {

Labeled_mesh_input read_labeled_mesh_input(const std::filesystem::path& scene, const std::filesystem::path& mesh_file,
                                           const std::filesystem::path& labels_file,
                                           const std::filesystem::path& classes_file,
                                           const std::filesystem::path& crs_file,
                                           const std::filesystem::path& cameras)
{
  Labeled_mesh_input in;
  std::filesystem::path crs_folder;
  if (!scene.empty()) {
    Scene_read_options read;
    read.read_ground_truth = false;
    read.require_likelihoods = false;
    read.sparse_dir = cameras;
    read.classes_file = classes_file;
    Scene s = read_scene(scene, read);
    in.mesh = std::move(s.mesh);
    in.origin = s.origin;
    in.classes = std::move(s.classes);
    in.mesh_path = s.mesh_path;
    in.classes_path = classes_file.empty() ? scene / "classes.txt" : classes_file;
    in.sparse_dir = cameras.empty() ? scene / "sparse" : cameras;
    crs_folder = scene;
  } else {
    const std::filesystem::path folder = mesh_file.parent_path().empty() ? "." : mesh_file.parent_path();
    in.classes_path = classes_file.empty() ? folder / "classes.txt" : classes_file;
    in.classes = read_classes(in.classes_path);
    in.mesh = read_mesh(mesh_file);
    in.mesh_path = mesh_file;
    crs_folder = folder;
  }
  if (!crs_file.empty()) in.crs = read_crs(crs_file);
  else in.crs = read_scene_crs(crs_folder);

  const std::size_t faces = in.mesh.number_of_faces();
  std::string ext = labels_file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".ply") {
    in.labels = read_labels_file(labels_file, faces);
    for (std::size_t f = 0; f < in.labels.size(); ++f)
      if (in.labels[f] < -1 || in.labels[f] >= int(in.classes.size()))
        throw Input_error(labels_file, "face " + std::to_string(f) + ": label " + std::to_string(in.labels[f]) +
                                         " is not -1 or a class index of " + in.classes_path.string() + " (0.." +
                                         std::to_string(in.classes.size() - 1) + ")");
  } else {
    in.labels = read_face_labels(labels_file, faces, int(in.classes.size()));
  }
  return in;
}

} // namespace sml::cli
