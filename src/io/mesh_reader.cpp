// SPDX-License-Identifier: GPL-3.0-or-later
// read_mesh: a polygon soup from CGAL's PLY/OFF/OBJ readers, fan-triangulated
// in place, then a Surface_mesh whose face i is the i-th triangle of the file.
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include <sml/io/internal/triangle_soup_check.h>

#include "io/mesh_soup.h"
#include "io/text_parsing.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sml {

namespace internal {

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

std::string lower_extension(const std::filesystem::path& path)
{
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Counts what orient_polygon_soup does; held by pointer because CGAL copies the visitor.
struct Repair_visitor : PMP::Default_orientation_visitor
{
  Mesh_read_report* report;
  explicit Repair_visitor(Mesh_read_report* r) : report(r) {}
  void duplicated_vertex(std::size_t, std::size_t) { ++report->duplicated_vertices; }
  void polygon_orientation_reversed(std::size_t) { ++report->reversed_faces; }
};

// CGAL 5.5's PLY reader indexes the last element for every "property" line
// (m_elements.back() on an empty vector when no "element" line came first:
// a crash found by test/fuzz/fuzz_mesh). The header is checked here first,
// which also gives line numbers in the messages.
void check_ply_header(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t number = 0;
  bool element = false;
  std::string current; // the element being declared
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (number == 1) {
      if (keyword != "ply") throw Input_error(path, 1, "expected 'ply', the PLY magic line");
      continue;
    }
    if (keyword == "end_header") return;
    if (keyword == "element") {
      element = true;
      words >> current;
      // Every element takes at least one byte of the body: a larger count is
      // a corrupted header, which CGAL would allocate for (12 GB: fuzz_mesh).
      std::string count;
      words >> count;
      std::error_code ec;
      const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
      if (!count.empty() && count.find_first_not_of("0123456789") == std::string::npos && !ec &&
          (count.size() > 18 || std::stoull(count) > bytes))
        throw Input_error(path, number, "element " + current + ": count " + count.substr(0, 24) +
                                          " is more than a file of " + std::to_string(bytes) + " bytes can hold");
    } else if (keyword == "property") {
      if (!element) throw Input_error(path, number, "'property' before any 'element' line");
      // CGAL 5.5 dereferences a failed cast when a property has an unknown type
      // or x, y, z are integers (second crash found by fuzz_mesh): require the
      // PLY types, and floating-point vertex coordinates.
      std::vector<std::string> tok;
      for (std::string w; words >> w;) tok.push_back(w);
      auto scalar = [](const std::string& t) {
        static const char* types[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
        for (const char* k : types)
          if (t == k) return true;
        return false;
      };
      const bool ok = (tok.size() == 2 && scalar(tok[0])) ||
                      (tok.size() == 4 && tok[0] == "list" && scalar(tok[1]) && scalar(tok[2]));
      if (!ok)
        throw Input_error(path, number, "expected 'property <type> <name>' or 'property list <type> <type> <name>' "
                                        "with PLY types (char .. double, int8 .. float64)");
      if (current == "vertex" && tok.size() == 2 && (tok[1] == "x" || tok[1] == "y" || tok[1] == "z") &&
          tok[0] != "float" && tok[0] != "double" && tok[0] != "float32" && tok[0] != "float64")
        throw Input_error(path, number, "field " + tok[1] + ": type " + tok[0] + ", expected float or double");
    } else if (keyword != "format" && keyword != "comment" && keyword != "obj_info" && !keyword.empty())
      throw Input_error(path, number, "unknown PLY header keyword " + internal::quoted(keyword) +
                                        ", expected format, comment, element, property or end_header");
  }
  if (number == 0) throw Input_error(path, "empty file, expected a PLY mesh");
  throw Input_error(path, number, "the PLY header has no 'end_header' line");
}

// CGAL 5.5's OFF reader takes a face's vertex count as a double, casts it to
// size_t (undefined for 1e116) and resizes the polygon to it before reading the
// indices: a corrupted count asked for gigabytes (found by test/fuzz/fuzz_mesh).
// So a text OFF is checked first, a little more strictly than CGAL reads it:
// the header is a Geomview keyword [ST][C][N]OFF and three whole counts (CGAL
// also took "OFF$0"); there are at least as many data lines as faces; and the
// last nf data lines, the faces, one per line, are each a whole number N, then
// at least N more numbers. Binary OFF and the 4OFF / nOFF variants are left to
// CGAL unchecked.
void check_off_faces(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string line;
  // Data lines: what is left of a line before '#', when it holds a token.
  auto data_of = [](std::string& l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    const std::size_t hash = l.find('#');
    if (hash != std::string::npos) l.resize(hash);
    return l.find_first_not_of(" \t") != std::string::npos;
  };
  std::size_t number = 0;
  std::vector<std::string> header;   // the keyword and the three counts
  std::vector<std::size_t> header_line;
  while (header.size() < 4 && std::getline(in, line)) {
    ++number;
    if (!data_of(line)) continue;
    std::istringstream words(line);
    for (std::string w; header.size() < 4 && words >> w;) {
      header.push_back(w);
      header_line.push_back(number);
      if (header.size() == 2 && w == "BINARY") return;
    }
  }
  const std::string keyword = header.empty() ? std::string() : header[0];
  std::string k = keyword;
  for (const char* prefix : {"ST", "C", "N", "4", "n"})
    if (k.rfind(prefix, 0) == 0) {
      if (std::string(prefix) == "4" || std::string(prefix) == "n") return; // not the 3D variants
      k.erase(0, std::char_traits<char>::length(prefix));
    }
  if (k != "OFF")
    throw Input_error(path, header.empty() ? number : header_line[0],
                      "expected an OFF header keyword ([ST][C][N]OFF), found " +
                                      internal::quoted(keyword.substr(0, 24)));
  if (header.size() < 4)
    throw Input_error(path, number, "expected the vertex, face and edge counts after " + keyword);
  std::size_t counts[3];
  for (int i = 0; i < 3; ++i) {
    const std::string& w = header[std::size_t(i) + 1];
    // Beyond 10^18 is no count a file can hold (std::stoull would also throw out_of_range: fuzz_mesh).
    if (w.empty() || w.size() > 18 || w.find_first_not_of("0123456789") != std::string::npos)
      throw Input_error(path, header_line[std::size_t(i) + 1],
                        std::string("field ") + (i == 0 ? "vertex" : i == 1 ? "face" : "edge") +
                          " count: expected a whole number, found " + internal::quoted(w.substr(0, 24)));
    counts[i] = std::stoull(w);
  }
  const std::size_t num_faces = counts[1];
  // A vertex is at least three numbers with their separators: 6 bytes. More is
  // a corrupted header, which CGAL would allocate for (12 GB: fuzz_mesh).
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && counts[0] > bytes / 6)
    throw Input_error(path, header_line[1], "field vertex count: " + std::to_string(counts[0]) +
                                              " vertices are more than a file of " + std::to_string(bytes) +
                                              " bytes can hold");
  // First pass: the data lines after the header; the last num_faces are faces.
  std::size_t data_lines = 0;
  while (std::getline(in, line))
    if (data_of(line)) ++data_lines;
  if (data_lines < num_faces)
    throw Input_error(path, "the header declares " + std::to_string(num_faces) + " faces but only " +
                              std::to_string(data_lines) + " data lines follow it (truncated file?)");
  const std::size_t first_face = data_lines - num_faces;
  in.clear();
  in.seekg(0);
  for (std::size_t n = 0; n < number; ++n) std::getline(in, line);
  std::size_t data = 0, line_number = number;
  while (std::getline(in, line)) {
    ++line_number;
    if (!data_of(line) || data++ < first_face) continue;
    // Numbers as CGAL reads them (doubles, then cast): the count, then N
    // indices, each a whole number in [0, nv) (the cast of 1e44 or -1 is
    // undefined: fuzz_mesh); what follows (a colour) is only counted.
    const std::string face = "face " + std::to_string(data - 1 - first_face);
    auto bad = [&](const std::string& what) {
      throw Input_error(path, line_number, face + ": " + what + ", in " +
                                             internal::quoted(line.substr(line.find_first_not_of(" \t"), 40)));
    };
    const char* q = line.c_str();
    char* end = nullptr;
    const double n = std::strtod(q, &end);
    if (end == q || !(n >= 0.0 && n == std::floor(n) && n <= 1e9))
      bad("expected a vertex count N followed by N vertex indices");
    q = end;
    for (std::size_t i = 0; i < std::size_t(n); ++i) {
      const double v = std::strtod(q, &end);
      if (end == q) bad("expected " + std::to_string(std::size_t(n)) + " vertex indices after the count");
      if (!(v >= 0.0 && v == std::floor(v) && v < double(counts[0]))) {
        const std::string token(static_cast<const char*>(q), static_cast<const char*>(end));
        bad("vertex index " + internal::quoted(token.substr(token.find_first_not_of(" \t"), 24)) +
            " is not a whole number in [0, " + std::to_string(counts[0]) + ")");
      }
      q = end;
    }
  }
}

} // namespace

