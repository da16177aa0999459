// SPDX-License-Identifier: GPL-3.0-or-later
// points_to_mesh: a triangle mesh from the 3D points of a COLMAP text model, with CGAL.
//
//   points_to_mesh [options] MODEL_DIR OUT.ply
//
// MODEL_DIR holds COLMAP's text model (images.txt, points3D.txt; `colmap model_converter
// --output_type TXT`). Steps:
//   1. read the points, keep those with a track of at least --min-track images and a mean
//      reprojection error of at most --max-error pixels; remember, for each point, the sum of
//      the unit vectors towards the centres of the cameras that saw it (its view direction);
//      merge the points closer than --merge-distance times the bounding-box diagonal (COLMAP
//      triangulates the keypoints that SIFT repeats at one location, one per orientation, to
//      points equal up to the last bits, and such near-duplicates make the Delaunay refinement
//      of CGAL 5.5's Poisson reconstruction fail a precondition, or divide by zero in release);
//   2. CGAL::remove_outliers (--outlier-percent of the points with the largest mean distance to
//      their --neighbours nearest neighbours);
//   3. --smooth passes of CGAL::jet_smooth_point_set, CGAL::jet_estimate_normals, then each
//      normal is turned towards the point's view direction (--orient cameras, the default) or
//      oriented by CGAL::mst_orient_normals (--orient mst);
//   4. the surface: --method afsr (CGAL::advancing_front_surface_reconstruction, candidate
//      facets whose perimeter exceeds --perimeter times the average spacing refused; the
//      default) or --method poisson (CGAL::poisson_surface_reconstruction_delaunay, then the
//      faces with a vertex or centroid farther than --trim times the average spacing from every
//      input point are removed);
//   5. orientation: each face is turned towards the view direction of the input point nearest
//      to its centroid, and the mesh is cut (vertices copied) along the edges where two faces
//      then disagree, so that the result stays a consistently oriented manifold
//      (--face-orientation per-face, the default for afsr); or each consistently oriented
//      component is turned as a whole by an area-weighted vote (component, the default for
//      poisson);
//   6. connected components (through shared edges) of fewer than --min-component faces are
//      dropped;
//   7. OUT.ply: binary little-endian PLY, double x y z, triangles only, written to OUT.ply.tmp
//      and renamed.
// Statistics and timings are printed on stdout, one "key: value" per line.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <boost/iterator/counting_iterator.hpp>
#include <CGAL/Surface_mesh.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/jet_smooth_point_set.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>
#include <CGAL/Random.h>
#include <CGAL/remove_outliers.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
// point, normal, view direction (sum of unit vectors towards the observing cameras)
using Sample = std::tuple<Point, Vector, Vector>;
using Point_map = CGAL::Nth_of_tuple_property_map<0, Sample>;
using Normal_map = CGAL::Nth_of_tuple_property_map<1, Sample>;
using Triangle = std::array<std::size_t, 3>;

struct Options
{
  std::string method = "afsr";
  std::string orient = "cameras";
  int min_track = 2;
  double max_error = 1e9;
  unsigned neighbours = 24;
  double outlier_percent = 5.0;
  double trim = 3.0;
  double perimeter = 30.0;
  std::size_t min_component = 100;
  double sm_angle = 20.0, sm_radius = 30.0, sm_distance = 0.375;
  double merge_distance = 1e-6;
  std::string face_orientation; // per-face (default for afsr) or component (default for poisson)
  int smooth = 1;
  std::string model_dir, out_path;
};

