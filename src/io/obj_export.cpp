// SPDX-License-Identifier: GPL-3.0-or-later
// labeled.obj + labeled.mtl: one material per class.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/obj_export.h>

#include "io/input_mesh_order.h"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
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
  // Checked first, in face order, so that the error names the first bad face
  // whatever the threads do below.
  for (face_descriptor f : mesh.faces()) {
    const int l = labels[f.idx()];
    if (l < -1 || l >= static_cast<int>(classes.size()))
      throw std::invalid_argument("write_labeled_obj: face " + std::to_string(f.idx()) + " has label " +
                                  std::to_string(l));
    const halfedge_descriptor h0 = mesh.halfedge(f);
    if (mesh.next(mesh.next(mesh.next(h0))) != h0)
      throw std::invalid_argument("write_labeled_obj: face " + std::to_string(f.idx()) + " is not a triangle");
  }

  // The text is made in blocks of vertices and faces, side by side, and
  // written in order as each is ready (a TBB pipeline): the same bytes as one
  // pass. Formatting 1M faces' 52 MB took 0.12 s and writing it 0.10 s, one
  // after the other; now they overlap, and the text is never whole in memory.
  const internal::Input_mesh_order order(mesh);
  const std::size_t num_vertices = order.num_vertices();
  const std::size_t num_faces = mesh.number_of_faces();  // no garbage: face i is index i
  constexpr std::size_t block = std::size_t(1) << 15;
  const std::size_t vertex_blocks = (num_vertices + block - 1) / block;
  const std::size_t blocks = vertex_blocks + (num_faces + block - 1) / block;
  auto format_block = [&](std::size_t b) {
    std::string out;
    if (b < vertex_blocks) {
      const std::size_t end = std::min(num_vertices, (b + 1) * block);
      out.reserve((end - b * block) * 60);
      for (std::size_t i = b * block; i < end; ++i) {
        const Point_3 p = order.point(i, origin);
        out += "v ";
        append_double(out, p.x());
        out += ' ';
        append_double(out, p.y());
        out += ' ';
        append_double(out, p.z());
        out += '\n';
      }
      return out;
    }
    const std::size_t first = (b - vertex_blocks) * block;
    const std::size_t end = std::min(num_faces, first + block);
    out.reserve((end - first) * 30);
    // A material line where the label changes, the first face's included.
    int current = first == 0 ? -2 : labels[first - 1];
    for (std::size_t i = first; i < end; ++i) {
      const int l = labels[i];
      if (l != current) {
        out += "usemtl ";
        out += l >= 0 ? materials[std::size_t(l)] : std::string("unlabeled");
        out += '\n';
        current = l;
      }
      // The file's vertex order, as write_labeled_ply; OBJ indices are 1-based.
      const std::array<std::uint32_t, 3> t = order.face(face_descriptor(static_cast<Mesh::size_type>(i)));
      out += "f ";
      append_uint(out, std::size_t(t[0]) + 1);
      out += ' ';
      append_uint(out, std::size_t(t[1]) + 1);
      out += ' ';
      append_uint(out, std::size_t(t[2]) + 1);
      out += '\n';
    }
    return out;
  };

  write_file_atomically(mtl_path, mtl);
  Atomic_output_file file(obj_path, true);
  file.stream() << "# written by sml\nmtllib " << mtl_path.filename().string() << "\n";
  std::size_t next = 0;
  tbb::parallel_pipeline(
    // At most this many blocks formatted and not yet written (about 1 MB each).
    std::size_t(4) * std::max(1, tbb::this_task_arena::max_concurrency()),
    tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                        [&](tbb::flow_control& control) -> std::size_t {
                                          if (next == blocks) control.stop();
                                          return next++;
                                        }) &
      tbb::make_filter<std::size_t, std::string>(tbb::filter_mode::parallel, format_block) &
      tbb::make_filter<std::string, void>(tbb::filter_mode::serial_in_order, [&](const std::string& text) {
        file.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
      }));
  file.commit();
}

} // namespace sml
