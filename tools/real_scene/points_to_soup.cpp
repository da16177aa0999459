// SPDX-License-Identifier: GPL-3.0-or-later
// points_to_soup: a triangle soup from the 3D points of a COLMAP text model by CGAL's
// scale-space surface reconstruction, written as it comes out (non-manifold edges and all).
//
//   points_to_soup [options] POINTS3D.txt OUT.ply
//
// points_to_mesh (same folder) makes sml's real scenes and cuts its output into a consistently
// oriented manifold; this tool does the opposite on purpose: it keeps what a reconstruction
// produces when nothing cleans it, so that tests can label a real mesh with non-manifold edges
// (issue 17: labeled.ply must keep the input's vertices and faces). Steps:
//   1. read the points, keep those with a track of at least --min-track images and a mean
//      reprojection error of at most --max-error pixels, in the file's order;
//   2. CGAL::Scale_space_surface_reconstruction_3: --iterations passes of its weighted-PCA
//      smoother (--neighbors neighbours on average, --samples points to estimate the radius;
//      its random generator is seeded with 0, so the output is reproducible), then its
//      alpha-shape mesher with the squared radius the smoother estimated times --radius-scale²,
//      shells not separated and manifoldness not forced (CGAL's defaults);
//   3. OUT.ply: binary little-endian PLY, double x y z, triangles only, the points at their
//      input positions (the facets are found at the smoothed scale and put back on the input
//      points, as the method intends), vertices in the order of step 1, unreferenced points
//      dropped (order kept), faces in CGAL's order with its orientation; written to OUT.ply.tmp
//      and renamed.
// Statistics are printed on stdout, one "key: value" per line: the edges of more than two
// faces, the faces that have a repeated vertex, and whether the soup is a polygon mesh.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Scale_space_reconstruction_3/Alpha_shape_mesher.h>
#include <CGAL/Scale_space_reconstruction_3/Weighted_PCA_smoother.h>
#include <CGAL/Scale_space_surface_reconstruction_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Reconstruction = CGAL::Scale_space_surface_reconstruction_3<Kernel>;
using Smoother = CGAL::Scale_space_reconstruction_3::Weighted_PCA_smoother<Kernel>;
using Mesher = CGAL::Scale_space_reconstruction_3::Alpha_shape_mesher<Kernel>;
using Triangle = std::array<std::size_t, 3>;

struct Options
{
  int min_track = 3;
  double max_error = 2.0;
  unsigned iterations = 2;
  unsigned neighbors = 12;
  unsigned samples = 300;
  double radius_scale = 1.0;
  std::string points_path, out_path;
};

[[noreturn]] void usage(const std::string& error)
{
  std::cerr << "points_to_soup: " << error << "\n"
            << "usage: points_to_soup [options] POINTS3D.txt OUT.ply\n"
               "  --min-track N        keep points seen by at least N images (default 3)\n"
               "  --max-error PX       keep points of mean reprojection error <= PX (default 2)\n"
               "  --iterations N       scale-space smoothing passes (default 2)\n"
               "  --neighbors N        mean neighbours of the smoother's radius estimate (default 12)\n"
               "  --samples N          points sampled for that estimate (default 300)\n"
               "  --radius-scale F     alpha-shape radius = F x the smoother's radius (default 1)\n";
  std::exit(2);
}

Options parse(int argc, char** argv)
{
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + ": missing value");
      return argv[++i];
    };
    try {
      if (a == "--min-track") o.min_track = std::stoi(value());
      else if (a == "--max-error") o.max_error = std::stod(value());
      else if (a == "--iterations") o.iterations = unsigned(std::stoul(value()));
      else if (a == "--neighbors") o.neighbors = unsigned(std::stoul(value()));
      else if (a == "--samples") o.samples = unsigned(std::stoul(value()));
      else if (a == "--radius-scale") o.radius_scale = std::stod(value());
      else if (!a.empty() && a[0] == '-') usage("unknown option " + a);
      else positional.push_back(a);
    } catch (const std::logic_error&) {
      usage(a + ": expected a number");
    }
  }
  if (positional.size() != 2) usage("expected POINTS3D.txt and OUT.ply");
  if (!(o.radius_scale > 0)) usage("--radius-scale: expected a positive number");
  o.points_path = positional[0];
  o.out_path = positional[1];
  return o;
}

void stat(const std::string& key, double value) { std::cout << key << ": " << value << std::endl; }

