// SPDX-License-Identifier: GPL-3.0-or-later
// read_mesh: a polygon soup from CGAL's PLY/OFF/OBJ readers, fan-triangulated
// in place, then a Surface_mesh whose face i is the i-th triangle of the file.
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include <sml/io/internal/triangle_soup_check.h>

#include "io/input_mesh_order.h"
#include "io/mesh_soup.h"
#include "io/off_text_reader.h"
#include <sml/io/internal/ply_reader.h>
#include "io/text_parsing.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sml {

namespace internal {

namespace {

// See read_triangle_soup: beyond this a coordinate is a corrupted file.
constexpr double max_coordinate_magnitude = 1e12;

namespace PMP = CGAL::Polygon_mesh_processing;

std::string lower_extension(const std::filesystem::path& path)
{
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// What orient_polygon_soup does, counted in file numbers.
struct Repair_state
{
  Mesh_read_report* report = nullptr;
  std::vector<std::size_t> file_vertex;   // soup point -> the file vertex it is or copies
  std::vector<std::uint8_t> reversed;     // per triangle: the repair reversed it
  std::set<std::pair<std::size_t, std::size_t>> non_manifold_edges;
};

// Held by pointer because CGAL copies the visitor.
struct Repair_visitor : PMP::Default_orientation_visitor
{
  Repair_state* state;
  explicit Repair_visitor(Repair_state* s) : state(s) {}
  // Called once for each face side of an edge of more than two faces.
  void non_manifold_edge(std::size_t a, std::size_t b, std::size_t)
  {
    const std::size_t fa = state->file_vertex[a], fb = state->file_vertex[b];
    if (state->non_manifold_edges.emplace(std::min(a, b), std::max(a, b)).second) {
      Mesh_read_report& r = *state->report;
      if (r.non_manifold_edges++ == 0) r.first_non_manifold_edge = {{std::min(fa, fb), std::max(fa, fb)}};
    }
  }
  void non_manifold_vertex(std::size_t v, std::size_t)
  {
    Mesh_read_report& r = *state->report;
    if (r.non_manifold_vertices++ == 0) r.first_non_manifold_vertex = state->file_vertex[v];
  }
  void duplicated_vertex(std::size_t original, std::size_t added)
  {
    ++state->report->duplicated_vertices;
    if (state->file_vertex.size() <= added) state->file_vertex.resize(added + 1);
    state->file_vertex[added] = state->file_vertex[original];
  }
  void polygon_orientation_reversed(std::size_t f)
  {
    Mesh_read_report& r = *state->report;
    ++r.reversed_faces;
    state->reversed[f] ^= 1;
    r.first_reversed_face = std::min(r.first_reversed_face, f);
  }
};

std::string counted(std::size_t n, const char* one, const char* many)
{
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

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
  std::size_t current_line = 0;
  std::vector<std::string> current_properties;
  // CGAL's reader makes one point per vertex item even when the element has no
  // coordinates: a property-less "element vertex +99999999" made 100 million
  // points from a 100-byte file (fourth fuzz_mesh finding, out of memory).
  auto end_of_element = [&] {
    if (current != "vertex" && current != "vertices") return; // the names CGAL reads points from
    for (const char* axis : {"x", "y", "z"})
      if (std::find(current_properties.begin(), current_properties.end(), axis) == current_properties.end())
        throw Input_error(path, current_line, "element " + current + ": no property " + axis +
                                                ", expected the coordinates x, y and z");
  };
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
    if (keyword == "end_header") {
      end_of_element();
      return;
    }
    if (keyword == "element") {
      end_of_element();
      element = true;
      current.clear();
      current_properties.clear();
      current_line = number;
      words >> current;
      // The count is read as CGAL reads it (operator>> into size_t), which
      // takes "+12" or "-1" (wrapped to 2^64 - 1): only plain digits pass here.
      // Every element takes at least one byte of the body: a larger count is
      // a corrupted header, which CGAL would allocate for (12 GB: fuzz_mesh).
      std::string count;
      words >> count;
      if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos)
        throw Input_error(path, number, "element " + current + ": count " + internal::quoted(count.substr(0, 24)) +
                                          ", expected a non-negative decimal integer");
      std::error_code ec;
      const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
      if (!ec && (count.size() > 18 || std::stoull(count) > bytes))
        throw Input_error(path, number, "element " + current + ": count " + count.substr(0, 24) +
                                          " is more than a file of " + std::to_string(bytes) + " bytes can hold");
    } else if (keyword == "property") {
      if (!element) throw Input_error(path, number, "'property' before any 'element' line");
      // CGAL 5.5 dereferences a failed cast when a property has an unknown type
      // or x, y, z are integers (second crash found by fuzz_mesh): require the
      // PLY types, and floating-point vertex coordinates.
      std::vector<std::string> tok;
      for (std::string w; words >> w;) tok.push_back(w);
      const bool ok = (tok.size() == 2 && is_ply_scalar_type(tok[0])) ||
                      (tok.size() == 4 && tok[0] == "list" && is_ply_scalar_type(tok[1]) && is_ply_scalar_type(tok[2]));
      if (!ok)
        throw Input_error(path, number, "expected 'property <type> <name>' or 'property list <type> <type> <name>' "
                                        "with PLY types (char .. double, int8 .. float64)");
      current_properties.push_back(tok.back());
      if ((current == "vertex" || current == "vertices") && tok.size() == 2 && (tok[1] == "x" || tok[1] == "y" || tok[1] == "z") &&
          tok[0] != "float" && tok[0] != "double" && tok[0] != "float32" && tok[0] != "float64")
        throw Input_error(path, number, "field " + tok[1] + ": type " + tok[0] + ", expected float or double");
    } else if (keyword != "format" && keyword != "comment" && keyword != "obj_info" && !keyword.empty())
      throw Input_error(path, number, "unknown PLY header keyword " + internal::quoted(keyword) +
                                        ", expected format, comment, element, property or end_header");
  }
  if (number == 0) throw Input_error(path, "empty file, expected a PLY mesh");
  throw Input_error(path, number, "the PLY header has no 'end_header' line");
}

/// An OBJ face index out of range, as the file wrote it: CGAL has already
/// turned "f 1 2 3" into 0-based indices (and a 0, which OBJ does not have,
/// into a relative one), so its index would name the wrong number. Only on
/// this error path is the file read again, to find face `face`'s line.
[[noreturn]] void obj_index_error(const std::filesystem::path& path, std::size_t face, std::size_t num_points)
{
  std::ifstream in(path);
  std::string line;
  std::size_t line_number = 0, faces = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream tokens(line);
    std::string keyword;
    if (!(tokens >> keyword) || keyword != "f") continue;
    if (faces++ != face) continue;
    for (std::string item; tokens >> item;) {
      const long long index = std::atoll(item.c_str());  // "12/5/7": the vertex index is the first number
      if (index == 0)
        throw Input_error(path, line_number, "face " + std::to_string(face) + ": vertex index 0; OBJ indices start "
                                             "at 1 (negative ones count back from the last vertex): is the file 0-based?");
      const long long n = static_cast<long long>(num_points);
      if (index > n || index < -n)
        throw Input_error(path, line_number, "face " + std::to_string(face) + ": vertex index " + item.substr(0, item.find('/')) +
                                             " out of range, the mesh has " + std::to_string(num_points) +
                                             " vertices (OBJ indices are 1.." + std::to_string(num_points) + ")");
    }
    break;
  }
  throw Input_error(path, "face " + std::to_string(face) + ": a vertex index is out of range, the mesh has " +
                            std::to_string(num_points) + " vertices");
}

