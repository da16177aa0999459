// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_LAS_WRITER_H
#define SML_IO_LAS_WRITER_H

/// \file las_writer.h
/// Classified point clouds: LAS 1.4 (ASPRS LAS Specification 1.4 R15), point
/// data record format 6, or 7 with colours, and the ASPRS classification codes
/// of the scene's classes.
///
/// Written by sml itself: Debian 12 packages no LAS 1.4 library (no liblas-dev,
/// no PDAL, no LASzip in bookworm: `apt-cache policy liblas-dev libpdal-dev`
/// finds no candidate), and the format is a fixed little-endian layout.

#include <sml/io/crs.h>
#include <sml/scene.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sml {

/// ASPRS class 1, "Unclassified": points no facet is near, facets without a label,
/// and classes no rule names.
constexpr std::uint8_t asprs_unclassified = 1;

/// The default ASPRS code of a class name, compared without case and with
/// ' ', '-' and '_' alike: ground, terrain 2; low vegetation 3; medium
/// vegetation 4; high vegetation, vegetation, tree 5; building, wall, roof,
/// facade 6; water 9; road 11; unclassified and every other name 1.
std::uint8_t default_asprs_code(const std::string& class_name);

/// The ASPRS code of each class (indexed by Class_info::index's position in
/// `classes`): default_asprs_code() of its name, unless `class_map_file` (may
/// be empty: no file) names it. The file has one `NAME CODE` line per class
/// (NAME may contain spaces: the code is the last word; `#` starts a comment),
/// CODE an integer 0..255.
/// \throws Input_error naming the file and the line for a class the scene does
///         not have, a class named twice, a code that is not an integer 0..255
std::vector<std::uint8_t> asprs_class_codes(const std::vector<Class_info>& classes,
                                            const std::filesystem::path& class_map_file = {});

/// Scale and offset of the LAS coordinates: X = offset + scale * integer.
struct Las_quantization
{
  Eigen::Vector3d scale{1e-4, 1e-4, 1e-4};
  Eigen::Vector3d offset{0, 0, 0};
};

/// The quantization for points within [min, max]: per axis, the offset is the
/// centre of the bounds rounded to whole units, and the scale 0.0001 (0.1 mm)
/// unless the half extent does not fit into int32 at that scale (over 214 km),
/// then the smallest power of ten that fits. Coordinates are then kept to half
/// the scale (0.05 mm).
Las_quantization las_quantization(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

/// What write_las writes besides the points.
struct Las_write_options
{
  /// Written as the OGC coordinate system WKT VLR (user "LASF_Projection",
  /// record 2112; Coordinate_reference_system::wkt()), and the header's global
  /// encoding WKT bit (4) is set. Without it, neither.
  std::optional<Coordinate_reference_system> crs;
  /// The header's "Generating Software" (at most 31 characters kept).
  std::string generating_software = "sml";
  /// File creation day of year (1..366) and year; 0: today (UTC), or the date
  /// of SOURCE_DATE_EPOCH when that is set, for reproducible files.
  int creation_day = 0, creation_year = 0;
};

/// Writes a LAS 1.4 file, atomically: the 375-byte header, the WKT VLR when a
/// CRS is given, then one record per point, in order: point data record format
/// 6 (30 bytes), or 7 (36 bytes, RGB scaled to 16 bits by 257) when `colors`
/// is not empty. Every point is return 1 of 1, intensity 0, GPS time 0, with
/// classification `classification[i]`. The legacy point counts are 0 (as
/// the specification requires for formats 6-10), the 64-bit counts are set
/// (all points by return 1). Bounds are those of the quantized coordinates.
/// \param points the points in the coordinates to be written (not recentred)
/// \throws std::invalid_argument if the sizes differ; Output_error when the file cannot be written
void write_las(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
               const std::vector<std::uint8_t>& classification,
               const std::vector<std::array<std::uint8_t, 3>>& colors, const Las_write_options& options = {});

} // namespace sml

#endif // SML_IO_LAS_WRITER_H
