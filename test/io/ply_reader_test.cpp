// SPDX-License-Identifier: GPL-3.0-or-later
// read_ply reads what CGAL's read_polygon_soup reads, faster (ply_reader.h).
#include <sml/error.h>
#include <sml/io/internal/ply_reader.h>

#include "io/io_test_util.h"

#include <CGAL/IO/polygon_soup_io.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace sml_ply_reader_test {

using sml::Point_3;
using sml::internal::Polygon_list;
using sml::internal::read_ply;
using sml_test::Scratch_dir;

namespace {

// A PLY body written value by value, in either byte order.
class Body
{
public:
  explicit Body(bool big_endian) : m_big(big_endian) {}
  template <class T>
  Body& put(T v)
  {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    const bool host_big = first == 0;
    if (host_big != m_big)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    m_bytes.append(reinterpret_cast<const char*>(b), sizeof(T));
    return *this;
  }
  const std::string& bytes() const { return m_bytes; }

private:
  bool m_big;
  std::string m_bytes;
};

void write(const std::filesystem::path& path, const std::string& header, const std::string& body)
{
  std::ofstream out(path, std::ios::binary);
  out << header << body;
}

struct Soup
{
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
};

Soup by_cgal(const std::filesystem::path& path)
{
  Soup s;
  EXPECT_TRUE(CGAL::IO::read_polygon_soup(path.string(), s.points, s.polygons, CGAL::parameters::verbose(false)))
    << path;
  return s;
}

Soup by_sml(const std::filesystem::path& path)
{
  Soup s;
  Polygon_list list;
  EXPECT_TRUE(read_ply(path, s.points, list)) << path;
  for (std::size_t i = 0; i < list.size(); ++i) s.polygons.emplace_back(list[i], list[i] + list.size_of(i));
  return s;
}

void expect_same(const Soup& a, const Soup& b)
{
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].x(), b.points[i].x()) << i;  // bit for bit: the same conversions
    EXPECT_EQ(a.points[i].y(), b.points[i].y()) << i;
    EXPECT_EQ(a.points[i].z(), b.points[i].z()) << i;
  }
  EXPECT_EQ(a.polygons, b.polygons);
}

// Five vertices (double x y z among a float normal and a colour), a triangle,
// a quad and a triangle with a negative index, each face with a flag and
// texture coordinates; an element of edges between them.
std::string rich_file(bool big_endian, std::string& header)
{
  header = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
           " 1.0\ncomment made by the test\nelement vertex 5\nproperty float nx\nproperty double x\n"
           "property double y\nproperty uchar red\nproperty double z\nelement edge 2\nproperty int vertex1\n"
           "property int vertex2\nelement face 3\nproperty uchar flag\nproperty list ushort int vertex_indices\n"
           "property list uchar float texcoord\nend_header\n";
  Body b(big_endian);
  const double xyz[5][3] = {{0, 0, 0}, {1.5, 0, 0}, {1.5, 2.25, 0}, {0, 2.25, 1e-7}, {-3.125, 1, 7}};
  for (int i = 0; i < 5; ++i) b.put(float(i)).put(xyz[i][0]).put(xyz[i][1]).put(std::uint8_t(200)).put(xyz[i][2]);
  b.put(std::int32_t(0)).put(std::int32_t(1)).put(std::int32_t(2)).put(std::int32_t(3));
  b.put(std::uint8_t(1)).put(std::uint16_t(3)).put(std::int32_t(0)).put(std::int32_t(1)).put(std::int32_t(2));
  b.put(std::uint8_t(2)).put(0.5f).put(0.25f);
  b.put(std::uint8_t(0)).put(std::uint16_t(4)).put(std::int32_t(0)).put(std::int32_t(2)).put(std::int32_t(3));
  b.put(std::int32_t(4)).put(std::uint8_t(0));
  b.put(std::uint8_t(7)).put(std::uint16_t(3)).put(std::int32_t(4)).put(std::int32_t(-2)).put(std::int32_t(1));
  b.put(std::uint8_t(4)).put(1.f).put(2.f).put(3.f).put(4.f);
  return b.bytes();
}

} // namespace

TEST(Ply_reader, ReadsWhatCgalReadsInBothByteOrders)
{
  Scratch_dir dir;
  for (const bool big : {false, true}) {
    std::string header;
    const std::string body = rich_file(big, header);
    const std::filesystem::path path = dir.path() / (big ? "big.ply" : "little.ply");
    write(path, header, body);
    const Soup mine = by_sml(path);
    expect_same(mine, by_cgal(path));
    ASSERT_EQ(mine.polygons.size(), 3u);
    EXPECT_EQ(mine.polygons[1].size(), 4u);
    EXPECT_EQ(mine.polygons[2][1], std::size_t(std::int32_t(-2)));  // as CGAL converts it: refused downstream
    EXPECT_EQ(mine.points[4].x(), -3.125);
  }
}

TEST(Ply_reader, FloatCoordinatesUnsignedIndicesAndSeveralVertexElements)
{
  Scratch_dir dir;
  const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                             "property float y\nproperty float z\nelement vertices 2\nproperty float z\n"
                             "property float y\nproperty float x\nelement face 2\n"
                             "property list uint8 uint32 vertex_index\nend_header\n";
  Body b(false);
  b.put(0.1f).put(0.2f).put(0.3f).put(1.1f).put(1.2f).put(1.3f);
  b.put(2.3f).put(2.2f).put(2.1f).put(3.3f).put(3.2f).put(3.1f);
  b.put(std::uint8_t(3)).put(std::uint32_t(0)).put(std::uint32_t(1)).put(std::uint32_t(2));
  b.put(std::uint8_t(3)).put(std::uint32_t(3)).put(std::uint32_t(2)).put(std::uint32_t(1));
  write(dir.path() / "m.ply", header, b.bytes());
  const Soup mine = by_sml(dir.path() / "m.ply");
  expect_same(mine, by_cgal(dir.path() / "m.ply"));
  ASSERT_EQ(mine.points.size(), 4u);
  EXPECT_EQ(mine.points[2].x(), double(2.1f));
}