/// The first `n` points that have exactly the coordinates of an earlier one.
std::size_t count_coincident_points(const std::vector<Point_3>& points, std::size_t n)
{
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = std::uint32_t(i);
  tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Point_3 &p = points[a], &q = points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    return p.z() < q.z();
  });
  std::size_t coincident = 0;
  for (std::size_t i = 1; i < n; ++i) coincident += points[order[i]] == points[order[i - 1]] ? 1 : 0;
  return coincident;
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
  Polygon_list polygons;
  soup.points.clear();
  // Text OFF and PLY are read here (off_text_reader.h and
  // ply_reader.h say why), OBJ by CGAL.
  bool read = false;
  std::vector<std::vector<std::size_t>> polygon_vectors;  // as the other readers give them
  if (ext == ".off") {
    read_text_off(path, soup.points, polygon_vectors);
    read = true;
  } else if (ext == ".ply" && read_ply(path, soup.points, polygons)) {
    read = true;
  } else {
    try {
      read = CGAL::IO::read_polygon_soup(path.string(), soup.points, polygon_vectors, CGAL::parameters::verbose(false));
    } catch (const std::length_error&) {
      // CGAL resizes to the header's element counts: an absurd count (third fuzz_mesh finding) is bad input.
      throw Input_error(path, "an element count in the header is too large (corrupted header)");
    }
  }
  if (!read)
    throw Input_error(path, "cannot be read as a " + ext.substr(1) +
                              " polygon mesh (CGAL's reader failed: malformed or truncated file, "
                              "or a coordinate that is not a finite number)");
  polygons.append(polygon_vectors);
  std::vector<std::vector<std::size_t>>().swap(polygon_vectors);
  if (soup.points.empty() || polygons.empty()) throw Input_error(path, "the mesh has no vertices or no faces");

  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const Point_3& p = soup.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Input_error(path, "vertex " + std::to_string(i) + ": coordinate is not a finite number");
    // No scene reaches 1e12 units (7 astronomical units in metres, where a double
    // still resolves 0.1 mm); a coordinate beyond it is a corrupted file, and its
    // square or the scene's extent would overflow downstream.
    const double largest = std::max({std::abs(p.x()), std::abs(p.y()), std::abs(p.z())});
    if (largest > max_coordinate_magnitude) {
      char value[32];
      std::snprintf(value, sizeof value, "%.6g", largest);
      throw Input_error(path, "vertex " + std::to_string(i) + ": coordinate " + value +
                                " is out of range, expected |x|, |y|, |z| <= 1e12");
    }
  }

  std::size_t num_triangles = 0;
  for (std::size_t f = 0; f < polygons.size(); ++f)
    num_triangles += polygons.size_of(f) >= 3 ? polygons.size_of(f) - 2 : 0;
  soup.triangles.clear();
  soup.added_from.clear();
  soup.triangles.reserve(num_triangles);
  const std::size_t num_points = soup.points.size();
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const std::size_t* const polygon = polygons[f];
    const std::size_t n = polygons.size_of(f);
    if (n < 3)
      throw Input_error(path, "face " + std::to_string(f) + ": " + std::to_string(n) + " vertices, expected at least 3");
    for (std::size_t i = 0; i < n; ++i)
      if (const std::size_t v = polygon[i]; v >= num_points) {
        if (ext == ".obj") obj_index_error(path, f, num_points);  // names the file's own index and line
        throw Input_error(path, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                  " out of range, the mesh has " + std::to_string(num_points) + " vertices");
      }
    // Fan triangulation in place: polygon (v0 .. vn-1) -> (v0, vk, vk+1).
    for (std::size_t k = 1; k + 1 < n; ++k) {
      std::array<std::size_t, 3> t{{polygon[0], polygon[k], polygon[k + 1]}};
      // A repeated index (a, a, b) cannot be a Surface_mesh face, and dropping
      // it would shift every later face: it gets a copy of the repeated vertex,
      // (a, a', b), a zero-area face that keeps its place and its edge (b, a)
      // to the neighbour, from which it takes its label through the smoothness.
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        if (report.repeated_index_faces++ == 0) report.first_repeated_index_face = soup.triangles.size();
        for (int j = 1; j < 3; ++j)
          if (t[j] == t[0] || (j == 2 && t[2] == t[1])) {
            const Point_3 copy = soup.points[t[j]];
            soup.points.push_back(copy);
            soup.added_from.push_back(t[j]);
            t[j] = soup.points.size() - 1;
          }
      } else if (CGAL::collinear(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]])) {
        ++report.zero_area_faces;  // kept as it is: a valid face of a Surface_mesh
      }
      soup.triangles.push_back(t);
    }
  }
  report.num_points = num_points;
  report.copied_vertices = soup.points.size() - num_points;
  report.coincident_vertices = count_coincident_points(soup.points, num_points);
  report.num_polygons = polygons.size();
  report.num_triangles = soup.triangles.size();
}

