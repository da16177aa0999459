// SPDX-License-Identifier: GPL-3.0-or-later
// Fixed-labels files (sml label --fixed-labels): "FACE CLASS" text lines, or a
// labeled PLY whose face property "label" fixes the faces with a class index.
#include <sml/io/fixed_labels.h>

#include <sml/error.h>
#include <sml/io/scene_io.h>

#include "io/ply_format.h"
#include "io/text_parsing.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>

namespace sml {

namespace {

std::string mesh_name(const Fixed_labels_mesh& mesh) { return mesh.name.empty() ? "the mesh" : mesh.name; }

/// "sky, road, car" (the first few names).
std::string class_list(const std::vector<Class_info>& classes)
{
  std::string s;
  for (std::size_t i = 0; i < classes.size() && i < 8; ++i) s += (i ? ", " : "") + classes[i].name;
  if (classes.size() > 8) s += ", ...";
  return s;
}

/// The class of a token: a class name first, else a class index.
int class_of(std::string_view token, const std::vector<Class_info>& classes)
{
  for (std::size_t c = 0; c < classes.size(); ++c)
    if (classes[c].name == token) return int(c);
  int index = 0;
  if (internal::parse_int(token, index) && index >= 0 && std::size_t(index) < classes.size()) return index;
  return -1;
}

std::vector<int> read_text_fixed_labels(const std::filesystem::path& path, const Fixed_labels_mesh& mesh,
                                        const std::vector<Class_info>& classes)
{
  internal::Text_lines lines(path);
  std::vector<int> fixed(mesh.num_faces, -1);
  std::vector<std::uint32_t> line_of(mesh.num_faces, 0);  // where each face was fixed, for the duplicate message
  std::vector<std::string_view> tok;
  std::string_view line;
  while (lines.next(line)) {
    internal::split_whitespace(internal::strip_comment(line), tok);
    if (tok.empty()) continue;
    const std::size_t n = lines.line_number();
    long long face = 0;
    if (tok.size() != 2 || !internal::parse_long(tok[0], face))
      throw Input_error(path, n, "expected 'FACE CLASS' (a face index and a class name or index), found " +
                                   internal::quoted(internal::trim(internal::strip_comment(line))));
    if (face < 0 || std::size_t(face) >= mesh.num_faces)
      throw Input_error(path, n, "face " + std::to_string(face) + " out of range, " + mesh_name(mesh) + " has " +
                                   std::to_string(mesh.num_faces) + " faces (0.." +
                                   std::to_string(mesh.num_faces == 0 ? 0 : mesh.num_faces - 1) + ")");
    const int c = class_of(tok[1], classes);
    if (c < 0)
      throw Input_error(path, n, "unknown class " + internal::quoted(tok[1]) + ", expected a class name (" +
                                   class_list(classes) + ") or a class index 0.." +
                                   std::to_string(classes.size() - 1));
    const std::size_t f = std::size_t(face);
    if (fixed[f] >= 0 && fixed[f] != c)
      throw Input_error(path, n, "face " + std::to_string(f) + " is given class '" + classes[std::size_t(c)].name +
                                   "' here and class '" + classes[std::size_t(fixed[f])].name + "' on line " +
                                   std::to_string(line_of[f]));
    fixed[f] = c;
    line_of[f] = std::uint32_t(std::min<std::size_t>(n, UINT32_MAX));
  }
  return fixed;
}

/// The PLY's header alone (the body is read by read_labels_file).
internal::Ply_header read_ply_header(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path, std::filesystem::exists(path) ? "cannot be read" : "missing");
  std::string header, line;
  while (header.size() < (1u << 24) && std::getline(in, line)) {
    header += line;
    header += '\n';
    std::string_view t = internal::trim(line);
    if (!t.empty() && t.back() == '\r') t.remove_suffix(1);
    if (t == "end_header") break;
  }
  return internal::parse_ply_header(path, header);
}

std::vector<int> read_ply_fixed_labels(const std::filesystem::path& path, const Fixed_labels_mesh& mesh,
                                       const std::vector<Class_info>& classes)
{
  const internal::Ply_header header = read_ply_header(path);
  const int face_element = header.find("face"), vertex_element = header.find("vertex");
  if (face_element < 0) throw Input_error(path, "PLY header: no 'face' element");
  const std::size_t faces = header.elements[std::size_t(face_element)].count;
  const std::size_t vertices = vertex_element < 0 ? 0 : header.elements[std::size_t(vertex_element)].count;
  if (faces != mesh.num_faces || (mesh.num_vertices > 0 && vertex_element >= 0 && vertices != mesh.num_vertices))
    throw Input_error(path, "a fixed-labels file for another mesh: it has " + std::to_string(faces) + " faces and " +
                              std::to_string(vertices) + " vertices, " + mesh_name(mesh) + " has " +
                              std::to_string(mesh.num_faces) + " faces" +
                              (mesh.num_vertices > 0 ? " and " + std::to_string(mesh.num_vertices) + " vertices"
                                                     : std::string()));
  // sml's labeled.ply names its classes: "comment label <i> <name>".
  for (const std::string& comment : header.comments) {
    std::istringstream words(comment);
    std::string keyword, name;
    long long index = -1;
    if (!(words >> keyword >> index) || keyword != "label") continue;
    std::getline(words >> std::ws, name);
    while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
    if (index < 0 || std::size_t(index) >= classes.size() || classes[std::size_t(index)].name != name)
      throw Input_error(path, "a fixed-labels file for other classes: its header names class " +
                                std::to_string(index) + " '" + name + "', the scene's class " +
                                std::to_string(index) + " is " +
                                (index >= 0 && std::size_t(index) < classes.size()
                                   ? "'" + classes[std::size_t(index)].name + "'"
                                   : std::string("none (") + std::to_string(classes.size()) + " classes)"));
  }
  std::vector<int> fixed = read_labels_file(path, mesh.num_faces);
  for (std::size_t f = 0; f < fixed.size(); ++f)
    if (fixed[f] < -1 || fixed[f] >= int(classes.size()))
      throw Input_error(path, "face " + std::to_string(f) + ": label " + std::to_string(fixed[f]) +
                                " is not -1 (free) or a class index 0.." + std::to_string(classes.size() - 1));
  return fixed;
}

} // namespace

std::vector<int> read_fixed_labels(const std::filesystem::path& path, const Fixed_labels_mesh& mesh,
                                   const std::vector<Class_info>& classes)
{
  if (classes.empty()) throw Input_error(path, "no classes to fix faces to");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".ply" ? read_ply_fixed_labels(path, mesh, classes) : read_text_fixed_labels(path, mesh, classes);
}

std::size_t count_fixed_faces(const std::vector<int>& fixed)
{
  return std::size_t(std::count_if(fixed.begin(), fixed.end(), [](int l) { return l >= 0; }));
}

} // namespace sml
