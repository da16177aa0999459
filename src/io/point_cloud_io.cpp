// SPDX-License-Identifier: GPL-3.0-or-later
// Point clouds for sml transfer: COLMAP points3D.txt / points3D.bin, PLY (CGAL::Point_set_3).
#include <sml/error.h>
#include <sml/io/point_cloud_io.h>
#include <sml/mesh.h>

#include "io/text_parsing.h"

#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>

#include <cmath>
#include <cstring>
#include <fstream>

namespace sml {

namespace {

bool is_file(const std::filesystem::path& p)
{
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

/// The bytes of `bytes` from `pos`, with the offset and the point named on a short read.
class Byte_reader
{
public:
  Byte_reader(const std::filesystem::path& path, const std::string& bytes) : m_path(path), m_bytes(bytes) {}

  template <typename T>
  T read(const char* field, std::uint64_t point)
  {
    T value;
    if (m_bytes.size() - m_pos < sizeof(T))
      throw Input_error(m_path, "truncated at byte " + std::to_string(m_pos) + " in point record " +
                                  std::to_string(point) + ", field " + field + " (file of " +
                                  std::to_string(m_bytes.size()) + " bytes)");
    std::memcpy(&value, m_bytes.data() + m_pos, sizeof(T));
    m_pos += sizeof(T);
    return value;
  }
  std::size_t position() const { return m_pos; }
  std::size_t remaining() const { return m_bytes.size() - m_pos; }
  void skip(std::size_t n) { m_pos += n; }

private:
  const std::filesystem::path& m_path;
  const std::string& m_bytes;
  std::size_t m_pos = 0;
};

/// The first bytes of `path`; names a missing file, a directory, an unreadable one.
std::string first_bytes(const std::filesystem::path& path, std::size_t n)
{
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Input_error(path, "missing");
  if (std::filesystem::is_directory(path, ec)) throw Input_error(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path, "cannot be opened for reading");
  std::string head(n, '\0');
  in.read(head.data(), std::streamsize(n));
  head.resize(std::size_t(in.gcount()));
  return head;
}

} // namespace

Point_cloud read_colmap_points3d_text(const std::filesystem::path& path)
{
  internal::Text_lines lines(path);
  Point_cloud cloud;
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.next(line)) {
    const std::string_view content = internal::trim(internal::strip_comment(line));
    if (content.empty()) continue;
    internal::split_whitespace(content, tok);
    if (tok.size() < 8 || (tok.size() - 8) % 2 != 0)
      throw Input_error(path, lines.line_number(),
                        "expected POINT3D_ID X Y Z R G B ERROR followed by (IMAGE_ID POINT2D_IDX) pairs, found " +
                          std::to_string(tok.size()) + " values");
    long long id = 0;
    if (!internal::parse_long(tok[0], id) || id < 0)
      throw Input_error(path, lines.line_number(), "POINT3D_ID: expected a non-negative integer, found " +
                                                     internal::quoted(tok[0]));
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k)
      if (!internal::parse_double(tok[1 + k], p[k]))
        throw Input_error(path, lines.line_number(), std::string("field ") + "XYZ"[k] +
                                                       ": expected a finite number, found " + internal::quoted(tok[1 + k]));
    std::array<std::uint8_t, 3> rgb;
    for (int k = 0; k < 3; ++k) {
      int v = 0;
      if (!internal::parse_int(tok[4 + k], v) || v < 0 || v > 255)
        throw Input_error(path, lines.line_number(), std::string("field ") + "RGB"[k] +
                                                       ": expected an integer 0..255, found " + internal::quoted(tok[4 + k]));
      rgb[k] = std::uint8_t(v);
    }
    double error = 0;
    if (!internal::parse_double(tok[7], error))
      throw Input_error(path, lines.line_number(), "field ERROR: expected a finite number, found " + internal::quoted(tok[7]));
    cloud.points.push_back(p);
    cloud.colors.push_back(rgb);
  }
  return cloud;
}

