// SPDX-License-Identifier: GPL-3.0-or-later
// Labels out (issue 18): sml transfer -> LAS 1.4, sml label --glb / sml export -> labeled.glb + tileset.json,
// the scene's crs.txt in both. Every output is read back here by readers of the test's own (the LAS header
// and records, tileset.json with nlohmann-json) or by tinygltf (labeled.glb), and compared with what the
// labels and the mesh say: for the transfer, with a brute-force nearest facet, not the AABB tree.
#include <sml/io/point_cloud_io.h>
#include <sml/io/scene_io.h>

#include "sml_program_runner.h"

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <CGAL/squared_distance_3.h>
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <cstdlib>
#include <map>
#include <set>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_labels_out_test {

using namespace sml;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::write_text;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- a LAS reader of the test's own

template <typename T>
T get(const std::string& b, std::size_t at)
{
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}

struct Las_point
{
  std::int32_t X, Y, Z;
  std::uint16_t intensity;
  std::uint8_t returns, flags, classification;
  std::uint16_t rgb[3];
};

struct Las_file
{
  std::string bytes;
  std::uint16_t global_encoding = 0, header_size = 0, record_length = 0;
  std::uint8_t major = 0, minor = 0, format = 0;
  std::uint32_t point_offset = 0, num_vlrs = 0, legacy_count = 0;
  double scale[3], offset[3], max[3], min[3];
  std::uint64_t count = 0, by_return[15];
  std::string wkt_user, wkt;  // the first VLR
  std::uint16_t wkt_record = 0;
  std::vector<Las_point> points;
};

Las_file read_las(const fs::path& path)
{
  Las_file f;
  f.bytes = read_text(path);
  const std::string& b = f.bytes;
  EXPECT_GE(b.size(), 375u);
  if (b.size() < 375) return f;
  EXPECT_EQ(b.substr(0, 4), "LASF");
  f.global_encoding = get<std::uint16_t>(b, 6);
  f.major = get<std::uint8_t>(b, 24);
  f.minor = get<std::uint8_t>(b, 25);
  f.header_size = get<std::uint16_t>(b, 94);
  f.point_offset = get<std::uint32_t>(b, 96);
  f.num_vlrs = get<std::uint32_t>(b, 100);
  f.format = get<std::uint8_t>(b, 104);
  f.record_length = get<std::uint16_t>(b, 105);
  f.legacy_count = get<std::uint32_t>(b, 107);
  for (int a = 0; a < 3; ++a) {
    f.scale[a] = get<double>(b, 131 + 8 * a);
    f.offset[a] = get<double>(b, 155 + 8 * a);
    f.max[a] = get<double>(b, 179 + 16 * a);
    f.min[a] = get<double>(b, 187 + 16 * a);
  }
  f.count = get<std::uint64_t>(b, 247);
  for (int r = 0; r < 15; ++r) f.by_return[r] = get<std::uint64_t>(b, 255 + 8 * r);
  std::size_t at = f.header_size;
  for (std::uint32_t v = 0; v < f.num_vlrs; ++v) {
    const std::uint16_t length = get<std::uint16_t>(b, at + 20);
    if (v == 0) {
      f.wkt_user = std::string(b.data() + at + 2, strnlen(b.data() + at + 2, 16));
      f.wkt_record = get<std::uint16_t>(b, at + 18);
      f.wkt = b.substr(at + 54, length);
    }
    at += 54 + length;
  }
  EXPECT_EQ(at, f.point_offset);
  EXPECT_EQ(b.size(), f.point_offset + f.count * f.record_length) << "no byte before or after the records";
  for (std::uint64_t i = 0; i < f.count && f.point_offset + (i + 1) * f.record_length <= b.size(); ++i) {
    const std::size_t r = f.point_offset + i * f.record_length;
    Las_point p{};
    p.X = get<std::int32_t>(b, r);
    p.Y = get<std::int32_t>(b, r + 4);
    p.Z = get<std::int32_t>(b, r + 8);
    p.intensity = get<std::uint16_t>(b, r + 12);
    p.returns = get<std::uint8_t>(b, r + 14);
    p.flags = get<std::uint8_t>(b, r + 15);
    p.classification = get<std::uint8_t>(b, r + 16);
    if (f.format == 7)
      for (int k = 0; k < 3; ++k) p.rgb[k] = get<std::uint16_t>(b, r + 30 + 2 * k);
    f.points.push_back(p);
  }
  return f;
}

// ---------------------------------------------------------------- the scene, made once

struct Fixture_data
{
  fs::path root, scene, labeled, utm;  // synthesized scene, its label --glb output, a UTM copy of it
  Eigen::Vector3d shift{512345.0, 5012346.0, 123.0};
};