Mesh triangle_soup_to_mesh(const std::filesystem::path& path, Triangle_soup& soup, Mesh_read_report& report,
                           bool strict)
{
  Mesh mesh;
  const std::size_t num_soup_points = soup.points.size();
  const std::size_t num_file_points = num_soup_points - std::min(soup.added_from.size(), num_soup_points);
  Repair_state state;
  state.report = &report;
  // The same test as PMP::is_polygon_soup_a_polygon_mesh, 30x faster (see triangle_soup_check.cpp).
  const bool repair = !is_triangle_soup_a_polygon_mesh(soup.triangles, soup.points.size());
  if (repair || num_soup_points > num_file_points) {
    state.file_vertex.resize(num_soup_points);
    for (std::size_t i = 0; i < num_soup_points; ++i)
      state.file_vertex[i] = i < num_file_points ? i : soup.added_from[i - num_file_points];
  }
  if (repair) {
    // orient_polygon_soup reverses polygons and duplicates points in place; it
    // neither removes nor reorders polygons, so face i stays triangle i.
    report.repaired = true;
    state.reversed.assign(soup.triangles.size(), 0);
    PMP::orient_polygon_soup(soup.points, soup.triangles, CGAL::parameters::visitor(Repair_visitor(&state)));
  }
  if (strict && report.needs_repair())
    throw Input_error(path, "not a valid polygon mesh as read, and strict reading refuses to repair it (the "
                            "repair would be: " + describe_mesh_repairs(report) + ")");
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
  // The input stays the input: the writers write the file's vertices and
  // faces through these maps (input_mesh_order.h).
  if (mesh.number_of_vertices() > num_file_points && state.file_vertex.size() == mesh.number_of_vertices()) {
    auto source = mesh.add_property_map<vertex_descriptor, std::uint32_t>(
                          input_vertex_map_name, std::numeric_limits<std::uint32_t>::max()).first;
    for (vertex_descriptor v : mesh.vertices()) source[v] = std::uint32_t(state.file_vertex[v.idx()]);
  }
  if (report.reversed_faces > 0) {
    auto reversed = mesh.add_property_map<face_descriptor, std::uint8_t>(input_reversed_map_name, 0).first;
    for (face_descriptor f : mesh.faces()) reversed[f] = state.reversed[f.idx()];
  }
  return mesh;
}

} // namespace internal