TEST(Ply_reader, LeavesToCgalWhatItDoesNotRead)
{
  Scratch_dir dir;
  std::vector<Point_3> points{Point_3(9, 9, 9)};
  Polygon_list polygons;
  polygons.append({{7}});
  // Indices of a type CGAL does not read (int16), and faces without indices.
  for (const std::string faces : {"property list uchar short vertex_indices\n", "property int flag\n"}) {
    const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 0\n" + faces + "end_header\n";
    write(dir.path() / "b.ply", header, "");
    EXPECT_FALSE(read_ply(dir.path() / "b.ply", points, polygons)) << faces;
  }
  // Untouched.
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].x(), 9.0);
  ASSERT_EQ(polygons.size(), 1u);
  EXPECT_EQ(polygons.indices, (std::vector<std::size_t>{7}));
}

TEST(Ply_reader, ShortBodiesAndNegativeCountsAreMalformed)
{
  Scratch_dir dir;
  std::string header;
  const std::string body = rich_file(false, header);
  std::vector<Point_3> points;
  Polygon_list polygons;
  // Cut anywhere: within the vertices (fixed-size items), the edges, the faces (lists).
  for (const std::size_t keep : {std::size_t(0), std::size_t(7), std::size_t(100), std::size_t(140),
                                 body.size() - 20, body.size() - 1}) {
    write(dir.path() / "cut.ply", header, body.substr(0, keep));
    try {
      read_ply(dir.path() / "cut.ply", points, polygons);
      ADD_FAILURE() << "a body of " << keep << " bytes was read";
    } catch (const sml::Input_error& e) {
      EXPECT_NE(std::string(e.what()).find("malformed or truncated"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cut.ply"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(points.empty());
  const std::string negative = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 1\n"
                               "property list char int vertex_indices\nend_header\n";
  write(dir.path() / "neg.ply", negative, Body(false).put(std::int8_t(-1)).bytes());
  try {
    read_ply(dir.path() / "neg.ply", points, polygons);
    ADD_FAILURE() << "a negative count was read";
  } catch (const sml::Input_error& e) {
    EXPECT_NE(std::string(e.what()).find("negative count"), std::string::npos) << e.what();
  }
}

TEST(Ply_reader, AsciiReadsWhatCgalReads)
{
  Scratch_dir dir;
  const std::string text =
    "ply\nformat ascii 1.0\ncomment by the test\nelement vertex 4\nproperty float nx\nproperty double x\n"
    "property double y\nproperty uchar red\nproperty double z\nelement face 3\nproperty uchar flag\n"
    "property list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
    "0.5 0 0 200 0\n1 1.5 0 200 0\n2 1.5 2.25 7 1e-7\n3 -3.125 1 0 7\n"
    "1 3 0 1 2 2 0.5 0.25\n0 4 0 2 3 1 0\n7 3 3 -2 1 4 1 2 3 4\n";
  sml_test::write_text(dir.path() / "a.ply", text);
  const Soup mine = by_sml(dir.path() / "a.ply");
  expect_same(mine, by_cgal(dir.path() / "a.ply"));
  ASSERT_EQ(mine.polygons.size(), 3u);
  EXPECT_EQ(mine.points[2].z(), 1e-7);
  // CRLF line ends, several values to a line: the same.
  std::string crlf;
  for (const char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  sml_test::write_text(dir.path() / "crlf.ply", crlf);
  expect_same(by_sml(dir.path() / "crlf.ply"), mine);
}

TEST(Ply_reader, AsciiListsLongerThanTheFileAndWordsAreMalformed)
{
  Scratch_dir dir;
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n";
  std::vector<Point_3> points;
  Polygon_list polygons;
  const std::pair<const char*, const char*> cases[] = {
    {"2000000000 0 1 2\n", "more than the rest of the file holds"},  // CGAL allocated 8 GB for it
    {"3 0 1\n", "the file ends before property vertex_indices"},
    {"3 0 one 2\n", "'one', expected an integer"},
    {"-3 0 1 2\n", "expected an integer from 0"},
    {"3 0 1 4000000000\n", "expected an integer from -2147483648 to 2147483647"}};
  for (const auto& [body, what] : cases) {
    sml_test::write_text(dir.path() / "bad.ply", header + body);
    try {
      read_ply(dir.path() / "bad.ply", points, polygons);
      ADD_FAILURE() << body << " was read";
    } catch (const sml::Input_error& e) {
      EXPECT_NE(std::string(e.what()).find("malformed or truncated ASCII PLY body: element 'face' item 0 of 1"),
                std::string::npos)
        << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  sml_test::write_text(dir.path() / "word.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                                "property float y\nproperty float z\nelement face 0\n"
                                                "property list uchar int vertex_indices\nend_header\n0 zero 0\n");
  try {
    read_ply(dir.path() / "word.ply", points, polygons);
    ADD_FAILURE() << "a word was read as a coordinate";
  } catch (const sml::Input_error& e) {
    EXPECT_NE(std::string(e.what()).find("element 'vertex' item 0 of 1: property y: 'zero', expected a number"),
              std::string::npos)
      << e.what();
  }
  EXPECT_TRUE(points.empty());
}

} // namespace sml_ply_reader_test
