// SPDX-License-Identifier: GPL-3.0-or-later
// Per-face labels: labels.txt / gt_faces.txt (one integer per line, mesh
// order) and the "label" face property of a labeled.ply.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include "io/ply_format.h"
#include "io/text_parsing.h"

#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>

namespace sml {

namespace {

void check_count(const std::filesystem::path& path, std::size_t found, std::size_t expected)
{
  if (expected != 0 && found != expected)
    throw Input_error(path, "expected " + std::to_string(expected) + " labels (one per face of the mesh), found " +
                              std::to_string(found));
}

std::vector<int> read_ply_labels(const std::filesystem::path& path, std::size_t expected_faces)
{
  using namespace internal;
  const std::string bytes = read_whole_file(path);
  const Ply_header header = parse_ply_header(path, bytes);
  const int face_element = header.find("face");
  if (face_element < 0) throw Input_error(path, "PLY header: no 'face' element");
  const Ply_element& faces = header.elements[face_element];
  const int label_property = faces.find("label");
  if (label_property < 0) throw Input_error(path, "PLY header: the face element has no 'label' property");
  if (faces.properties[label_property].is_list)
    throw Input_error(path, "PLY header: the face property 'label' is a list, expected a scalar");
  check_count(path, faces.count, expected_faces);

  std::vector<int> labels;
  labels.reserve(faces.count);
  auto check_label = [&](long long v, std::size_t face) {
    if (v < -1 || v > INT_MAX)
      throw Input_error(path, "face " + std::to_string(face) + ": label " + std::to_string(v) +
                                " out of range, expected -1 (void) or a class index");
    labels.push_back(static_cast<int>(v));
  };

  if (header.encoding == Ply_encoding::ascii) {
    // Skip the elements before the faces line by line, then take the label token.
    std::size_t line_no = header.header_lines;
    std::size_t pos = header.body_offset;
    std::vector<std::string_view> tok;
    auto next_line = [&](std::string_view& line) {
      do {
        if (pos >= bytes.size()) throw Input_error(path, line_no, "unexpected end of file in the PLY body");
        std::size_t end = bytes.find('\n', pos);
        if (end == std::string::npos) end = bytes.size();
        line = std::string_view(bytes).substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
      } while (trim(line).empty());
    };
    std::string_view line;
    for (int e = 0; e < face_element; ++e)
      for (std::size_t i = 0; i < header.elements[e].count; ++i) next_line(line);
    for (std::size_t f = 0; f < faces.count; ++f) {
      next_line(line);
      split_whitespace(line, tok);
      std::size_t t = 0;
      long long value = 0;
      for (int p = 0; p < static_cast<int>(faces.properties.size()); ++p) {
        const Ply_property& prop = faces.properties[p];
        std::size_t n = 1;
        if (prop.is_list) {
          long long count = 0;
          if (t >= tok.size() || !parse_long(tok[t], count) || count < 0)
            throw Input_error(path, line_no, "property " + prop.name + ": expected a list count");
          ++t;
          n = static_cast<std::size_t>(count);
        }
        if (t + n > tok.size()) throw Input_error(path, line_no, "face " + std::to_string(f) + ": too few values");
        if (p == label_property) {
          double d = 0;
          if (parse_long(tok[t], value)) {
          } else if (parse_double(tok[t], d) && d == std::floor(d) && std::fabs(d) < 1e15) {
            value = static_cast<long long>(d); // a label written as a float property
          } else {
            throw Input_error(path, line_no, "property label: expected an integer, found " + quoted(tok[t]));
          }
        }
        t += n;
      }
      check_label(value, f);
    }
    return labels;
  }

  if (header.encoding == Ply_encoding::binary_big_endian)
    throw Input_error(path, "PLY format binary_big_endian is not supported, expected ascii or binary_little_endian");

  const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data()) + header.body_offset;
  const unsigned char* end = reinterpret_cast<const unsigned char*>(bytes.data()) + bytes.size();
  auto need = [&](std::size_t n) {
    if (static_cast<std::size_t>(end - p) < n) throw Input_error(path, "truncated PLY body");
  };
  // Reads a property's list count (1 for a scalar) and leaves `p` on its values.
  auto value_count = [&](const Ply_property& prop) {
    std::size_t n = 1;
    if (prop.is_list) {
      need(ply_type_size(prop.count_type));
      n = static_cast<std::size_t>(read_ply_integer(p, prop.count_type));
      p += ply_type_size(prop.count_type);
    }
    need(n * ply_type_size(prop.type));
    return n;
  };
  for (int e = 0; e < face_element; ++e) {
    const Ply_element& el = header.elements[e];
    const std::size_t fixed = el.fixed_size();
    if (fixed > 0) {
      need(fixed * el.count);
      p += fixed * el.count;
      continue;
    }
    for (std::size_t i = 0; i < el.count; ++i)
      for (const Ply_property& prop : el.properties) p += value_count(prop) * ply_type_size(prop.type);
  }
  const Ply_type label_type = faces.properties[label_property].type;
  for (std::size_t f = 0; f < faces.count; ++f) {
    long long value = 0;
    for (int k = 0; k < static_cast<int>(faces.properties.size()); ++k) {
      const Ply_property& prop = faces.properties[k];
      const std::size_t n = value_count(prop);
      if (k == label_property) value = read_ply_integer(p, label_type);
      p += n * ply_type_size(prop.type);
    }
    check_label(value, f);
  }
  return labels;
}

} // namespace

std::vector<int> read_face_labels(const std::filesystem::path& path, std::size_t expected_faces)
{
  return read_face_labels(path, expected_faces, INT_MAX);
}

std::vector<int> read_face_labels(const std::filesystem::path& path, std::size_t expected_faces, int num_classes)
{
  internal::Text_lines lines(path);
  std::vector<int> labels;
  if (expected_faces) labels.reserve(expected_faces);
  std::vector<std::string_view> tok;
  std::string_view line;
  while (lines.next(line)) {
    internal::split_whitespace(internal::strip_comment(line), tok);
    if (tok.empty()) continue;
    int v = 0;
    if (tok.size() != 1 || !internal::parse_int(tok[0], v))
      throw Input_error(path, lines.line_number(), "expected one integer (a class index or -1), found " +
                                                     internal::quoted(internal::trim(line)));
    if (v < -1 || v >= num_classes)
      throw Input_error(path, lines.line_number(),
                        "label " + std::to_string(v) + " out of range, expected -1 (void) or a class index" +
                          (num_classes < INT_MAX ? " 0.." + std::to_string(num_classes - 1) : std::string()));
    labels.push_back(v);
  }
  check_count(path, labels.size(), expected_faces);
  return labels;
}

void write_face_labels(const std::filesystem::path& path, const std::vector<int>& labels)
{
  std::string text;
  text.reserve(labels.size() * 3);
  char buffer[16];
  for (int v : labels) {
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    text.append(buffer, r.ptr);
    text.push_back('\n');
  }
  write_file_atomically(path, text);
}

std::vector<int> read_labels_file(const std::filesystem::path& path, std::size_t expected_faces)
{
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") return read_ply_labels(path, expected_faces);
  return read_face_labels(path, expected_faces);
}

} // namespace sml