Mesh read_mesh(const std::filesystem::path& path, Mesh_read_report* report, bool strict)
{
  Mesh_read_report local;
  Mesh_read_report& r = report ? *report : local;
  r = Mesh_read_report();
  internal::Triangle_soup soup;
  internal::read_triangle_soup(path, soup, r);
  return internal::triangle_soup_to_mesh(path, soup, r, strict);
}

std::string describe_mesh_repairs(const Mesh_read_report& r)
{
  std::vector<std::string> parts;
  const std::size_t none = Mesh_read_report::none;
  if (r.non_manifold_edges > 0)
    parts.push_back(internal::counted(r.non_manifold_edges, "non-manifold edge", "non-manifold edges") +
                    " (of more than two faces) split (first: vertices " +
                    std::to_string(r.first_non_manifold_edge[0]) + "-" + std::to_string(r.first_non_manifold_edge[1]) +
                    ")");
  if (r.non_manifold_vertices > 0)
    parts.push_back(internal::counted(r.non_manifold_vertices, "non-manifold vertex", "non-manifold vertices") +
                    " split (first: vertex " + std::to_string(r.first_non_manifold_vertex) + ")");
  if (r.duplicated_vertices > 0)
    parts.push_back(internal::counted(r.duplicated_vertices, "vertex", "vertices") + " duplicated by the split");
  if (r.reversed_faces > 0)
    parts.push_back(internal::counted(r.reversed_faces, "face", "faces") + " reversed for a consistent orientation" +
                    (r.first_reversed_face != none ? " (first: face " + std::to_string(r.first_reversed_face) + ")"
                                                   : std::string()));
  if (r.repaired && r.non_manifold_edges == 0 && r.non_manifold_vertices == 0 && r.duplicated_vertices == 0 &&
      r.reversed_faces == 0)
    parts.push_back("orient_polygon_soup run (not a polygon mesh as read) without a change");
  if (r.repeated_index_faces > 0)
    parts.push_back(internal::counted(r.repeated_index_faces, "face", "faces") + " with a repeated vertex index (first: face " +
                    std::to_string(r.first_repeated_index_face) + ") kept on " +
                    internal::counted(r.copied_vertices, "copied vertex", "copied vertices"));
  if (r.zero_area_faces > 0)
    parts.push_back(internal::counted(r.zero_area_faces, "zero-area face", "zero-area faces") +
                    " (three distinct collinear vertices) kept");
  if (r.coincident_vertices > 0)
    parts.push_back(internal::counted(r.coincident_vertices, "vertex", "vertices") +
                    " at the coordinates of an earlier vertex kept (not merged)");
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

Mesh read_mesh(const std::filesystem::path& path) { return read_mesh(path, nullptr, false); }

} // namespace sml