const Fixture_data& data()
{
  static const Fixture_data d = [] {
    Fixture_data d;
    // The LAS creation date of the programs run here: fixed, so that files written a second apart compare equal.
    ::setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
    d.root = fs::path(SML_BINARY_DIR) / "test_io_scratch" / ("Labels_out." + std::to_string(::getpid()));
    fs::remove_all(d.root);
    fs::create_directories(d.root);
    d.scene = d.root / "scene";
    d.labeled = d.root / "labeled";
    const auto synth = run_sml("synth --preset street --faces 5000 --views 2 --width 160 --height 120 --out " +
                                 quoted(d.scene) + " --quiet",
                               d.root);
    EXPECT_EQ(synth.exit_code, 0) << synth.output;
    write_text(d.scene / "crs.txt", "# the scene's CRS\nEPSG:32632\n");
    const auto label = run_sml("label --scene " + quoted(d.scene) + " --out " + quoted(d.labeled) + " --glb --quiet", d.root);
    EXPECT_EQ(label.exit_code, 0) << label.output;
    // A UTM-scale copy: the mesh moved by `shift` (cameras unused by transfer and export), WKT in crs.txt.
    d.utm = d.root / "utm";
    fs::create_directories(d.utm / "sparse");
    fs::copy_file(d.scene / "classes.txt", d.utm / "classes.txt");
    for (const auto& e : fs::directory_iterator(d.scene / "sparse")) fs::copy_file(e.path(), d.utm / "sparse" / e.path().filename());
    const Mesh mesh = read_mesh(d.scene / "mesh.ply");
    write_mesh_ply(d.utm / "mesh.ply", mesh, d.shift);
    write_text(d.utm / "crs.txt",
               "PROJCS[\"WGS 84 / UTM zone 32N\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,"
               "298.257223563]],PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],PROJECTION["
               "\"Transverse_Mercator\"],PARAMETER[\"central_meridian\",9],PARAMETER[\"scale_factor\",0.9996],"
               "PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\",0],UNIT[\"metre\",1],"
               "AUTHORITY[\"EPSG\",\"32632\"]]\n");
    return d;
  }();
  // The scratch folder goes when the test program ends.
  static const struct Remover
  {
    fs::path root;
    ~Remover()
    {
      std::error_code ec;
      fs::remove_all(root, ec);
    }
  } remover{d.root};
  return d;
}

struct Triangle
{
  Point_3 a, b, c;
};

/// The mesh's triangles in the file's coordinates (read_mesh does not recentre).
std::vector<Triangle> triangles(const fs::path& mesh_file)
{
  const Mesh mesh = read_mesh(mesh_file);
  std::vector<Triangle> t;
  for (const auto f : mesh.faces()) {
    std::vector<Point_3> p;
    for (const auto v : vertices_around_face(mesh.halfedge(f), mesh)) p.push_back(mesh.point(v));
    t.push_back({p[0], p[1], p[2]});
  }
  return t;
}

/// Test points: every face's centroid, a point above every 7th face, and far points.
std::vector<Eigen::Vector3d> test_points(const std::vector<Triangle>& t, double lift)
{
  std::vector<Eigen::Vector3d> points;
  for (std::size_t f = 0; f < t.size(); ++f) {
    const Point_3 c = CGAL::centroid(t[f].a, t[f].b, t[f].c);
    points.emplace_back(c.x(), c.y(), c.z());
    if (f % 7 == 0) points.emplace_back(c.x() + 0.3 * lift, c.y() - 0.2 * lift, c.z() + lift);
  }
  const Point_3& p = t[0].a;
  for (int k = 0; k < 5; ++k) points.emplace_back(p.x() + 1000.0 + k, p.y(), p.z() + 500.0);
  return points;
}

void write_ply_points(const fs::path& path, const std::vector<Eigen::Vector3d>& points, bool colours)
{
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\n";
  if (colours) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.write(reinterpret_cast<const char*>(points[i].data()), 24);
    if (colours) {
      const unsigned char rgb[3] = {std::uint8_t(i % 256), std::uint8_t((i * 7) % 256), std::uint8_t(255 - i % 256)};
      out.write(reinterpret_cast<const char*>(rgb), 3);
    }
  }
}

