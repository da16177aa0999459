// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/ply_format.h"

#include "io/text_parsing.h"

#include <sml/error.h>

#include <cstring>

namespace sml {
namespace internal {

namespace {

bool parse_ply_type(std::string_view s, Ply_type& t)
{
  struct Name { const char* a; const char* b; Ply_type t; };
  static const Name names[] = {
    {"char", "int8", Ply_type::int8},       {"uchar", "uint8", Ply_type::uint8},
    {"short", "int16", Ply_type::int16},    {"ushort", "uint16", Ply_type::uint16},
    {"int", "int32", Ply_type::int32},      {"uint", "uint32", Ply_type::uint32},
    {"float", "float32", Ply_type::float32}, {"double", "float64", Ply_type::float64}};
  for (const Name& n : names)
    if (s == n.a || s == n.b) {
      t = n.t;
      return true;
    }
  return false;
}

template <typename T>
T load(const unsigned char* p)
{
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

} // namespace

std::size_t ply_type_size(Ply_type t)
{
  switch (t) {
  case Ply_type::int8:
  case Ply_type::uint8: return 1;
  case Ply_type::int16:
  case Ply_type::uint16: return 2;
  case Ply_type::int32:
  case Ply_type::uint32:
  case Ply_type::float32: return 4;
  case Ply_type::float64: return 8;
  }
  return 0;
}

int Ply_element::find(std::string_view n) const
{
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == n) return static_cast<int>(i);
  return -1;
}

std::size_t Ply_element::fixed_size() const
{
  std::size_t size = 0;
  for (const Ply_property& p : properties) {
    if (p.is_list) return 0;
    size += ply_type_size(p.type);
  }
  return size;
}

int Ply_header::find(std::string_view n) const
{
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == n) return static_cast<int>(i);
  return -1;
}

Ply_header parse_ply_header(const std::filesystem::path& path, std::string_view bytes)
{
  Ply_header header;
  std::size_t pos = 0, line_no = 0;
  bool have_format = false;
  std::vector<std::string_view> tok;
  for (;;) {
    if (pos >= bytes.size()) throw Input_error(path, line_no, "PLY header: missing 'end_header'");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) throw Input_error(path, line_no + 1, "PLY header: missing 'end_header'");
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    ++line_no;
    if (line_no == 1) {
      if (line != "ply") throw Input_error(path, 1, "not a PLY file: expected 'ply' on the first line");
      continue;
    }
    split_whitespace(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") {
      if (tok[0] == "comment") header.comments.emplace_back(trim(line.substr(7)));
      continue;
    }
    if (tok[0] == "end_header") break;
    if (tok[0] == "format") {
      if (tok.size() != 3 || tok[2] != "1.0")
        throw Input_error(path, line_no, "PLY header: expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii") header.encoding = Ply_encoding::ascii;
      else if (tok[1] == "binary_little_endian") header.encoding = Ply_encoding::binary_little_endian;
      else if (tok[1] == "binary_big_endian") header.encoding = Ply_encoding::binary_big_endian;
      else
        throw Input_error(path, line_no, "PLY header: unknown format " + quoted(tok[1]) +
                                           ", expected ascii, binary_little_endian or binary_big_endian");
      have_format = true;
      continue;
    }
    if (tok[0] == "element") {
      long long count = 0;
      if (tok.size() != 3 || !parse_long(tok[2], count) || count < 0)
        throw Input_error(path, line_no, "PLY header: expected 'element <name> <count>'");
      Ply_element e;
      e.name = std::string(tok[1]);
      e.count = static_cast<std::size_t>(count);
      header.elements.push_back(std::move(e));
      continue;
    }
    if (tok[0] == "property") {
      if (header.elements.empty())
        throw Input_error(path, line_no, "PLY header: 'property' before any 'element'");
      Ply_property p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!parse_ply_type(tok[2], p.count_type) || !parse_ply_type(tok[3], p.type))
          throw Input_error(path, line_no, "PLY header: unknown type in 'property list <count type> <type> <name>'");
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        if (!parse_ply_type(tok[1], p.type))
          throw Input_error(path, line_no, "PLY header: unknown property type " + quoted(tok[1]));
        p.name = std::string(tok[2]);
      } else {
        throw Input_error(path, line_no, "PLY header: expected 'property <type> <name>' or "
                                         "'property list <count type> <type> <name>'");
      }
      header.elements.back().properties.push_back(std::move(p));
      continue;
    }
    throw Input_error(path, line_no, "PLY header: unexpected keyword " + quoted(tok[0]));
  }
  if (!have_format) throw Input_error(path, line_no, "PLY header: no 'format' line");
  header.body_offset = pos;
  header.header_lines = line_no;
  return header;
}

namespace {
/// The value of type `t` at `p`, converted to T (floats truncated for integers).
template <typename T>
T read_ply_value(const unsigned char* p, Ply_type t)
{
  switch (t) {
  case Ply_type::int8: return static_cast<T>(load<std::int8_t>(p));
  case Ply_type::uint8: return static_cast<T>(load<std::uint8_t>(p));
  case Ply_type::int16: return static_cast<T>(load<std::int16_t>(p));
  case Ply_type::uint16: return static_cast<T>(load<std::uint16_t>(p));
  case Ply_type::int32: return static_cast<T>(load<std::int32_t>(p));
  case Ply_type::uint32: return static_cast<T>(load<std::uint32_t>(p));
  case Ply_type::float32: return static_cast<T>(load<float>(p));
  case Ply_type::float64: return static_cast<T>(load<double>(p));
  }
  return T(0);
}
} // namespace

double read_ply_scalar(const unsigned char* p, Ply_type t) { return read_ply_value<double>(p, t); }

long long read_ply_integer(const unsigned char* p, Ply_type t) { return read_ply_value<long long>(p, t); }

} // namespace internal
} // namespace sml
