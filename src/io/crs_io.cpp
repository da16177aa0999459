// SPDX-License-Identifier: GPL-3.0-or-later
// crs.txt: the scene's coordinate reference system (WKT or EPSG:<code>).
#include <sml/error.h>
#include <sml/io/crs.h>

#include "io/text_parsing.h"

#include <cctype>

namespace sml {

namespace {

bool is_upper_identifier(char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }

/// A WKT body: KEYWORD[ ... ] (or parentheses), brackets balanced outside
/// double-quoted strings ("" is a quote inside a string), nothing after the
/// closing bracket. Returns what is wrong, or an empty string.
std::string wkt_problem(std::string_view s)
{
  std::size_t i = 0;
  while (i < s.size() && is_upper_identifier(s[i])) ++i;
  if (i == 0 || !(s[0] >= 'A' && s[0] <= 'Z')) return "expected OGC WKT (PROJCS[...], PROJCRS[...], ...) or EPSG:<code>";
  std::size_t j = i;
  while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
  if (j >= s.size() || (s[j] != '[' && s[j] != '('))
    return "expected OGC WKT (a keyword such as PROJCS followed by '['), or EPSG:<code>; found " +
           internal::quoted(s.substr(0, std::min<std::size_t>(s.size(), 40)));
  int depth = 0;
  bool in_string = false;
  for (std::size_t k = j; k < s.size(); ++k) {
    const char c = s[k];
    if (in_string) {
      if (c == '"') {
        if (k + 1 < s.size() && s[k + 1] == '"') ++k;
        else in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '(') ++depth;
    else if (c == ']' || c == ')') {
      if (--depth == 0) {
        if (!internal::trim(s.substr(k + 1)).empty())
          return "WKT: text after the closing bracket of " + std::string(s.substr(0, i)) + " (one definition expected)";
        return {};
      }
    } else if (c == '\0') return "WKT: contains a NUL byte";
  }
  return in_string ? "WKT: unterminated quoted string" : "WKT: unbalanced brackets (the definition is cut short?)";
}

} // namespace

std::string Coordinate_reference_system::wkt() const
{
  if (!is_epsg_code()) return definition;
  const std::string code = std::to_string(epsg);
  return "PROJCS[\"EPSG:" + code + "\",AUTHORITY[\"EPSG\",\"" + code + "\"]]";
}

Coordinate_reference_system read_crs(const std::filesystem::path& path)
{
  // read_whole_file names a missing file, a directory, an unreadable one.
  std::string text = internal::read_whole_file(path);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  // '#' comment lines (WKT has no line starting with '#').
  std::string body;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    if (internal::trim(line).substr(0, 1) != "#") body.append(line).push_back('\n');
    pos = end + 1;
  }
  const std::string_view trimmed = internal::trim(body);
  std::string definition;
  for (const char c : trimmed)
    if (c != '\r') definition.push_back(c);
  // trim() may stop at \r\n ends; strip once more.
  while (!definition.empty() && std::isspace(static_cast<unsigned char>(definition.back()))) definition.pop_back();
  if (definition.empty()) throw Input_error(path, "empty, expected OGC WKT or EPSG:<code>");

  Coordinate_reference_system crs;
  crs.source = path;
  if (definition.size() > 5 && (definition.compare(0, 5, "EPSG:") == 0 || definition.compare(0, 5, "epsg:") == 0 ||
                                definition.compare(0, 5, "Epsg:") == 0)) {
    long long code = 0;
    if (!internal::parse_long(internal::trim(std::string_view(definition).substr(5)), code) || code <= 0 ||
        code > 999999999)
      throw Input_error(path, "expected EPSG:<code> with a positive integer code, found " + internal::quoted(definition));
    crs.epsg = int(code);
    crs.definition = "EPSG:" + std::to_string(code);
    return crs;
  }
  const std::string problem = wkt_problem(definition);
  if (!problem.empty()) throw Input_error(path, problem);
  crs.definition = definition;
  return crs;
}

std::optional<Coordinate_reference_system> read_scene_crs(const std::filesystem::path& folder)
{
  const std::filesystem::path path = folder / "crs.txt";
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(path, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found) return std::nullopt;
  return read_crs(path);
}

} // namespace sml