/// The expected class of every point: the label of its nearest facet, brute force over every facet; -1 beyond
/// `max_distance`. `ambiguous` marks points with two facets of different labels within 1e-9 of the nearest.
std::vector<int> expected_labels(const std::vector<Triangle>& t, const std::vector<int>& labels,
                                 const std::vector<Eigen::Vector3d>& points, double max_distance,
                                 std::vector<bool>& ambiguous)
{
  std::vector<int> out(points.size(), -1);
  ambiguous.assign(points.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point_3 q(points[i].x(), points[i].y(), points[i].z());
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::pair<double, int>> d(t.size());
    for (std::size_t f = 0; f < t.size(); ++f) {
      const Kernel::Triangle_3 tri(t[f].a, t[f].b, t[f].c);
      const double s = tri.is_degenerate() ? std::numeric_limits<double>::infinity()
                                           : std::sqrt(CGAL::squared_distance(q, tri));
      d[f] = {s, labels[f]};
      best = std::min(best, s);
    }
    int label = -2;
    for (const auto& [s, l] : d)
      if (s <= best + 1e-9) {
        if (label != -2 && l != label) ambiguous[i] = true;
        label = l;
      }
    if (best <= max_distance) out[i] = label;
  }
  return out;
}

std::vector<std::uint8_t> default_codes(const std::vector<Class_info>& classes)
{
  // doc/manual.md's default map, for the synthesizer's classes.
  const std::map<std::string, std::uint8_t> codes{{"ground", 2}, {"wall", 6}, {"vegetation", 5}, {"other", 1}};
  std::vector<std::uint8_t> out;
  for (const Class_info& c : classes) out.push_back(codes.at(c.name));
  return out;
}

double mean_edge(const std::vector<Triangle>& t)
{
  // Each interior edge is shared by two faces: the mean over face sides equals the mean over edges only
  // approximately, so the test passes --max-distance explicitly.
  double s = 0;
  for (const Triangle& x : t)
    s += std::sqrt(CGAL::squared_distance(x.a, x.b)) + std::sqrt(CGAL::squared_distance(x.b, x.c)) +
         std::sqrt(CGAL::squared_distance(x.c, x.a));
  return s / (3.0 * double(t.size()));
}

} // namespace

TEST(Labels_out, TransferGivesEveryPointTheAsprsCodeOfItsNearestFacetInUtmCoordinates)
{
  const Fixture_data& d = data();
  const fs::path dir = d.root / "transfer_ply";
  fs::create_directories(dir);
  const std::vector<Triangle> t = triangles(d.utm / "mesh.ply");
  const std::vector<int> labels = read_face_labels(d.labeled / "labels.txt", t.size());
  const double edge = mean_edge(t);
  const std::vector<Eigen::Vector3d> points = test_points(t, 0.5 * edge);
  write_ply_points(dir / "cloud.ply", points, true);
  const double max_distance = 2.0 * edge;
  const auto r = run_sml("transfer --scene " + quoted(d.utm) + " --labels " + quoted(d.labeled / "labels.txt") +
                           " --points " + quoted(dir / "cloud.ply") + " --out " + quoted(dir / "cloud.las") +
                           " --max-distance " + std::to_string(max_distance),
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("s per million points"), std::string::npos) << r.output;

  const Las_file las = read_las(dir / "cloud.las");
  EXPECT_EQ(int(las.major), 1);
  EXPECT_EQ(int(las.minor), 4);
  EXPECT_EQ(las.header_size, 375);
  EXPECT_EQ(get<std::uint16_t>(las.bytes, 90), 318) << "day of year of SOURCE_DATE_EPOCH 1700000000 (2023-11-14)";
  EXPECT_EQ(get<std::uint16_t>(las.bytes, 92), 2023);
  EXPECT_EQ(int(las.format), 7) << "colours: point data record format 7";
  EXPECT_EQ(las.record_length, 36);
  EXPECT_EQ(las.legacy_count, 0u) << "legacy counts are 0 for formats 6-10";
  EXPECT_EQ(las.count, points.size());
  EXPECT_EQ(las.by_return[0], points.size());
  for (int k = 1; k < 15; ++k) EXPECT_EQ(las.by_return[k], 0u);
  EXPECT_EQ(las.global_encoding & 16, 16) << "WKT bit";
  ASSERT_EQ(las.num_vlrs, 1u);
  EXPECT_EQ(las.wkt_user, "LASF_Projection");
  EXPECT_EQ(las.wkt_record, 2112);
  ASSERT_FALSE(las.wkt.empty());
  EXPECT_EQ(las.wkt.back(), '\0') << "a null-terminated string";
  std::string crs = read_text(d.utm / "crs.txt");
  while (!crs.empty() && std::isspace(static_cast<unsigned char>(crs.back()))) crs.pop_back();
  EXPECT_EQ(las.wkt.substr(0, las.wkt.size() - 1), crs) << "the WKT of crs.txt, verbatim";
  for (int a = 0; a < 3; ++a) EXPECT_LE(las.scale[a], 1e-4) << "0.1 mm or better";

  std::vector<bool> ambiguous;
  const std::vector<int> expected = expected_labels(t, labels, points, max_distance, ambiguous);
  const std::vector<Class_info> classes = read_classes(d.utm / "classes.txt");
  const std::vector<std::uint8_t> codes = default_codes(classes);
  ASSERT_EQ(las.points.size(), points.size());
  std::size_t checked = 0, unclassified = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Las_point& p = las.points[i];
    const double xyz[3] = {las.offset[0] + las.scale[0] * p.X, las.offset[1] + las.scale[1] * p.Y,
                           las.offset[2] + las.scale[2] * p.Z};
    for (int a = 0; a < 3; ++a) {
      ASSERT_LE(std::abs(xyz[a] - points[i][a]), 0.5 * las.scale[a] * (1 + 1e-6)) << "point " << i << " axis " << a;
      lo[a] = std::min(lo[a], xyz[a]);
      hi[a] = std::max(hi[a], xyz[a]);
    }
    EXPECT_EQ(p.returns, 1 | (1 << 4)) << "return 1 of 1";
    EXPECT_EQ(p.rgb[0], (i % 256) * 257);
    EXPECT_EQ(p.rgb[1], ((i * 7) % 256) * 257);
    if (ambiguous[i]) continue;
    const std::uint8_t want = expected[i] < 0 ? 1 : codes[std::size_t(expected[i])];
    ASSERT_EQ(int(p.classification), int(want)) << "point " << i;
    ++checked;
    unclassified += expected[i] < 0;
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(las.min[a], lo[a]);
    EXPECT_DOUBLE_EQ(las.max[a], hi[a]);
  }
  EXPECT_GE(checked, points.size() - points.size() / 100) << "at most 1% of the points on a tie between classes";
  EXPECT_GE(unclassified, 5u) << "the far points";
  EXPECT_LT(unclassified, points.size() / 10);
}