[[noreturn]] void usage(const std::string& message = "")
{
  if (!message.empty()) std::cerr << "points_to_mesh: " << message << "\n";
  std::cerr << "usage: points_to_mesh [options] MODEL_DIR OUT.ply\n"
               "  MODEL_DIR: COLMAP text model (images.txt, points3D.txt)\n"
               "  --method afsr|poisson   surface reconstruction (default afsr)\n"
               "  --orient cameras|mst    normal orientation (default cameras: towards the observing cameras)\n"
               "  --min-track N           keep points seen by at least N images (default 2)\n"
               "  --max-error PX          keep points with a mean reprojection error <= PX (default: all)\n"
               "  --neighbours K          neighbourhood size for outliers, normals, spacing (default 24)\n"
               "  --outlier-percent P     remove_outliers: percentage removed (default 5)\n"
               "  --trim F                poisson: drop faces farther than F x average spacing from the points (default 3)\n"
               "  --perimeter F           afsr: refuse facets of perimeter > F x average spacing (default 30)\n"
               "  --sm-angle A --sm-radius R --sm-distance D   poisson surface mesher criteria (default 20 30 0.375)\n"
               "  --min-component N       drop connected components of fewer than N faces (default 100)\n"
               "  --merge-distance F      merge points closer than F x bounding-box diagonal (default 1e-6)\n"
               "  --smooth N              N passes of CGAL::jet_smooth_point_set before the normals (default 1)\n"
               "  --face-orientation per-face|component\n"
               "                          turn each face towards its cameras and cut the mesh where neighbours then\n"
               "                          disagree (default for afsr), or turn whole consistently oriented components\n"
               "                          by an area-weighted vote (default for poisson)\n";
  std::exit(2);
}

Options parse(int argc, char** argv)
{
  Options o;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    auto number = [&]() {
      const std::string v = value();
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !std::isfinite(d) || d < 0) usage(a + ": expected a number >= 0, found '" + v + "'");
      return d;
    };
    if (a == "--method") o.method = value();
    else if (a == "--orient") o.orient = value();
    else if (a == "--min-track") o.min_track = int(number());
    else if (a == "--max-error") o.max_error = number();
    else if (a == "--neighbours") o.neighbours = unsigned(number());
    else if (a == "--outlier-percent") o.outlier_percent = number();
    else if (a == "--trim") o.trim = number();
    else if (a == "--perimeter") o.perimeter = number();
    else if (a == "--sm-angle") o.sm_angle = number();
    else if (a == "--sm-radius") o.sm_radius = number();
    else if (a == "--sm-distance") o.sm_distance = number();
    else if (a == "--min-component") o.min_component = std::size_t(number());
    else if (a == "--merge-distance") o.merge_distance = number();
    else if (a == "--face-orientation") o.face_orientation = value();
    else if (a == "--smooth") o.smooth = int(number());
    else if (a == "-h" || a == "--help") usage();
    else if (!a.empty() && a[0] == '-') usage("unknown option " + a);
    else positional.push_back(a);
  }
  if (positional.size() != 2) usage("expected MODEL_DIR and OUT.ply");
  if (o.method != "poisson" && o.method != "afsr") usage("--method: expected poisson or afsr");
  if (o.orient != "cameras" && o.orient != "mst") usage("--orient: expected cameras or mst");
  if (o.neighbours < 3) usage("--neighbours: expected at least 3");
  if (o.face_orientation.empty()) o.face_orientation = o.method == "afsr" ? "per-face" : "component";
  if (o.face_orientation != "per-face" && o.face_orientation != "component")
    usage("--face-orientation: expected per-face or component");
  o.model_dir = positional[0];
  o.out_path = positional[1];
  return o;
}

struct Timer
{
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};

void stat(const std::string& key, double value) { std::cout << key << ": " << value << std::endl; }

// Camera centres by image id, from images.txt (two lines per image).
std::map<long, Point> read_centres(const std::string& path)
{
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::map<long, Point> centres;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (header) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream s(line);
      long id, camera;
      double qw, qx, qy, qz, tx, ty, tz;
      if (!(s >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> camera))
        throw std::runtime_error(path + ": expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME: " + line);
      const double n = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
      qw /= n, qx /= n, qy /= n, qz /= n;
      // R(q) (world to camera); centre = -R^T t
      const double R[3][3] = {{1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)},
                              {2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)},
                              {2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)}};
      const double t[3] = {tx, ty, tz};
      double c[3];
      for (int j = 0; j < 3; ++j) c[j] = -(R[0][j] * t[0] + R[1][j] * t[1] + R[2][j] * t[2]);
      centres[id] = Point(c[0], c[1], c[2]);
    }
    header = !header;
  }
  if (centres.empty()) throw std::runtime_error(path + ": no image");
  return centres;
}

