// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_GLTF_WRITER_H
#define SML_IO_GLTF_WRITER_H

/// \file gltf_writer.h
/// The labeled mesh as binary glTF 2.0 (`labeled.glb`, written with tinygltf)
/// and a 3D Tiles 1.1 tileset (`tileset.json`) whose one tile is that GLB.

#include <sml/io/crs.h>
#include <sml/mesh.h>
#include <sml/scene.h>

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sml {

struct Gltf_write_options
{
  /// Kept in the GLB's `asset.extras.sml.crs` and the tileset's
  /// `asset.extras.sml.crs` (the definition of crs.txt, verbatim); glTF and 3D
  /// Tiles have no field of their own for a projected CRS.
  std::optional<Coordinate_reference_system> crs;
  /// `asset.generator` (GLB) and `asset.extras.sml.generator` (tileset).
  std::string generator = "sml";
};

/// Writes `labeled.glb` atomically: one mesh, one triangle primitive without
/// indices whose vertices are split per face (vertices 3i, 3i+1, 3i+2 are face
/// i), with
/// - POSITION: float32, the mesh's (recentred) coordinates, z-up turned into
///   glTF's y-up as (x, z, -y); the scene origin is not added (float32 would lose
///   it) but kept in `asset.extras.sml.origin` ([x, y, z] in the scene's frame),
///   and the tileset's root transform adds it back;
/// - COLOR_0: the class colour (sRGB of classes.txt turned into glTF's linear
///   values), unsigned byte normalized RGBA, so that plain viewers show the classes;
/// - _FEATURE_ID_0: float32 (exact integers), the face's class index, or the
///   number of classes for an unlabeled face (EXT_mesh_features' nullFeatureId);
/// - EXT_mesh_features on the primitive: one feature ID set (attribute 0,
///   featureCount = number of distinct classes present, propertyTable 0);
/// - EXT_structural_metadata: schema `sml_labels` with the class
///   `semantic_class` (properties `name` STRING, `color` VEC3 UINT8, the
///   sRGB colour) and one property table of one row per class, in class order;
/// - a material with metallic 0 and KHR_materials_unlit (flat class colours),
///   double-sided (meshes are not consistently oriented).
/// \param origin the scene origin (Scene::origin), kept in the extras
/// \param labels one per face, -1 = unlabeled, else an index into `classes`
/// \throws std::invalid_argument for a mesh without faces or labels of another size;
///         Output_error when the file cannot be written
void write_labeled_glb(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const Gltf_write_options& options = {});

/// Writes a 3D Tiles 1.1 `tileset.json` atomically: `asset.version` "1.1", one
/// root tile (refine REPLACE, geometricError 0: the content is the full mesh)
/// whose content uri is `content_uri` (`labeled.glb`), whose boundingVolume is
/// the box of the mesh's bounds in the tile's frame, and whose transform is the
/// translation by `origin`: the scene is put back at its original coordinates
/// in the scene's own frame. For a projected CRS (UTM, ...) this is not the
/// Earth-centred (ECEF) frame that 3D Tiles viewers such as Cesium place
/// tiles in: that needs the CRS's conversion (PROJ), which sml does not do; the
/// CRS is kept in `asset.extras.sml.crs` for a tool that does. The tileset's
/// geometricError is the diagonal of the bounds. glTF's y-up content is turned
/// back to z-up by 3D Tiles' own convention, so the tile frame is the scene's.
/// \throws std::invalid_argument for a mesh without faces; Output_error
void write_labeled_tileset(const std::filesystem::path& path, const std::string& content_uri, const Mesh& mesh,
                           const Eigen::Vector3d& origin, const Gltf_write_options& options = {});

} // namespace sml

#endif // SML_IO_GLTF_WRITER_H