TEST(Labels_out, ColmapTextAndBinaryPointsGiveTheSameCloudAndTheDefaultIsTheScenesPoints3D)
{
  const Fixture_data& d = data();
  const fs::path dir = d.root / "transfer_colmap";
  fs::create_directories(dir / "scene" / "sparse");
  const std::vector<Triangle> t = triangles(d.utm / "mesh.ply");
  const std::vector<Eigen::Vector3d> points = test_points(t, 0.1);
  // points3D.txt and points3D.bin of the same points (tracks of one and two entries).
  std::ostringstream text;
  text << "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[]\n";
  text.precision(17);
  std::string bin;
  auto put = [&bin](const auto& v) { bin.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::uint64_t(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int rgb[3] = {int(i % 200), 10, 250};
    text << i + 1 << " " << points[i].x() << " " << points[i].y() << " " << points[i].z() << " " << rgb[0] << " "
         << rgb[1] << " " << rgb[2] << " 0.5 1 " << i << (i % 2 ? " 2 7" : "") << "\n";
    put(std::uint64_t(i + 1));
    put(points[i].x()), put(points[i].y()), put(points[i].z());
    for (int k = 0; k < 3; ++k) put(std::uint8_t(rgb[k]));
    put(0.5);
    put(std::uint64_t(i % 2 ? 2 : 1));
    put(std::int32_t(1)), put(std::int32_t(i));
    if (i % 2) put(std::int32_t(2)), put(std::int32_t(7));
  }
  write_text(dir / "points3D.txt", text.str());
  write_text(dir / "points3D.bin", bin);
  const Point_cloud a = read_colmap_points3d_text(dir / "points3D.txt");
  const Point_cloud b = read_colmap_points3d_binary(dir / "points3D.bin");
  ASSERT_EQ(a.size(), points.size());
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.points, points) << "17 digits give the doubles back";

  const std::string common = " --labels " + quoted(d.labeled / "labels.txt");
  const auto rt = run_sml("transfer --scene " + quoted(d.utm) + common + " --points " + quoted(dir / "points3D.txt") +
                            " --out " + quoted(dir / "text.las"),
                          dir);
  ASSERT_EQ(rt.exit_code, 0) << rt.output;
  const auto rb = run_sml("transfer --scene " + quoted(d.utm) + common + " --points " + quoted(dir / "points3D.bin") +
                            " --out " + quoted(dir / "bin.las"),
                          dir);
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  EXPECT_EQ(read_text(dir / "text.las"), read_text(dir / "bin.las"));
  // The default: the scene's sparse/points3D.bin when there is no points3D.txt.
  for (const char* name : {"mesh.ply", "classes.txt", "crs.txt"}) fs::copy_file(d.utm / name, dir / "scene" / name);
  for (const auto& e : fs::directory_iterator(d.utm / "sparse"))
    fs::copy_file(e.path(), dir / "scene" / "sparse" / e.path().filename());
  fs::copy_file(dir / "points3D.bin", dir / "scene" / "sparse" / "points3D.bin");
  const auto rd = run_sml("transfer --scene " + quoted(dir / "scene") + common + " --out " + quoted(dir / "default.las") +
                            " --threads 1",
                          dir);
  ASSERT_EQ(rd.exit_code, 0) << rd.output;
  EXPECT_EQ(read_text(dir / "default.las"), read_text(dir / "bin.las")) << "and one thread gives the same bytes";
  const Las_file las = read_las(dir / "bin.las");
  EXPECT_EQ(int(las.format), 7);
  ASSERT_EQ(las.points.size(), points.size());
  EXPECT_EQ(las.points[3].rgb[0], 3 * 257);
}