void read_triangle_soup(const std::filesystem::path& path, Triangle_soup& soup, Mesh_read_report& report)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing");
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".off" && ext != ".obj")
    throw Input_error(path, "unknown mesh format " + ext + ", expected .ply, .off or .obj");

  if (ext == ".ply") check_ply_header(path);
  if (ext == ".off") check_off_faces(path);
  std::vector<std::vector<std::size_t>> polygons;
  soup.points.clear();
  bool read = false;
  try {
    read = CGAL::IO::read_polygon_soup(path.string(), soup.points, polygons, CGAL::parameters::verbose(false));
  } catch (const std::length_error&) {
    // CGAL resizes to the header's element counts: an absurd count (third fuzz_mesh finding) is bad input.
    throw Input_error(path, "an element count in the header is too large (corrupted header)");
  }
  if (!read)
    throw Input_error(path, "cannot be read as a " + ext.substr(1) +
                              " polygon mesh (CGAL's reader failed: malformed or truncated file, "
                              "or a coordinate that is not a finite number)");
  if (soup.points.empty() || polygons.empty()) throw Input_error(path, "the mesh has no vertices or no faces");

  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const Point_3& p = soup.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Input_error(path, "vertex " + std::to_string(i) + ": coordinate is not a finite number");
  }

  std::size_t num_triangles = 0;
  for (const auto& polygon : polygons) num_triangles += polygon.size() >= 3 ? polygon.size() - 2 : 0;
  soup.triangles.clear();
  soup.triangles.reserve(num_triangles);
  const std::size_t num_points = soup.points.size();
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& polygon = polygons[f];
    if (polygon.size() < 3)
      throw Input_error(path, "face " + std::to_string(f) + ": " + std::to_string(polygon.size()) +
                                " vertices, expected at least 3");
    for (std::size_t v : polygon)
      if (v >= num_points)
        throw Input_error(path, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                  " out of range, the mesh has " + std::to_string(num_points) + " vertices");
    // Fan triangulation in place: polygon (v0 .. vn-1) -> (v0, vk, vk+1).
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      std::array<std::size_t, 3> t{{polygon[0], polygon[k], polygon[k + 1]}};
      // A repeated index (a, a, b) cannot be a Surface_mesh face, and dropping
      // it would shift every later face: it gets a copy of the repeated vertex,
      // (a, a', b), a zero-area face that keeps its place and its edge (b, a)
      // to the neighbour, from which it takes its label through the smoothness.
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        ++report.repeated_index_faces;
        for (int j = 1; j < 3; ++j)
          if (t[j] == t[0] || (j == 2 && t[2] == t[1])) {
            const Point_3 copy = soup.points[t[j]];
            soup.points.push_back(copy);
            t[j] = soup.points.size() - 1;
          }
      }
      soup.triangles.push_back(t);
    }
  }
  report.num_points = num_points;
  report.copied_vertices = soup.points.size() - num_points;
  report.num_polygons = polygons.size();
  report.num_triangles = soup.triangles.size();
}

