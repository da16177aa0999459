// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_CRS_H
#define SML_IO_CRS_H

/// \file crs.h
/// The coordinate reference system of a scene: `crs.txt` in the scene folder
/// (doc/scene_format.md), carried into the LAS and glTF / 3D Tiles outputs.
/// sml does not transform coordinates between systems (there is no PROJ
/// dependency): it keeps the definition and writes it where the formats have
/// a place for it.

#include <filesystem>
#include <optional>
#include <string>

namespace sml {

/// A CRS as the scene gives it: OGC WKT (WKT1 or WKT2, kept verbatim) or an
/// EPSG code (`EPSG:32632`).
struct Coordinate_reference_system
{
  /// The file's text without leading and trailing white space: the WKT, or
  /// `EPSG:<code>` (the prefix in capitals).
  std::string definition;
  /// The code when the file holds `EPSG:<code>`; 0 when it holds WKT.
  int epsg = 0;
  /// The file it was read from (for messages and reports).
  std::filesystem::path source;

  bool is_epsg_code() const { return epsg > 0; }
  /// OGC WKT for formats that need WKT (the LAS WKT VLR): the definition when it
  /// is WKT; for an EPSG code, the minimal WKT1 `PROJCS["EPSG:<code>",AUTHORITY["EPSG","<code>"]]`,
  /// which names the system by its authority only (without PROJ's database sml
  /// cannot expand a code into its datum and projection; readers that resolve
  /// the AUTHORITY node recover it). PROJCS because a scene's mesh is metric: a
  /// geographic CRS (degrees) cannot be a mesh's. For a complete definition,
  /// put the WKT itself into crs.txt.
  std::string wkt() const;
};

/// Reads a CRS file: one OGC WKT definition (a WKT keyword such as `PROJCS`,
/// `COMPD_CS`, `PROJCRS`, `COMPOUNDCRS` followed by a bracketed, balanced body),
/// or `EPSG:<code>` (case-insensitive, code 1..999999999); `#` lines before
/// an EPSG code are comments.
/// \throws Input_error naming the file when it is missing, unreadable, empty, or
///         neither WKT nor an EPSG code
Coordinate_reference_system read_crs(const std::filesystem::path& path);

/// The CRS of the scene folder `folder`: its `crs.txt` if there is one, else nothing.
/// \throws Input_error as read_crs() when `crs.txt` exists but is not a CRS
///         (a directory, unreadable, empty, malformed)
std::optional<Coordinate_reference_system> read_scene_crs(const std::filesystem::path& folder);

} // namespace sml

#endif // SML_IO_CRS_H
