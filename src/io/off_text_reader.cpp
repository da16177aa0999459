// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/off_text_reader.h"

#include "io/text_parsing.h"

#include <sml/error.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace sml {
namespace internal {

namespace {

/// Strips a '\r' and a '#' comment; true when a token remains.
bool data_of(std::string& line)
{
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::size_t hash = line.find('#');
  if (hash != std::string::npos) line.resize(hash);
  return line.find_first_not_of(" \t") != std::string::npos;
}

std::string excerpt(const std::string& line)
{
  const std::size_t first = line.find_first_not_of(" \t");
  return internal::quoted(line.substr(first == std::string::npos ? 0 : first, 40));
}

} // namespace

void read_text_off(const std::filesystem::path& path, std::vector<Point_3>& points,
                   std::vector<std::vector<std::size_t>>& polygons)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path, "cannot be opened");
  std::string line;
  std::size_t number = 0;
  std::vector<std::string> header;   // the keyword and the three counts
  std::vector<std::size_t> header_line;
  while (header.size() < 4 && std::getline(in, line)) {
    ++number;
    if (!data_of(line)) continue;
    std::istringstream words(line);
    for (std::string w; header.size() < 4 && words >> w;) {
      header.push_back(w);
      header_line.push_back(number);
      if (header.size() == 2 && w == "BINARY")
        throw Input_error(path, number, "binary OFF is not supported (CGAL's reader of it is not safe on corrupted "
                                        "input); expected a text OFF, or a PLY (binary PLY is read)");
    }
  }
  if (header.empty()) throw Input_error(path, "empty file, expected an OFF mesh");
  const std::string& keyword = header[0];
  std::string k = keyword;
  for (const char* prefix : {"ST", "C", "N", "4", "n"})
    if (k.rfind(prefix, 0) == 0) {
      if (*prefix == '4' || *prefix == 'n')
        throw Input_error(path, header_line[0], internal::quoted(keyword.substr(0, 24)) +
                                                  ": 4D and n-dimensional OFF are not supported, expected a 3D "
                                                  "[ST][C][N]OFF");
      k.erase(0, std::char_traits<char>::length(prefix));
    }
  if (k != "OFF")
    throw Input_error(path, header_line[0],
                      "expected an OFF header keyword ([ST][C][N]OFF), found " + internal::quoted(keyword.substr(0, 24)));
  if (header.size() < 4) throw Input_error(path, number, "expected the vertex, face and edge counts after " + keyword);
  std::size_t counts[3];
  for (int i = 0; i < 3; ++i) {
    const std::string& w = header[std::size_t(i) + 1];
    if (w.empty() || w.size() > 18 || w.find_first_not_of("0123456789") != std::string::npos)
      throw Input_error(path, header_line[std::size_t(i) + 1],
                        std::string("field ") + (i == 0 ? "vertex" : i == 1 ? "face" : "edge") +
                          " count: expected a whole number, found " + internal::quoted(w.substr(0, 24)));
    counts[i] = std::stoull(w);
  }
  const std::size_t nv = counts[0], nf = counts[1];
  // A vertex is at least three numbers with separators (6 bytes), a face at least 4.
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && (nv > bytes / 6 || nf > bytes / 4))
    throw Input_error(path, header_line[1],
                      "the counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) +
                        " faces) are more than a file of " + std::to_string(bytes) + " bytes can hold");

  points.clear();
  polygons.clear();
  points.reserve(nv);
  polygons.reserve(nf);
  while (polygons.size() < nf || points.size() < nv) {
    if (!std::getline(in, line))
      throw Input_error(path, number,
                        "the header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                          " faces, but the file ends after " + std::to_string(points.size()) + " vertices and " +
                          std::to_string(polygons.size()) + " faces");
    ++number;
    if (!data_of(line)) continue;
    const char* q = line.c_str();
    char* end = nullptr;
    if (points.size() < nv) {
      double xyz[3];
      for (double& c : xyz) {
        c = std::strtod(q, &end);
        if (end == q)
          throw Input_error(path, number, "vertex " + std::to_string(points.size()) +
                                            ": expected three coordinates, found " + excerpt(line));
        q = end;
      }
      points.emplace_back(xyz[0], xyz[1], xyz[2]);   // finiteness is checked by the caller
      continue;
    }
    const std::string face = "face " + std::to_string(polygons.size());
    auto bad = [&](const std::string& what) {
      throw Input_error(path, number, face + ": " + what + ", in " + excerpt(line));
    };
    const double n = std::strtod(q, &end);
    if (end == q || !(n >= 0.0 && n == std::floor(n) && n <= 1e9))
      bad("expected a vertex count N followed by N vertex indices");
    q = end;
    std::vector<std::size_t> polygon;
    polygon.reserve(std::min(std::size_t(n), line.size()));   // n indices need 2n - 1 characters
    for (std::size_t i = 0; i < std::size_t(n); ++i) {
      const double v = std::strtod(q, &end);
      if (end == q) bad("expected " + std::to_string(std::size_t(n)) + " vertex indices after the count");
      if (!(v >= 0.0 && v == std::floor(v) && v < double(nv))) {
        const std::string token(static_cast<const char*>(q), static_cast<const char*>(end));
        bad("vertex index " + internal::quoted(token.substr(token.find_first_not_of(" \t"), 24)) +
            " is not a whole number in [0, " + std::to_string(nv) + ")");
      }
      polygon.push_back(std::size_t(v));
      q = end;
    }
    polygons.push_back(std::move(polygon));
  }
}

} // namespace internal
} // namespace sml
