// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_POINT_CLOUD_IO_H
#define SML_IO_POINT_CLOUD_IO_H

/// \file point_cloud_io.h
/// Point clouds that `sml transfer` labels: COLMAP's points3D (text and
/// binary) and PLY point clouds.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace sml {

/// Points in the file's coordinates (not recentred), with their colours when the file has them.
struct Point_cloud
{
  std::vector<Eigen::Vector3d> points;
  /// One RGB per point, or empty when the file has no colours.
  std::vector<std::array<std::uint8_t, 3>> colors;

  std::size_t size() const { return points.size(); }
  bool has_colors() const { return !colors.empty(); }
};

/// COLMAP `points3D.txt`: lines `POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)*`, `#` comments.
/// \throws Input_error naming the file and the line
Point_cloud read_colmap_points3d_text(const std::filesystem::path& path);

/// COLMAP `points3D.bin` (little-endian): uint64 count, then per point uint64
/// id, 3 double, 3 uint8 colour, double error, uint64 track length and that
/// many (int32 image_id, int32 point2D_idx) pairs; the file must end there.
/// \throws Input_error naming the file, the byte offset and the point
Point_cloud read_colmap_points3d_binary(const std::filesystem::path& path);

/// A PLY point cloud (ASCII or binary, read by CGAL's `Point_set_3` PLY
/// reader): the `vertex` element's x y z, and red green blue when present
/// (uchar, or ushort scaled to 8 bits). Other elements (faces) are ignored.
/// \throws Input_error when the file is not a PLY with vertices
Point_cloud read_ply_point_cloud(const std::filesystem::path& path);

/// Dispatches on the content and the name: a file starting with `ply` is a
/// PLY; `*.bin` COLMAP binary; `*.txt` COLMAP text. Anything else is bad input.
/// A file without a single point is bad input too.
/// \throws Input_error
Point_cloud read_point_cloud(const std::filesystem::path& path);

/// The COLMAP points of a model folder: `points3D.txt` if it exists, else
/// `points3D.bin` (as the cameras and images are chosen).
/// \throws Input_error naming both when neither exists
std::filesystem::path colmap_points3d_path(const std::filesystem::path& sparse_dir);

} // namespace sml

#endif // SML_IO_POINT_CLOUD_IO_H