TEST(Labels_out, WithoutColoursOrCrsFormat6AndNoVlrAndTheClassMapOverridesTheDefaults)
{
  const Fixture_data& d = data();
  const fs::path dir = d.root / "transfer_map";
  fs::create_directories(dir);
  const std::vector<Triangle> t = triangles(d.scene / "mesh.ply");
  const std::vector<int> labels = read_face_labels(d.labeled / "labels.txt", t.size());
  std::vector<Eigen::Vector3d> points;
  for (std::size_t f = 0; f < t.size(); f += 3) {
    const Point_3 c = CGAL::centroid(t[f].a, t[f].b, t[f].c);
    points.emplace_back(c.x(), c.y(), c.z());
  }
  write_ply_points(dir / "cloud.ply", points, false);
  write_text(dir / "map.txt", "# class -> ASPRS\nvegetation 4\nother   64\n");
  const auto r = run_sml("transfer --mesh " + quoted(d.scene / "mesh.ply") + " --labels " +
                           quoted(d.labeled / "labeled.ply") + " --points " + quoted(dir / "cloud.ply") + " --out " +
                           quoted(dir / "out" / "cloud.las") + " --class-map " + quoted(dir / "map.txt"),
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Las_file las = read_las(dir / "out" / "cloud.las");
  EXPECT_EQ(int(las.format), 6);
  EXPECT_EQ(las.record_length, 30);
  // The scene's crs.txt (EPSG:32632) beside the mesh: the minimal WKT with the authority.
  ASSERT_EQ(las.num_vlrs, 1u);
  EXPECT_EQ(las.wkt, std::string("PROJCS[\"EPSG:32632\",AUTHORITY[\"EPSG\",\"32632\"]]") + '\0');
  const std::vector<Class_info> classes = read_classes(d.scene / "classes.txt");
  std::map<std::string, int> code{{"ground", 2}, {"wall", 6}, {"vegetation", 4}, {"other", 64}};
  std::vector<bool> ambiguous;
  const std::vector<int> expected = expected_labels(t, labels, points, 2.0 * mean_edge(t), ambiguous);
  ASSERT_EQ(las.points.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!ambiguous[i])
      ASSERT_EQ(int(las.points[i].classification), expected[i] < 0 ? 1 : code.at(classes[std::size_t(expected[i])].name))
        << "point " << i;
  // No CRS at all: no VLR, no WKT bit.
  const fs::path bare = dir / "bare";
  fs::create_directories(bare);
  fs::copy_file(d.scene / "mesh.ply", bare / "mesh.ply");
  fs::copy_file(d.scene / "classes.txt", bare / "classes.txt");
  const auto r2 = run_sml("transfer --mesh " + quoted(bare / "mesh.ply") + " --labels " +
                            quoted(d.labeled / "labels.txt") + " --points " + quoted(dir / "cloud.ply") + " --out " +
                            quoted(bare / "cloud.las"),
                          dir);
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const Las_file plain = read_las(bare / "cloud.las");
  EXPECT_EQ(plain.num_vlrs, 0u);
  EXPECT_EQ(plain.global_encoding & 16, 0);
  EXPECT_EQ(plain.point_offset, 375u);
}

TEST(Labels_out, LabeledGlbCarriesEveryFacesClassAsAFeatureIdAndThePropertyTableTheClasses)
{
  const Fixture_data& d = data();
  const Scene scene = read_scene(d.scene);
  const std::vector<int> labels = read_face_labels(d.labeled / "labels.txt", scene.mesh.number_of_faces());
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, (d.labeled / "labeled.glb").string())) << err;
  EXPECT_TRUE(err.empty()) << err;
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  EXPECT_EQ(prim.indices, -1);
  const std::size_t F = labels.size(), C = scene.classes.size();
  auto accessor_bytes = [&](const std::string& attribute, int component, int type, std::size_t size) {
    const tinygltf::Accessor& a = model.accessors[std::size_t(prim.attributes.at(attribute))];
    EXPECT_EQ(a.componentType, component) << attribute;
    EXPECT_EQ(a.type, type) << attribute;
    EXPECT_EQ(a.count, 3 * F) << attribute;
    const tinygltf::BufferView& v = model.bufferViews[std::size_t(a.bufferView)];
    EXPECT_EQ(v.byteLength, a.count * size);
    return model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
  };
  const unsigned char* fid = accessor_bytes("_FEATURE_ID_0", TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 4);
  const unsigned char* pos = accessor_bytes("POSITION", TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 12);
  const unsigned char* col = accessor_bytes("COLOR_0", TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, 4);
  // origin in asset.extras.sml.origin; scene coordinates = origin + (x, -z, y).
  const tinygltf::Value& extras = model.asset.extras.Get("sml");
  ASSERT_TRUE(extras.IsObject());
  Eigen::Vector3d origin;
  for (int k = 0; k < 3; ++k) origin[k] = extras.Get("origin").Get(k).GetNumberAsDouble();
  EXPECT_EQ(origin, scene.origin);
  EXPECT_EQ(extras.Get("crs").Get<std::string>(), "EPSG:32632");
  const Mesh file_mesh = read_mesh(d.scene / "mesh.ply");
  std::size_t f = 0;
  std::set<int> present;
  for (const auto face : file_mesh.faces()) {
    int k = 0;
    for (const auto v : vertices_around_face(file_mesh.halfedge(face), file_mesh)) {
      const std::size_t vi = 3 * f + std::size_t(k++);
      float id, g[3];
      std::memcpy(&id, fid + 4 * vi, 4);
      std::memcpy(g, pos + 12 * vi, 12);
      ASSERT_EQ(id, float(labels[f] < 0 ? int(C) : labels[f])) << "face " << f;
      const Point_3& p = file_mesh.point(v);
      const double tol = 1e-6 * (1 + std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]));
      ASSERT_NEAR(origin.x() + g[0], p.x(), tol) << "face " << f;
      ASSERT_NEAR(origin.y() - g[2], p.y(), tol) << "face " << f;
      ASSERT_NEAR(origin.z() + g[1], p.z(), tol) << "face " << f;
      if (labels[f] >= 0) {
        const auto& rgb = scene.classes[std::size_t(labels[f])].rgb;
        for (int c = 0; c < 3; ++c) {
          const double s = rgb[std::size_t(c)] / 255.0;
          const double linear = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
          ASSERT_NEAR(col[4 * vi + std::size_t(c)], 255.0 * linear, 0.5 + 1e-9);
        }
        ASSERT_EQ(col[4 * vi + 3], 255);
      }
    }
    if (labels[f] >= 0) present.insert(labels[f]);
    ++f;
  }
  ASSERT_EQ(f, F);
  // EXT_mesh_features
  const tinygltf::Value& fids = prim.extensions.at("EXT_mesh_features").Get("featureIds");
  ASSERT_EQ(fids.ArrayLen(), 1u);
  EXPECT_EQ(fids.Get(0).Get("attribute").GetNumberAsInt(), 0);
  EXPECT_EQ(fids.Get(0).Get("propertyTable").GetNumberAsInt(), 0);
  EXPECT_EQ(std::size_t(fids.Get(0).Get("featureCount").GetNumberAsInt()), present.size());
  // EXT_structural_metadata: the class, and one row per class with its name and colour.
  const tinygltf::Value& meta = model.extensions.at("EXT_structural_metadata");
  const tinygltf::Value& cls = meta.Get("schema").Get("classes").Get("semantic_class");
  ASSERT_TRUE(cls.IsObject());
  EXPECT_EQ(cls.Get("properties").Get("name").Get("type").Get<std::string>(), "STRING");
  EXPECT_EQ(cls.Get("properties").Get("color").Get("type").Get<std::string>(), "VEC3");
  const tinygltf::Value& table = meta.Get("propertyTables").Get(0);
  EXPECT_EQ(table.Get("class").Get<std::string>(), "semantic_class");
  ASSERT_EQ(std::size_t(table.Get("count").GetNumberAsInt()), C);
  auto view_bytes = [&](int view) {
    const tinygltf::BufferView& v = model.bufferViews[std::size_t(view)];
    EXPECT_EQ(v.byteOffset % 8, 0u) << "property table views are 8-byte aligned";
    return std::string(reinterpret_cast<const char*>(model.buffers[0].data.data() + v.byteOffset), v.byteLength);
  };
  const std::string names = view_bytes(table.Get("properties").Get("name").Get("values").GetNumberAsInt());
  const std::string offsets = view_bytes(table.Get("properties").Get("name").Get("stringOffsets").GetNumberAsInt());
  const std::string colours = view_bytes(table.Get("properties").Get("color").Get("values").GetNumberAsInt());
  ASSERT_EQ(offsets.size(), 4 * (C + 1));
  ASSERT_EQ(colours.size(), 3 * C);
  const std::vector<Class_info> classes_txt = read_classes(d.scene / "classes.txt");
  for (std::size_t c = 0; c < C; ++c) {
    const std::uint32_t b = get<std::uint32_t>(offsets, 4 * c), e = get<std::uint32_t>(offsets, 4 * c + 4);
    EXPECT_EQ(names.substr(b, e - b), classes_txt[c].name);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(std::uint8_t(colours[3 * c + std::size_t(k)]), classes_txt[c].rgb[std::size_t(k)]);
  }
  for (const char* ext : {"EXT_mesh_features", "EXT_structural_metadata"})
    EXPECT_NE(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), ext), model.extensionsUsed.end());
}