std::vector<Point> read_points(const Options& o, std::size_t& total)
{
  std::ifstream in(o.points_path);
  if (!in) throw std::runtime_error(o.points_path + ": cannot open");
  std::vector<Point> points;
  std::string line;
  std::size_t line_number = 0;
  total = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    long id;
    double x, y, z, error;
    int r, g, b;
    if (!(s >> id >> x >> y >> z >> r >> g >> b >> error))
      throw std::runtime_error(o.points_path + ":" + std::to_string(line_number) +
                               ": expected POINT3D_ID X Y Z R G B ERROR TRACK[]");
    ++total;
    int track = 0;
    long image_id, point2d;
    while (s >> image_id >> point2d) ++track;
    if (track >= o.min_track && error <= o.max_error) points.emplace_back(x, y, z);
  }
  return points;
}

void write_ply(const std::string& path, const std::vector<Point>& vertices, const std::vector<Triangle>& faces,
               const std::string& comment)
{
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp + ": cannot write");
    out << "ply\nformat binary_little_endian 1.0\ncomment " << comment << "\nelement vertex " << vertices.size()
        << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << faces.size()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    static_assert(sizeof(double) == 8 && sizeof(std::int32_t) == 4, "");
    for (const Point& p : vertices) {
      const double xyz[3] = {p.x(), p.y(), p.z()};
      out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
    for (const Triangle& t : faces) {
      const unsigned char n = 3;
      const std::int32_t v[3] = {std::int32_t(t[0]), std::int32_t(t[1]), std::int32_t(t[2])};
      out.write(reinterpret_cast<const char*>(&n), 1);
      out.write(reinterpret_cast<const char*>(v), sizeof v);
    }
    if (!out) throw std::runtime_error(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename " + tmp);
}

int run(const Options& o)
{
  std::size_t total = 0;
  const std::vector<Point> input = read_points(o, total);
  stat("points_in_model", double(total));
  stat("points_after_track_and_error_filter", double(input.size()));
  if (input.size() < 100) throw std::runtime_error("fewer than 100 points to reconstruct from");

  Reconstruction reconstruction(input.begin(), input.end());
  Smoother smoother(o.neighbors, o.samples);
  reconstruction.increase_scale(o.iterations, smoother);
  const double squared_radius = smoother.squared_radius() * o.radius_scale * o.radius_scale;
  stat("smoother_radius", std::sqrt(smoother.squared_radius()));
  stat("mesher_radius", std::sqrt(squared_radius));
  reconstruction.reconstruct_surface(Mesher(squared_radius));
  stat("facets", double(reconstruction.number_of_facets()));

  // The facets index the points in input order; drop the points no facet uses, keep the order.
  std::vector<Triangle> faces(reconstruction.facets_begin(), reconstruction.facets_end());
  std::vector<std::size_t> index(input.size(), std::size_t(-1));
  for (const Triangle& t : faces)
    for (std::size_t v : t) index[v] = 0;
  std::vector<Point> vertices;
  for (std::size_t i = 0; i < input.size(); ++i)
    if (index[i] == 0) index[i] = vertices.size(), vertices.push_back(input[i]);
  for (Triangle& t : faces)
    for (std::size_t& v : t) v = index[v];
  if (faces.empty()) throw std::runtime_error("no facet reconstructed");

  // What a mesh reader will have to repair.
  std::map<std::pair<std::size_t, std::size_t>, int> edge_faces;
  std::size_t repeated = 0;
  for (const Triangle& t : faces) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++repeated;
    for (int k = 0; k < 3; ++k) {
      const std::size_t a = t[k], b = t[(k + 1) % 3];
      ++edge_faces[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::size_t non_manifold = 0, boundary = 0;
  for (const auto& e : edge_faces) non_manifold += e.second > 2, boundary += e.second == 1;
  std::vector<std::vector<std::size_t>> polygons;
  for (const Triangle& t : faces) polygons.push_back({t[0], t[1], t[2]});
  stat("mesh_vertices", double(vertices.size()));
  stat("mesh_faces", double(faces.size()));
  stat("edges", double(edge_faces.size()));
  stat("boundary_edges", double(boundary));
  stat("non_manifold_edges", double(non_manifold));
  stat("repeated_index_faces", double(repeated));
  stat("is_polygon_mesh", CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons) ? 1 : 0);
  write_ply(o.out_path, vertices, faces,
            "points_to_soup (sml tools/real_scene) scale-space, " + std::to_string(o.iterations) +
              " iterations, radius scale " + std::to_string(o.radius_scale));
  return 0;
}

} // namespace

int main(int argc, char** argv)
{
  const Options o = parse(argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "points_to_soup: " << e.what() << "\n";
    return 1;
  }
}