std::vector<Sample> read_points(const std::string& path, const std::map<long, Point>& centres, const Options& o,
                                std::size_t& total)
{
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<Sample> samples;
  std::string line;
  total = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    long id;
    double x, y, z, error;
    int r, g, b;
    if (!(s >> id >> x >> y >> z >> r >> g >> b >> error)) throw std::runtime_error(path + ": malformed line: " + line);
    ++total;
    Vector view(0, 0, 0);
    int track = 0;
    long image_id, point2d;
    const Point p(x, y, z);
    while (s >> image_id >> point2d) {
      const auto c = centres.find(image_id);
      if (c == centres.end()) throw std::runtime_error(path + ": point " + std::to_string(id) + " seen by unknown image " + std::to_string(image_id));
      const Vector d = c->second - p;
      view = view + d / std::sqrt(d.squared_length());
      ++track;
    }
    if (track >= o.min_track && error <= o.max_error) samples.emplace_back(p, Vector(0, 0, 0), view);
  }
  return samples;
}

// Perimeter bound for the advancing front (after CGAL's example).
struct Perimeter
{
  double bound;
  template <typename AdvancingFront, typename Cell_handle>
  double operator()(const AdvancingFront& adv, Cell_handle& c, const int& index) const
  {
    if (bound == 0) return adv.smallest_radius_delaunay_sphere(c, index);
    double d = std::sqrt(CGAL::squared_distance(c->vertex((index + 1) % 4)->point(), c->vertex((index + 2) % 4)->point()));
    if (d > bound) return adv.infinity();
    d += std::sqrt(CGAL::squared_distance(c->vertex((index + 2) % 4)->point(), c->vertex((index + 3) % 4)->point()));
    if (d > bound) return adv.infinity();
    d += std::sqrt(CGAL::squared_distance(c->vertex((index + 1) % 4)->point(), c->vertex((index + 3) % 4)->point()));
    if (d > bound) return adv.infinity();
    return adv.smallest_radius_delaunay_sphere(c, index);
  }
};

using Index_point_map = CGAL::Pointer_property_map<Point>::type; // sample index -> point
using Search_traits = CGAL::Search_traits_adapter<std::size_t, Index_point_map, CGAL::Search_traits_3<Kernel>>;
using Neighbor_search = CGAL::Orthogonal_k_neighbor_search<Search_traits>;
using Tree = Neighbor_search::Tree;

// Nearest sample of a query point: its index and distance.
struct Nearest
{
  std::vector<Point> points;
  Index_point_map map;
  Tree tree;
  explicit Nearest(const std::vector<Sample>& samples)
      : points(to_points(samples)), map(CGAL::make_property_map(points)),
        tree(boost::counting_iterator<std::size_t>(0), boost::counting_iterator<std::size_t>(points.size()),
             Tree::Splitter(), Search_traits(map))
  {
    tree.build();
  }
  static std::vector<Point> to_points(const std::vector<Sample>& samples)
  {
    std::vector<Point> p;
    for (const Sample& s : samples) p.push_back(std::get<0>(s));
    return p;
  }
  std::pair<std::size_t, double> operator()(const Point& q) const
  {
    Neighbor_search search(tree, q, 1, 0, true, Neighbor_search::Distance(map));
    const auto& hit = *search.begin();
    return {hit.first, std::sqrt(hit.second)};
  }
};

double bbox_diagonal(const std::vector<Sample>& samples)
{
  CGAL::Bbox_3 box;
  for (const Sample& s : samples) box += std::get<0>(s).bbox();
  return std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                   CGAL::square(box.zmax() - box.zmin()));
}

// Merges each point with the later points closer than `distance` (greedily, in file order):
// the first is kept, the view directions add up. Returns the number of points removed.
std::size_t merge_close_points(std::vector<Sample>& samples, double distance)
{
  if (samples.size() < 2 || distance <= 0) return 0;
  const Nearest nearest(samples);
  std::vector<bool> removed(samples.size(), false);
  const unsigned k = 8;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (removed[i]) continue;
    Neighbor_search search(nearest.tree, std::get<0>(samples[i]), std::min<std::size_t>(k, samples.size()), 0, true,
                           Neighbor_search::Distance(nearest.map));
    for (const auto& hit : search) {
      const std::size_t j = hit.first;
      if (j == i || removed[j] || std::sqrt(hit.second) >= distance) continue;
      removed[j] = true;
      std::get<2>(samples[i]) = std::get<2>(samples[i]) + std::get<2>(samples[j]);
    }
  }
  std::vector<Sample> kept;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (!removed[i]) kept.push_back(samples[i]);
  const std::size_t n = samples.size() - kept.size();
  samples.swap(kept);
  return n;
}