Mesh triangle_soup_to_mesh(const std::filesystem::path& path, Triangle_soup& soup, Mesh_read_report& report)
{
  Mesh mesh;
  // The same test as PMP::is_polygon_soup_a_polygon_mesh, 30x faster (see triangle_soup_check.cpp).
  if (!is_triangle_soup_a_polygon_mesh(soup.triangles, soup.points.size())) {
    // orient_polygon_soup reverses polygons and duplicates points in place; it
    // neither removes nor reorders polygons, so face i stays triangle i.
    report.repaired = true;
    PMP::orient_polygon_soup(soup.points, soup.triangles, CGAL::parameters::visitor(Repair_visitor(&report)));
  }
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.triangles, mesh);
  if (mesh.number_of_faces() != soup.triangles.size())
    throw Input_error(path, "could not build a mesh of " + std::to_string(soup.triangles.size()) +
                              " triangles (" + std::to_string(mesh.number_of_faces()) +
                              " faces added) even after orient_polygon_soup");
  // add_face leaves halfedge(f) on an arbitrary edge of the face; point it at
  // the edge that ends in the triangle's first vertex, so that
  // vertices_around_face(halfedge(f)) lists (v0, v1, v2) as in the file.
  // (Vertex i of the mesh is point i of the soup: the converter adds them in order.)
  for (face_descriptor f : mesh.faces()) {
    const vertex_descriptor first(static_cast<Mesh::size_type>(soup.triangles[f.idx()][0]));
    halfedge_descriptor h = mesh.halfedge(f);
    for (int k = 0; k < 3 && mesh.target(h) != first; ++k) h = mesh.next(h);
    mesh.set_halfedge(f, h);
  }
  return mesh;
}

} // namespace internal

Mesh read_mesh(const std::filesystem::path& path, Mesh_read_report* report)
{
  Mesh_read_report local;
  Mesh_read_report& r = report ? *report : local;
  r = Mesh_read_report();
  internal::Triangle_soup soup;
  internal::read_triangle_soup(path, soup, r);
  return internal::triangle_soup_to_mesh(path, soup, r);
}

Mesh read_mesh(const std::filesystem::path& path) { return read_mesh(path, nullptr); }

} // namespace sml
