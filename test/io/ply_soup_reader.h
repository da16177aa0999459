// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_IO_PLY_SOUP_READER_H
#define SML_TEST_IO_PLY_SOUP_READER_H

// The vertices and faces of a mesh file as written, without any repair:
// PLY (ASCII or binary little-endian, the element layouts sml and the tests
// write: vertex x y z float|double [other scalars], face vertex_indices
// list [other scalars and lists]) and OBJ ("v" and "f" lines). For comparing
// what sml writes with what it read.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sml_test {

struct Mesh_soup
{
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::int64_t>> faces;
};

namespace internal {

struct Ply_property
{
  std::string name, type, count_type;  // count_type non-empty: a list
};

inline std::size_t ply_type_size(const std::string& t)
{
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  return 8;  // double, float64
}

inline double ply_binary_value(std::istream& in, const std::string& t)
{
  unsigned char b[8] = {0};
  in.read(reinterpret_cast<char*>(b), std::streamsize(ply_type_size(t)));
  if (t == "char" || t == "int8") return double(std::int8_t(b[0]));
  if (t == "uchar" || t == "uint8") return double(b[0]);
  if (t == "short" || t == "int16") { std::int16_t v; std::memcpy(&v, b, 2); return v; }
  if (t == "ushort" || t == "uint16") { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
  if (t == "int" || t == "int32") { std::int32_t v; std::memcpy(&v, b, 4); return v; }
  if (t == "uint" || t == "uint32") { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
  if (t == "float" || t == "float32") { float v; std::memcpy(&v, b, 4); return v; }
  double v;
  std::memcpy(&v, b, 8);
  return v;
}

} // namespace internal

/// Reads a PLY as written (no repair, no triangulation).
inline Mesh_soup read_ply_soup(const std::filesystem::path& path)
{
  Mesh_soup soup;
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  bool binary = false;
  struct Element { std::string name; std::size_t count = 0; std::vector<internal::Ply_property> properties; };
  std::vector<Element> elements;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string f;
      words >> f;
      binary = f == "binary_little_endian";
    } else if (keyword == "element") {
      Element e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (keyword == "property") {
      internal::Ply_property p;
      std::string t;
      words >> t;
      if (t == "list") words >> p.count_type >> p.type >> p.name;
      else {
        p.type = t;
        words >> p.name;
      }
      elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      break;
    }
  }
  for (const Element& e : elements)
    for (std::size_t i = 0; i < e.count; ++i) {
      std::array<double, 3> point{{0, 0, 0}};
      std::vector<std::int64_t> face;
      std::istringstream text_line;
      if (!binary) {
        std::getline(in, line);
        text_line.str(line);
      }
      auto value = [&](const std::string& type) {
        if (binary) return internal::ply_binary_value(in, type);
        double v = 0;
        text_line >> v;
        return v;
      };
      for (const internal::Ply_property& p : e.properties) {
        if (!p.count_type.empty()) {
          const std::size_t n = std::size_t(value(p.count_type));
          for (std::size_t k = 0; k < n; ++k) {
            const double v = value(p.type);
            if (p.name == "vertex_indices" || p.name == "vertex_index") face.push_back(std::int64_t(v));
          }
        } else {
          const double v = value(p.type);
          if (p.name == "x") point[0] = v;
          if (p.name == "y") point[1] = v;
          if (p.name == "z") point[2] = v;
        }
      }
      if (e.name == "vertex") soup.points.push_back(point);
      if (e.name == "face") soup.faces.push_back(face);
    }
  return soup;
}

/// Reads an OBJ's "v" and "f" lines as written (1-based indices made 0-based).
inline Mesh_soup read_obj_soup(const std::filesystem::path& path)
{
  Mesh_soup soup;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "v") {
      std::array<double, 3> p{{0, 0, 0}};
      words >> p[0] >> p[1] >> p[2];
      soup.points.push_back(p);
    } else if (keyword == "f") {
      std::vector<std::int64_t> face;
      for (std::string item; words >> item;) face.push_back(std::stoll(item) - 1);
      soup.faces.push_back(face);
    }
  }
  return soup;
}

} // namespace sml_test

#endif // SML_TEST_IO_PLY_SOUP_READER_H