TEST(Labels_out, TilesetPutsTheTileBackAtTheSceneOrigin)
{
  const Fixture_data& d = data();
  const Scene scene = read_scene(d.scene);
  const nlohmann::json tileset = nlohmann::json::parse(read_text(d.labeled / "tileset.json"));
  EXPECT_EQ(tileset["asset"]["version"], "1.1");
  EXPECT_EQ(tileset["asset"]["extras"]["sml"]["crs"], "EPSG:32632");
  const nlohmann::json& root = tileset["root"];
  EXPECT_EQ(root["content"]["uri"], "labeled.glb");
  EXPECT_EQ(root["refine"], "REPLACE");
  EXPECT_EQ(root["geometricError"].get<double>(), 0.0);
  const std::vector<double> m = root["transform"].get<std::vector<double>>();
  ASSERT_EQ(m.size(), 16u);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_EQ(m[std::size_t(4 * c + r)], r == c ? 1.0 : 0.0);
  EXPECT_EQ(m[12], scene.origin.x());
  EXPECT_EQ(m[13], scene.origin.y());
  EXPECT_EQ(m[14], scene.origin.z());
  EXPECT_EQ(m[15], 1.0);
  // The box holds every vertex (tile frame: the recentred scene).
  const std::vector<double> box = root["boundingVolume"]["box"].get<std::vector<double>>();
  ASSERT_EQ(box.size(), 12u);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto v : scene.mesh.vertices()) {
    const Point_3& p = scene.mesh.point(v);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(box[std::size_t(a)], 0.5 * (lo[a] + hi[a]), 1e-9);
    EXPECT_NEAR(box[std::size_t(3 + 4 * a)], 0.5 * (hi[a] - lo[a]), 1e-9);
  }
  EXPECT_NEAR(tileset["geometricError"].get<double>(), (hi - lo).norm(), 1e-9);
  // report.json names the outputs and the CRS.
  const nlohmann::json report = nlohmann::json::parse(read_text(d.labeled / "report.json"));
  EXPECT_EQ(report["inputs"]["crs"]["definition"], "EPSG:32632");
  EXPECT_TRUE(report["outputs"].contains("labeled_glb"));
}