Point_cloud read_colmap_points3d_binary(const std::filesystem::path& path)
{
  const std::string bytes = internal::read_whole_file(path);
  Byte_reader in(path, bytes);
  const std::uint64_t count = in.read<std::uint64_t>("num_points3D", 0);
  // Each record has at least 43 bytes (id, xyz, rgb, error, track length).
  constexpr std::uint64_t min_record = 8 + 24 + 3 + 8 + 8;
  if (count > in.remaining() / min_record)
    throw Input_error(path, "header says " + std::to_string(count) + " points, but the file of " +
                              std::to_string(bytes.size()) + " bytes holds at most " +
                              std::to_string(in.remaining() / min_record) + " (not a COLMAP points3D.bin?)");
  Point_cloud cloud;
  cloud.points.reserve(count);
  cloud.colors.reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    in.read<std::uint64_t>("point3D_id", i);
    Eigen::Vector3d p;
    const std::size_t at = in.position();
    p.x() = in.read<double>("x", i);
    p.y() = in.read<double>("y", i);
    p.z() = in.read<double>("z", i);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Input_error(path, "byte " + std::to_string(at) + ", point record " + std::to_string(i) +
                                ", field xyz: not a finite number");
    std::array<std::uint8_t, 3> rgb;
    rgb[0] = in.read<std::uint8_t>("r", i);
    rgb[1] = in.read<std::uint8_t>("g", i);
    rgb[2] = in.read<std::uint8_t>("b", i);
    in.read<double>("error", i);
    const std::size_t track_at = in.position();
    const std::uint64_t track = in.read<std::uint64_t>("track_length", i);
    if (track > in.remaining() / 8)
      throw Input_error(path, "byte " + std::to_string(track_at) + ", point record " + std::to_string(i) +
                                ", field track_length: " + std::to_string(track) + " entries do not fit in the " +
                                std::to_string(in.remaining()) + " bytes left (not a COLMAP points3D.bin?)");
    in.skip(std::size_t(track) * 8);
    cloud.points.push_back(p);
    cloud.colors.push_back(rgb);
  }
  if (in.remaining() != 0)
    throw Input_error(path, std::to_string(in.remaining()) + " bytes after the last of the " + std::to_string(count) +
                              " point records (byte " + std::to_string(in.position()) +
                              "): not a COLMAP points3D.bin, or a damaged one");
  return cloud;
}

Point_cloud read_ply_point_cloud(const std::filesystem::path& path)
{
  first_bytes(path, 0);  // names a missing or unreadable file
  CGAL::Point_set_3<Point_3> set;
  set.remove_normal_map();
  std::string comments;
  bool ok = false;
  try {
    ok = CGAL::IO::read_PLY(path.string(), set, comments);
  } catch (const std::exception& e) {
    throw Input_error(path, std::string("not a readable PLY point cloud: ") + e.what());
  }
  if (!ok) throw Input_error(path, "not a readable PLY point cloud (CGAL's PLY reader failed: header or body malformed)");
  Point_cloud cloud;
  cloud.points.reserve(set.size());
  for (const auto& index : set) {
    const Point_3& p = set.point(index);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Input_error(path, "vertex " + std::to_string(cloud.points.size()) + ": x y z not finite");
    cloud.points.emplace_back(p.x(), p.y(), p.z());
  }
  // Colours: uchar (the usual) or ushort (16-bit, kept to its high byte).
  auto colours = [&](auto type_tag, int shift) {
    using T = decltype(type_tag);
    auto r = set.property_map<T>("red"), g = set.property_map<T>("green"), b = set.property_map<T>("blue");
    if (!r.second || !g.second || !b.second) return false;
    cloud.colors.reserve(set.size());
    for (const auto& index : set)
      cloud.colors.push_back({{std::uint8_t(get(r.first, index) >> shift), std::uint8_t(get(g.first, index) >> shift),
                               std::uint8_t(get(b.first, index) >> shift)}});
    return true;
  };
  if (!colours((unsigned char)0, 0)) colours((unsigned short)0, 8);
  return cloud;
}

Point_cloud read_point_cloud(const std::filesystem::path& path)
{
  // The name first for a missing file or a directory, then the content.
  const std::string head = first_bytes(path, 4);
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  Point_cloud cloud;
  if (head.compare(0, 3, "ply") == 0 && (head.size() == 3 || head[3] == '\n' || head[3] == '\r'))
    cloud = read_ply_point_cloud(path);
  else if (ext == ".ply")
    throw Input_error(path, "not a PLY file (it does not start with 'ply'), expected a PLY point cloud");
  else if (ext == ".bin")
    cloud = read_colmap_points3d_binary(path);
  else if (ext == ".txt")
    cloud = read_colmap_points3d_text(path);
  else
    throw Input_error(path, "not a points file: expected a COLMAP points3D.txt or points3D.bin, or a PLY point cloud "
                            "(by its 'ply' header or a .txt, .bin, .ply name)");
  if (cloud.points.empty()) throw Input_error(path, "holds no point, expected at least one");
  return cloud;
}

std::filesystem::path colmap_points3d_path(const std::filesystem::path& sparse_dir)
{
  if (is_file(sparse_dir / "points3D.txt")) return sparse_dir / "points3D.txt";
  if (is_file(sparse_dir / "points3D.bin")) return sparse_dir / "points3D.bin";
  throw Input_error(sparse_dir / "points3D.txt", "missing (and no points3D.bin): give the points with --points");
}

} // namespace sml
