// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SCENE_H
#define SML_SCENE_H

/// \file scene.h
/// A scene: the mesh, the classes, the calibrated views and where their
/// likelihoods and ground truth are (see doc/scene_format.md).

#include <sml/camera.h>
#include <sml/mesh.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sml {

/// Preferred orientation of a class's facet normals with respect to gravity,
/// used by the handcrafted prior of Blaha et al. 2017.
enum class Class_orientation { none, up, down, horizontal };

/// One semantic class, a line "<index> <name> <r> <g> <b> [orientation]" of classes.txt.
struct Class_info
{
  int index = 0;
  std::string name;
  std::array<std::uint8_t, 3> rgb{{0, 0, 0}};
  /// Optional 6th column: up | down | horizontal | none. When absent, the
  /// gravity prior uses the defaults ground -> up, wall -> horizontal.
  std::optional<Class_orientation> orientation;
};

/// One calibrated image of the scene.
struct View
{
  int image_id = 0;
  std::string name;   ///< NAME from images.txt, may contain subfolders
  std::string stem;   ///< NAME without its extension
  Camera camera;      ///< intrinsics at the camera's full resolution
  Pose pose;          ///< world-to-camera, for the recentred mesh coordinates
  std::filesystem::path likelihood_path; ///< likelihoods/<stem>.npy or .png; empty if none
  std::filesystem::path gt_path;         ///< gt/<stem>.png; empty if none
};

/// A scene folder loaded in memory. Mesh coordinates are recentred: a mesh
/// vertex X of the file is stored as X - origin (UTM-like coordinates would
/// otherwise lose precision in float buffers); view poses are adjusted.
struct Scene
{
  std::filesystem::path root;
  std::filesystem::path mesh_path;
  Mesh mesh;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Class_info> classes;
  std::vector<View> views;
  /// gt_faces.txt if present: one label per face, -1 = void; empty otherwise.
  std::vector<int> gt_faces;

  int num_classes() const { return static_cast<int>(classes.size()); }
};

} // namespace sml

#endif // SML_SCENE_H
