// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_PLY_FORMAT_H
#define SML_IO_PLY_FORMAT_H

// The PLY header, parsed once, so that readers can walk the body element by
// element and pick properties by name (the face "label" of labeled.ply, the
// vertices and faces of a binary mesh).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sml {
namespace internal {

enum class Ply_type { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct Ply_property
{
  std::string name;
  Ply_type type = Ply_type::int32;
  bool is_list = false;
  Ply_type count_type = Ply_type::uint8; ///< for lists
};

struct Ply_element
{
  std::string name;
  std::size_t count = 0;
  std::vector<Ply_property> properties;

  /// Index of the property called `name`, or -1.
  int find(std::string_view name) const;
  /// Bytes per element in a binary file, or 0 if it has a list property.
  std::size_t fixed_size() const;
};

enum class Ply_encoding { ascii, binary_little_endian, binary_big_endian };

struct Ply_header
{
  Ply_encoding encoding = Ply_encoding::ascii;
  std::vector<Ply_element> elements;
  std::vector<std::string> comments;
  std::size_t body_offset = 0;  ///< byte offset of the body in the file
  std::size_t header_lines = 0; ///< lines of the header (ASCII bodies start on line header_lines + 1)

  /// Index of the element called `name`, or -1.
  int find(std::string_view name) const;
};

std::size_t ply_type_size(Ply_type t);

/// Parses the header at the start of `bytes`.
/// \throws Input_error naming `path` and the header line that is wrong.
Ply_header parse_ply_header(const std::filesystem::path& path, std::string_view bytes);

/// Reads a scalar of type `t` at `p` (little-endian) as a double / integer.
double read_ply_scalar(const unsigned char* p, Ply_type t);
long long read_ply_integer(const unsigned char* p, Ply_type t);

} // namespace internal
} // namespace sml

#endif // SML_IO_PLY_FORMAT_H