// Cuts a soup of triangles along its edges that are not shared by exactly two faces of
// opposite orientations: around each vertex, the incident faces are grouped into fans joined
// by the other (good) edges, and every fan but the first gets its own copy of the vertex.
// Returns the number of vertex copies.
std::size_t split_at_inconsistent_edges(std::vector<Point>& points, std::vector<Triangle>& faces)
{
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> directed; // (a, b) -> faces
  std::vector<std::vector<std::size_t>> vertex_faces(points.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      directed[{faces[f][k], faces[f][(k + 1) % 3]}].push_back(f);
      vertex_faces[faces[f][k]].push_back(f);
    }
  // The face across a good edge (a, b) of f, or none.
  auto across = [&](std::size_t a, std::size_t b) -> std::size_t {
    const auto ab = directed.find({a, b});
    const auto ba = directed.find({b, a});
    if (ab == directed.end() || ba == directed.end() || ab->second.size() != 1 || ba->second.size() != 1)
      return std::size_t(-1);
    return ba->second.front();
  };
  std::size_t copies = 0;
  const std::size_t n = points.size();
  const std::vector<Triangle> original = faces; // adjacency is read on the original indices
  for (std::size_t v = 0; v < n; ++v) {
    const std::vector<std::size_t>& around = vertex_faces[v];
    if (around.size() < 2) continue;
    std::map<std::size_t, std::size_t> local; // face -> position in `around`
    for (std::size_t i = 0; i < around.size(); ++i) local[around[i]] = i;
    std::vector<std::size_t> parent(around.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < around.size(); ++i) {
      const Triangle& t = original[around[i]];
      const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
      for (const std::size_t g : {across(v, t[(k + 1) % 3]), across(t[(k + 2) % 3], v)}) {
        const auto it = local.find(g);
        if (g != std::size_t(-1) && it != local.end()) parent[find(i)] = find(it->second);
      }
    }
    std::map<std::size_t, std::size_t> vertex_of_group;
    for (std::size_t i = 0; i < around.size(); ++i) {
      const std::size_t root = find(i);
      auto it = vertex_of_group.find(root);
      if (it == vertex_of_group.end()) {
        const std::size_t id = vertex_of_group.empty() ? v : points.size();
        if (id != v) points.push_back(points[v]), ++copies;
        it = vertex_of_group.emplace(root, id).first;
      }
      for (int k = 0; k < 3; ++k)
        if (original[around[i]][k] == v) faces[around[i]][k] = it->second;
    }
  }
  return copies;
}

