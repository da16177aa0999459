// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_OBJ_EXPORT_H
#define SML_IO_OBJ_EXPORT_H

/// \file obj_export.h
/// A labeled mesh as Wavefront OBJ + MTL, for viewers that ignore PLY face colours.

#include <sml/mesh.h>
#include <sml/scene.h>

#include <filesystem>
#include <string>
#include <vector>

namespace sml {

/// The material name of a class in the MTL file: its name with every
/// character other than letters, digits, '-' and '_' replaced by '_'.
std::string obj_material_name(const Class_info& c);

/// Writes `obj_path` (e.g. labeled.obj) and, beside it, the MTL file of the
/// same stem (labeled.mtl) with one material per class (`Kd` = the class
/// colour / 255, `Ka` black, no specular) and `unlabeled` (grey) for label -1.
/// Vertices are written with the origin added back (the file's coordinates,
/// 17 significant digits); face i of the OBJ is face i of the mesh, and a
/// `usemtl` line starts every run of faces with the same label. A mesh that
/// read_mesh repaired is written as the file had it (its vertices, each face's
/// indices in the file's order; see Mesh_read_report). Both files are
/// written atomically.
/// \param obj_path the .obj file
/// \param mesh a triangle mesh without removed elements
/// \param origin added to every vertex (Scene::origin)
/// \param labels one label per face, -1 or a class index
/// \param classes the classes, index order
/// \throws std::invalid_argument for a label out of range
/// \throws Output_error if a file cannot be written
void write_labeled_obj(const std::filesystem::path& obj_path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes);

} // namespace sml

#endif // SML_IO_OBJ_EXPORT_H