TEST(Labels_out, ExportGivesLabelsGlbAndKeepsTheLabelOutputsOfItsFolder)
{
  const Fixture_data& d = data();
  const fs::path dir = d.root / "export";
  fs::create_directories(dir);
  const fs::path out = dir / "labeled";
  const auto label = run_sml("label --scene " + quoted(d.scene) + " --out " + quoted(out) + " --quiet", dir);
  ASSERT_EQ(label.exit_code, 0) << label.output;
  const std::string labels_before = read_text(out / "labels.txt");
  const auto r = run_sml("export --scene " + quoted(d.scene) + " --labels " + quoted(out / "labels.txt") + " --out " +
                           quoted(out),
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_text(out / "labeled.glb"), read_text(d.labeled / "labeled.glb")) << "label --glb's bytes";
  EXPECT_EQ(read_text(out / "tileset.json"), read_text(d.labeled / "tileset.json"));
  EXPECT_EQ(read_text(out / "labels.txt"), labels_before) << "label's outputs stay";
  EXPECT_TRUE(fs::exists(out / "labeled.ply"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_TRUE(sml_test::temporary_files(out).empty());
  // A later label run without --glb removes the GLB, which would no longer match its labels.
  const auto again = run_sml("label --scene " + quoted(d.scene) + " --out " + quoted(out) + " --quiet", dir);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(fs::exists(out / "labeled.glb"));
  EXPECT_FALSE(fs::exists(out / "tileset.json"));
}

// ---------------------------------------------------------------- bad input (exit 3, the file and line named)

namespace {

void expect_bad_input(const std::string& args, const fs::path& dir, const std::vector<std::string>& parts)
{
  const auto r = run_sml(args, dir);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const std::string& p : parts) EXPECT_NE(r.output.find(p), std::string::npos) << "'" << p << "' in: " << r.output;
}

} // namespace

TEST(Labels_out, BadInputIsNamed)
{
  const Fixture_data& d = data();
  const fs::path dir = d.root / "bad";
  fs::create_directories(dir);
  const std::string scene = " --scene " + quoted(d.scene), labels = " --labels " + quoted(d.labeled / "labels.txt");
  const std::string out = " --out " + quoted(dir / "x.las");
  std::vector<Eigen::Vector3d> pts{{0, 0, 0}, {1, 1, 1}};
  write_ply_points(dir / "ok.ply", pts, false);
  const std::string points = " --points " + quoted(dir / "ok.ply");

  // Not a points file.
  expect_bad_input("transfer" + scene + labels + " --points " + quoted(d.labeled / "report.json") + out, dir,
                   {"report.json", "not a points file"});
  write_text(dir / "fake.ply", "solid x\n");
  expect_bad_input("transfer" + scene + labels + " --points " + quoted(dir / "fake.ply") + out, dir,
                   {"fake.ply", "not a PLY file"});
  write_text(dir / "points3D.txt", "1 0 0 0 255 0 0 0.5 1 2\n2 0 0 zero 255 0 0 0.5\n");
  expect_bad_input("transfer" + scene + labels + " --points " + quoted(dir / "points3D.txt") + out, dir,
                   {"points3D.txt:2", "field Z"});
  write_text(dir / "points3D.bin", std::string("\x05\0\0\0\0\0\0\0", 8) + std::string(60, '\0'));
  expect_bad_input("transfer" + scene + labels + " --points " + quoted(dir / "points3D.bin") + out, dir,
                   {"points3D.bin", "5 points"});
  write_text(dir / "empty.txt", "# no points\n");
  expect_bad_input("transfer" + scene + labels + " --points " + quoted(dir / "empty.txt") + out, dir,
                   {"empty.txt", "no point"});
  // Labels of another mesh.
  write_text(dir / "labels.txt", "0\n1\n0\n");
  expect_bad_input("transfer" + scene + " --labels " + quoted(dir / "labels.txt") + points + out, dir,
                   {"labels.txt", "expected", "found 3"});
  expect_bad_input("export" + scene + " --labels " + quoted(dir / "labels.txt") + " --out " + quoted(dir / "e"), dir,
                   {"labels.txt", "found 3"});
  // A class map naming a class the scene does not have; a code out of range.
  write_text(dir / "map.txt", "ground 2\n# roads\nroad 11\n");
  expect_bad_input("transfer" + scene + labels + points + out + " --class-map " + quoted(dir / "map.txt"), dir,
                   {"map.txt:3", "'road'", "not a class of the scene"});
  write_text(dir / "map2.txt", "ground 256\n");
  expect_bad_input("transfer" + scene + labels + points + out + " --class-map " + quoted(dir / "map2.txt"), dir,
                   {"map2.txt:1", "0..255"});
  write_text(dir / "map3.txt", "wall 6\nwall 7\n");
  expect_bad_input("transfer" + scene + labels + points + out + " --class-map " + quoted(dir / "map3.txt"), dir,
                   {"map3.txt:2", "already mapped on line 1"});
  // crs.txt empty, or neither WKT nor EPSG.
  write_text(dir / "crs_empty.txt", "  \n");
  expect_bad_input("transfer" + scene + labels + points + out + " --crs " + quoted(dir / "crs_empty.txt"), dir,
                   {"crs_empty.txt", "empty"});
  write_text(dir / "crs_bad.txt", "UTM zone 32\n");
  expect_bad_input("export" + scene + labels + " --out " + quoted(dir / "e") + " --crs " + quoted(dir / "crs_bad.txt"),
                   dir, {"crs_bad.txt", "expected OGC WKT"});
  write_text(dir / "crs_cut.txt", "PROJCS[\"x\",GEOGCS[\"WGS 84\"");
  expect_bad_input("export" + scene + labels + " --out " + quoted(dir / "e") + " --crs " + quoted(dir / "crs_cut.txt"),
                   dir, {"crs_cut.txt", "unbalanced"});
  fs::create_directories(dir / "crs_dir");
  expect_bad_input("transfer" + scene + labels + points + out + " --crs " + quoted(dir / "crs_dir"), dir,
                   {"crs_dir", "directory"});
  // Nothing half-written.
  EXPECT_FALSE(fs::exists(dir / "x.las"));
  EXPECT_FALSE(fs::exists(dir / "e" / "labeled.glb"));
}

} // namespace sml_labels_out_test