// Union-find over faces sharing an (undirected) edge.
std::vector<std::size_t> edge_components(const std::vector<Triangle>& faces, std::size_t& count)
{
  std::vector<std::size_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> first_face;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      std::size_t a = faces[f][k], b = faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      const auto [it, inserted] = first_face.emplace(std::make_pair(a, b), f);
      if (!inserted) parent[find(f)] = find(it->second);
    }
  std::vector<std::size_t> component(faces.size());
  std::unordered_map<std::size_t, std::size_t> number;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto [it, inserted] = number.emplace(find(f), number.size());
    component[f] = it->second;
  }
  count = number.size();
  return component;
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
  Timer total_timer;
  Timer t;
  const auto centres = read_centres(o.model_dir + "/images.txt");
  std::size_t total = 0;
  std::vector<Sample> samples = read_points(o.model_dir + "/points3D.txt", centres, o, total);
  const std::size_t filtered = samples.size();
  const double diagonal = bbox_diagonal(samples);
  const std::size_t duplicates = merge_close_points(samples, o.merge_distance * diagonal);
  stat("images", double(centres.size()));
  stat("points_in_model", double(total));
  stat("points_after_track_and_error_filter", double(filtered));
  stat("bbox_diagonal", diagonal);
  stat("close_points_merged", double(duplicates));
  stat("points_after_merge", double(samples.size()));
  if (samples.size() < 100) throw std::runtime_error("fewer than 100 points to reconstruct from");
  stat("time_read_s", t.seconds());

  t = Timer();
  const auto first_outlier = CGAL::remove_outliers<CGAL::Sequential_tag>(
      samples, o.neighbours, CGAL::parameters::point_map(Point_map()).threshold_percent(o.outlier_percent).threshold_distance(0.0));
  samples.erase(first_outlier, samples.end());
  stat("points_after_outlier_removal", double(samples.size()));
  stat("time_outliers_s", t.seconds());

  t = Timer();
  const double spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(samples, 6, CGAL::parameters::point_map(Point_map()));
  stat("average_spacing", spacing);
  for (int pass = 0; pass < o.smooth; ++pass)
    CGAL::jet_smooth_point_set<CGAL::Sequential_tag>(samples, o.neighbours, CGAL::parameters::point_map(Point_map()));
  CGAL::jet_estimate_normals<CGAL::Sequential_tag>(samples, o.neighbours,
                                                   CGAL::parameters::point_map(Point_map()).normal_map(Normal_map()));
  std::size_t flipped = 0, unoriented = 0;
  if (o.orient == "cameras") {
    for (Sample& s : samples) {
      Vector& n = std::get<1>(s);
      if (n * std::get<2>(s) < 0) n = -n, ++flipped;
    }
  } else {
    const auto unoriented_begin = CGAL::mst_orient_normals(samples, o.neighbours,
                                                           CGAL::parameters::point_map(Point_map()).normal_map(Normal_map()));
    unoriented = std::size_t(std::distance(unoriented_begin, samples.end()));
    samples.erase(unoriented_begin, samples.end());
    for (const Sample& s : samples)
      if (std::get<1>(s) * std::get<2>(s) < 0) ++flipped; // here: normals that face away from the cameras
  }
  stat(o.orient == "cameras" ? "normals_flipped_towards_cameras" : "mst_normals_facing_away_from_cameras", double(flipped));
  if (o.orient == "mst") stat("mst_unoriented_removed", double(unoriented));
  stat("time_normals_s", t.seconds());

  t = Timer();
  std::vector<Point> vertices;
  std::vector<Triangle> faces;
  const Nearest nearest(samples);
  if (o.method == "poisson") {
    CGAL::Surface_mesh<Point> mesh;
    if (!CGAL::poisson_surface_reconstruction_delaunay(samples.begin(), samples.end(), Point_map(), Normal_map(), mesh,
                                                       spacing, o.sm_angle, o.sm_radius, o.sm_distance))
      throw std::runtime_error("Poisson reconstruction failed");
    stat("poisson_faces", double(mesh.number_of_faces()));
    stat("time_reconstruction_s", t.seconds());
    t = Timer();
    std::vector<std::size_t> index(mesh.number_of_vertices(), std::size_t(-1));
    std::vector<Point> mesh_points;
    std::vector<double> distance;
    for (auto v : mesh.vertices()) {
      mesh_points.push_back(mesh.point(v));
      distance.push_back(nearest(mesh.point(v)).second);
    }
    const double limit = o.trim * spacing;
    for (auto f : mesh.faces()) {
      Triangle tri;
      int k = 0;
      bool keep = true;
      for (auto v : vertices_around_face(mesh.halfedge(f), mesh)) {
        tri[k++] = v.idx();
        keep = keep && distance[v.idx()] <= limit;
      }
      if (keep) keep = nearest(CGAL::centroid(mesh_points[tri[0]], mesh_points[tri[1]], mesh_points[tri[2]])).second <= limit;
      if (!keep) continue;
      for (std::size_t& v : tri) {
        if (index[v] == std::size_t(-1)) index[v] = vertices.size(), vertices.push_back(mesh_points[v]);
        v = index[v];
      }
      faces.push_back(tri);
    }
    stat("faces_after_trim", double(faces.size()));
    stat("time_trim_s", t.seconds());
  } else {
    std::vector<Point> points;
    for (const Sample& s : samples) points.push_back(std::get<0>(s));
    CGAL::advancing_front_surface_reconstruction(points.begin(), points.end(), std::back_inserter(faces),
                                                 Perimeter{o.perimeter * spacing});
    vertices = points;
    stat("afsr_faces", double(faces.size()));
    stat("time_reconstruction_s", t.seconds());
  }

  // Orientation towards the cameras, then small components.
  t = Timer();
  std::vector<Point> soup_points = vertices;
  std::vector<std::vector<std::size_t>> polygons;
  for (const Triangle& f : faces) polygons.push_back({f[0], f[1], f[2]});
  const bool was_consistent = CGAL::Polygon_mesh_processing::orient_polygon_soup(soup_points, polygons);
  stat("reconstruction_consistently_oriented", was_consistent ? 1 : 0);
  faces.clear();
  for (const auto& p : polygons) faces.push_back({p[0], p[1], p[2]});
  std::vector<int> facing(faces.size(), 0);
  std::vector<double> area(faces.size(), 0.0);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Point& a = soup_points[faces[f][0]];
    const Point& b = soup_points[faces[f][1]];
    const Point& c = soup_points[faces[f][2]];
    const Vector n = CGAL::cross_product(b - a, c - a);
    const double s = n * std::get<2>(samples[nearest(CGAL::centroid(a, b, c)).first]);
    facing[f] = s > 0 ? 1 : (s < 0 ? -1 : 0);
    area[f] = std::sqrt(n.squared_length());
  }
  std::size_t ncomp = 0;
  if (o.face_orientation == "component") {
    // Each consistently oriented component is turned as a whole, by an area-weighted vote.
    const std::vector<std::size_t> comp = edge_components(faces, ncomp);
    std::vector<double> vote(ncomp, 0.0);
    for (std::size_t f = 0; f < faces.size(); ++f) vote[comp[f]] += area[f] * facing[f];
    std::size_t turned = 0;
    for (double v : vote) turned += v < 0;
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (vote[comp[f]] < 0) std::swap(faces[f][1], faces[f][2]), facing[f] = -facing[f];
    stat("components_turned_towards_cameras", double(turned));
  } else {
    // Each face is turned towards its cameras; the mesh is cut along the edges where this
    // makes two faces disagree, so that it stays a consistently oriented manifold.
    std::size_t turned = 0;
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (facing[f] < 0) std::swap(faces[f][1], faces[f][2]), facing[f] = 1, ++turned;
    stat("faces_turned_towards_cameras", double(turned));
    stat("vertex_copies_at_cuts", double(split_at_inconsistent_edges(soup_points, faces)));
  }
  std::size_t facing_cameras = 0;
  for (int s : facing) facing_cameras += s > 0;
  stat("faces_facing_their_cameras_fraction", faces.empty() ? 0.0 : double(facing_cameras) / faces.size());
  {
    const std::vector<std::size_t> comp = edge_components(faces, ncomp);
    std::vector<std::size_t> comp_size(ncomp, 0);
    for (std::size_t c : comp) ++comp_size[c];
    std::size_t dropped = 0, dropped_components = 0;
    for (std::size_t c = 0; c < ncomp; ++c)
      if (comp_size[c] < o.min_component) ++dropped_components, dropped += comp_size[c];
    std::vector<Triangle> kept;
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (comp_size[comp[f]] >= o.min_component) kept.push_back(faces[f]);
    faces.swap(kept);
    stat("components", double(ncomp));
    stat("components_dropped", double(dropped_components));
    stat("faces_dropped_in_small_components", double(dropped));
  }
  // Compact the vertices.
  std::vector<std::size_t> index(soup_points.size(), std::size_t(-1));
  std::vector<Point> out_vertices;
  for (Triangle& tri : faces)
    for (std::size_t& v : tri) {
      if (index[v] == std::size_t(-1)) index[v] = out_vertices.size(), out_vertices.push_back(soup_points[v]);
      v = index[v];
    }
  if (faces.empty()) throw std::runtime_error("no face left");
  {
    std::vector<std::vector<std::size_t>> check;
    for (const Triangle& f : faces) check.push_back({f[0], f[1], f[2]});
    stat("output_is_oriented_manifold", CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(check) ? 1 : 0);
  }
  stat("time_orientation_and_components_s", t.seconds());
  write_ply(o.out_path, out_vertices, faces,
            "points_to_mesh (sml tools/real_scene) method " + o.method + " from " + o.model_dir);
  stat("mesh_vertices", double(out_vertices.size()));
  stat("mesh_faces", double(faces.size()));
  stat("time_total_s", total_timer.seconds());
  return 0;
}

} // namespace

int main(int argc, char** argv)
{
  const Options o = parse(argc, argv);
  // CGAL's default random generator is seeded from the clock; the Poisson surface mesher
  // draws its initial points from it. A fixed seed makes the output reproducible.
  CGAL::get_default_random() = CGAL::Random(0);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "points_to_mesh: " << e.what() << "\n";
    return 1;
  }
}
