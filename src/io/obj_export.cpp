// SPDX-License-Identifier: GPL-3.0-or-later
// labeled.obj + labeled.mtl: one material per class.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/obj_export.h>

#include "io/input_mesh_order.h"

#include <charconv>
#include <cstdio>

namespace sml {

namespace {

// std::to_chars: shortest round-trip text, several times faster than streams
// on the 15M coordinates of a 5M-face mesh.
void append_double(std::string& out, double v)
{
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_uint(std::string& out, std::size_t v)
{
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

} // namespace

std::string obj_material_name(const Class_info& c)
{
  std::string name = c.name.empty() ? "class_" + std::to_string(c.index) : c.name;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  return name;
}

void write_labeled_obj(const std::filesystem::path& obj_path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes)
{
  if (mesh.has_garbage()) throw std::invalid_argument("write_labeled_obj: the mesh has removed elements");
  if (labels.size() != mesh.number_of_faces())
    throw std::invalid_argument("write_labeled_obj: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(mesh.number_of_faces()) + " faces");
  std::vector<std::string> materials;
  for (const Class_info& c : classes) materials.push_back(obj_material_name(c));

  std::filesystem::path mtl_path = obj_path;
  mtl_path.replace_extension(".mtl");
  std::string mtl = "# written by sml: one material per class\n";
  auto material = [&](const std::string& name, const std::array<std::uint8_t, 3>& rgb) {
    char line[128];
    std::snprintf(line, sizeof line, "\nnewmtl %s\nKa 0 0 0\nKd %.6g %.6g %.6g\nKs 0 0 0\nd 1\nillum 1\n", name.c_str(),
                  rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
    mtl += line;
  };
  for (std::size_t c = 0; c < classes.size(); ++c) material(materials[c], classes[c].rgb);
  material("unlabeled", {{128, 128, 128}});

  // A repaired mesh is written as the file had it (input_mesh_order.h).
  const internal::Input_mesh_order order(mesh);
  std::string obj;
  obj.reserve(mesh.number_of_vertices() * 60 + mesh.number_of_faces() * 30);
  obj += "# written by sml\nmtllib " + mtl_path.filename().string() + "\n";
  for (std::size_t i = 0; i < order.num_vertices(); ++i) {
    const Point_3 p = order.point(i, origin);
    obj += "v ";
    append_double(obj, p.x());
    obj += ' ';
    append_double(obj, p.y());
    obj += ' ';
    append_double(obj, p.z());
    obj += '\n';
  }
  int current = -2;
  for (face_descriptor f : mesh.faces()) {
    const int l = labels[f.idx()];
    if (l < -1 || l >= static_cast<int>(classes.size()))
      throw std::invalid_argument("write_labeled_obj: face " + std::to_string(f.idx()) + " has label " +
                                  std::to_string(l));
    if (l != current) {
      obj += "usemtl " + (l >= 0 ? materials[l] : std::string("unlabeled")) + "\n";
      current = l;
    }
    const halfedge_descriptor h0 = mesh.halfedge(f);
    if (mesh.next(mesh.next(mesh.next(h0))) != h0)
      throw std::invalid_argument("write_labeled_obj: face " + std::to_string(f.idx()) + " is not a triangle");
    // The file's vertex order, as write_labeled_ply; OBJ indices are 1-based.
    const std::array<std::uint32_t, 3> t = order.face(f);
    obj += "f ";
    append_uint(obj, std::size_t(t[0]) + 1);
    obj += ' ';
    append_uint(obj, std::size_t(t[1]) + 1);
    obj += ' ';
    append_uint(obj, std::size_t(t[2]) + 1);
    obj += '\n';
  }
  write_file_atomically(mtl_path, mtl);
  write_file_atomically(obj_path, obj);
}

} // namespace sml
