// SPDX-License-Identifier: GPL-3.0-or-later
// classes.txt: "<index> <name> <r> <g> <b> [orientation]", '#' starts a comment.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include "io/text_parsing.h"

#include <set>
#include <sstream>

namespace sml {

namespace {

const char* orientation_name(Class_orientation o)
{
  switch (o) {
  case Class_orientation::none: return "none";
  case Class_orientation::up: return "up";
  case Class_orientation::down: return "down";
  case Class_orientation::horizontal: return "horizontal";
  }
  return "none";
}

bool parse_orientation(std::string_view s, Class_orientation& o)
{
  for (Class_orientation c : {Class_orientation::none, Class_orientation::up, Class_orientation::down,
                              Class_orientation::horizontal})
    if (s == orientation_name(c)) {
      o = c;
      return true;
    }
  return false;
}

} // namespace

std::vector<Class_info> read_classes(const std::filesystem::path& path)
{
  internal::Text_lines lines(path);
  std::vector<Class_info> classes;
  std::set<std::string, std::less<>> names;
  std::vector<std::string_view> tok;
  std::string_view line;
  const char* expected = "expected '<index> <name> <r> <g> <b> [up|down|horizontal|none]'";
  while (lines.next(line)) {
    internal::split_whitespace(internal::strip_comment(line), tok);
    if (tok.empty()) continue;
    const std::size_t ln = lines.line_number();
    if (tok.size() != 5 && tok.size() != 6)
      throw Input_error(path, ln, std::string(expected) + ", found " + std::to_string(tok.size()) + " fields");
    Class_info info;
    if (!internal::parse_int(tok[0], info.index))
      throw Input_error(path, ln, "field index: expected an integer, found " + internal::quoted(tok[0]));
    if (info.index != static_cast<int>(classes.size()))
      throw Input_error(path, ln, "field index: expected " + std::to_string(classes.size()) +
                                    " (indices are 0..C-1 in order, without gaps or duplicates), found " +
                                    std::to_string(info.index));
    info.name = std::string(tok[1]);
    if (!names.insert(info.name).second)
      throw Input_error(path, ln, "field name: duplicate class name " + internal::quoted(tok[1]));
    static const char* channel[3] = {"r", "g", "b"};
    for (int k = 0; k < 3; ++k) {
      int v = 0;
      if (!internal::parse_int(tok[2 + k], v) || v < 0 || v > 255)
        throw Input_error(path, ln, std::string("field ") + channel[k] + ": expected an integer 0..255, found " +
                                      internal::quoted(tok[2 + k]));
      info.rgb[k] = static_cast<std::uint8_t>(v);
    }
    if (tok.size() == 6) {
      Class_orientation o;
      if (!parse_orientation(tok[5], o))
        throw Input_error(path, ln, "field orientation: expected up, down, horizontal or none, found " +
                                      internal::quoted(tok[5]));
      info.orientation = o;
    }
    classes.push_back(std::move(info));
  }
  if (classes.empty()) throw Input_error(path, "no class defined; " + std::string(expected) + " on each line");
  if (classes.size() > 255)
    throw Input_error(path, "too many classes (" + std::to_string(classes.size()) +
                              "): at most 255, label images reserve 255 for unknown");
  return classes;
}

void write_classes(const std::filesystem::path& path, const std::vector<Class_info>& classes)
{
  std::ostringstream out;
  out << "# index name r g b [orientation]\n";
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const Class_info& c = classes[i];
    if (c.index != static_cast<int>(i))
      throw std::invalid_argument("write_classes: class " + std::to_string(i) + " has index " +
                                  std::to_string(c.index));
    if (c.name.empty() || c.name.find_first_of(" \t\n\r#") != std::string::npos)
      throw std::invalid_argument("write_classes: class name '" + c.name + "' is empty or has blanks or '#'");
    out << c.index << ' ' << c.name << ' ' << int(c.rgb[0]) << ' ' << int(c.rgb[1]) << ' ' << int(c.rgb[2]);
    if (c.orientation) out << ' ' << orientation_name(*c.orientation);
    out << '\n';
  }
  write_file_atomically(path, out.str());
}

} // namespace sml
