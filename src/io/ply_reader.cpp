// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/io/internal/ply_reader.h>

#include <sml/error.h>

#include "io/text_parsing.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace sml {
namespace internal {

namespace {

enum class Kind : std::uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };

struct Type
{
  Kind kind = Kind::u8;
  std::size_t size = 1;
};

bool parse_type(const std::string& t, Type& type)
{
  static const std::pair<const char*, Type> types[] = {
    {"char", {Kind::i8, 1}},     {"int8", {Kind::i8, 1}},     {"uchar", {Kind::u8, 1}},   {"uint8", {Kind::u8, 1}},
    {"short", {Kind::i16, 2}},   {"int16", {Kind::i16, 2}},   {"ushort", {Kind::u16, 2}}, {"uint16", {Kind::u16, 2}},
    {"int", {Kind::i32, 4}},     {"int32", {Kind::i32, 4}},   {"uint", {Kind::u32, 4}},   {"uint32", {Kind::u32, 4}},
    {"float", {Kind::f32, 4}},   {"float32", {Kind::f32, 4}}, {"double", {Kind::f64, 8}}, {"float64", {Kind::f64, 8}}};
  for (const auto& [name, value] : types)
    if (t == name) {
      type = value;
      return true;
    }
  return false;
}

enum class Role : std::uint8_t { skip, x, y, z, indices };

struct Property
{
  std::string name;
  bool list = false;
  Type count;  // a list's count
  Type value;  // a scalar's type, or a list's values'
  Role role = Role::skip;
};

struct Element
{
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  bool vertices() const { return name == "vertex" || name == "vertices"; }
  bool faces() const { return name == "face" || name == "faces"; }
};

template <class U>
U byte_swapped(U v)
{
  U r = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) r = U((r << 8) | ((v >> (8 * i)) & 0xff));
  return r;
}

/// The bytes of one value as the host has it.
template <class T, class U>
T load(const char* p, bool swap)
{
  static_assert(sizeof(T) == sizeof(U), "same width");
  U bits;
  std::memcpy(&bits, p, sizeof bits);
  if (swap) bits = byte_swapped(bits);
  T v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

double load_real(const char* p, Kind kind, bool swap)
{
  return kind == Kind::f32 ? double(load<float, std::uint32_t>(p, swap)) : load<double, std::uint64_t>(p, swap);
}

/// An integer value (a list's count); false for a negative one.
bool load_count(const char* p, Kind kind, bool swap, std::uint64_t& out)
{
  std::int64_t v = 0;
  switch (kind) {
  case Kind::i8: v = load<std::int8_t, std::uint8_t>(p, swap); break;
  case Kind::u8: v = load<std::uint8_t, std::uint8_t>(p, swap); break;
  case Kind::i16: v = load<std::int16_t, std::uint16_t>(p, swap); break;
  case Kind::u16: v = load<std::uint16_t, std::uint16_t>(p, swap); break;
  case Kind::i32: v = load<std::int32_t, std::uint32_t>(p, swap); break;
  case Kind::u32: v = load<std::uint32_t, std::uint32_t>(p, swap); break;
  default: return false;  // refused when the header is read
  }
  if (v < 0) return false;
  out = std::uint64_t(v);
  return true;
}

/// std::size_t of the value, as CGAL's read_PLY_faces converts it.
std::size_t load_index(const char* p, Kind kind, bool swap)
{
  return kind == Kind::i32 ? std::size_t(load<std::int32_t, std::uint32_t>(p, swap))
                           : std::size_t(load<std::uint32_t, std::uint32_t>(p, swap));
}

/// An ASCII PLY body: one number per value, separated by white space. CGAL
/// 5.5 sizes a list by the count it reads, whatever the file holds (a
/// 200-byte file asked for gigabytes: fuzz_mesh, seed 7); here a count is
/// bounded by what the rest of the file can hold.
void read_ascii_body(const std::filesystem::path& path, const char* at, const char* end,
                     const std::vector<Element>& elements, std::vector<Point_3>& points, Polygon_list& polygons)
{
  const Element* element = nullptr;
  std::uint64_t item = 0;
  auto malformed = [&](const std::string& what) {
    return Input_error(path, "malformed or truncated ASCII PLY body: element '" + element->name + "' item " +
                               std::to_string(item) + " of " + std::to_string(element->count) + ": " + what);
  };
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  auto token = [&](const Property& q) {
    while (at != end && space(*at)) ++at;
    const char* first = at;
    while (at != end && !space(*at)) ++at;
    if (first == at) throw malformed("the file ends before property " + q.name);
    return std::pair<const char*, const char*>(first, at);
  };
  auto real = [&](const Property& q) {
    const auto [first, last] = token(q);
    double v = 0;
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last)
      throw malformed("property " + q.name + ": " + quoted(std::string_view(first, std::size_t(last - first))) +
                      ", expected a number");
    return v;
  };
  auto integer = [&](const Property& q, std::int64_t least, std::int64_t most) {
    const auto [first, last] = token(q);
    std::int64_t v = 0;
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last || v < least || v > most)
      throw malformed("property " + q.name + ": " + quoted(std::string_view(first, std::size_t(last - first))) +
                      ", expected an integer from " + std::to_string(least) + " to " + std::to_string(most));
    return v;
  };
  for (const Element& e : elements) {
    element = &e;
    for (item = 0; item < e.count; ++item) {
      double xyz[3] = {0, 0, 0};
      for (const Property& q : e.properties) {
        if (!q.list) {
          const double v = real(q);
          if (q.role != Role::skip) xyz[int(q.role) - int(Role::x)] = v;
          continue;
        }
        const std::int64_t n = integer(q, 0, INT64_MAX);
        // Each value takes a digit and a separator, but the file's last.
        if (std::uint64_t(n) > (std::uint64_t(end - at) + 1) / 2)
          throw malformed("property " + q.name + ": a list of " + std::to_string(n) +
                          " values, more than the rest of the file holds");
        for (std::int64_t k = 0; k < n; ++k) {
          if (q.role != Role::indices) {
            (void)real(q);
            continue;
          }
          const std::int64_t v = q.value.kind == Kind::i32 ? integer(q, INT32_MIN, INT32_MAX) : integer(q, 0, UINT32_MAX);
          polygons.indices.push_back(q.value.kind == Kind::i32 ? std::size_t(std::int32_t(v)) : std::size_t(v));
        }
      }
      if (e.vertices()) points.emplace_back(xyz[0], xyz[1], xyz[2]);
      if (e.faces()) polygons.begin.push_back(polygons.indices.size());
    }
  }
}

/// A file mapped read-only (POSIX), unmapped when it goes.
class Mapped_file
{
public:
  explicit Mapped_file(const std::filesystem::path& path)
  {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Input_error(path, std::string("cannot be opened (") + std::strerror(errno) + ")");
    struct stat st;
    if (::fstat(fd, &st) != 0 || st.st_size < 0) {
      ::close(fd);
      throw Input_error(path, "cannot be read");
    }
    m_size = std::size_t(st.st_size);
    if (m_size > 0) {
      void* m = ::mmap(nullptr, m_size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (m == MAP_FAILED) {
        ::close(fd);
        throw Input_error(path, std::string("cannot be read (") + std::strerror(errno) + ")");
      }
      m_data = static_cast<const char*>(m);
      ::madvise(m, m_size, MADV_SEQUENTIAL);
    }
    ::close(fd);  // the mapping stays
  }
  ~Mapped_file()
  {
    if (m_data) ::munmap(const_cast<char*>(m_data), m_size);
  }
  Mapped_file(const Mapped_file&) = delete;
  Mapped_file& operator=(const Mapped_file&) = delete;
  const char* data() const { return m_data ? m_data : ""; }
  std::size_t size() const { return m_size; }

private:
  const char* m_data = nullptr;
  std::size_t m_size = 0;
};

} // namespace

bool is_ply_scalar_type(const std::string& type)
{
  Type ignored;
  return parse_type(type, ignored);
}

bool read_ply(const std::filesystem::path& path, std::vector<Point_3>& points, Polygon_list& polygons)
{
  // Mapped, not copied: the body is read once, in place.
  const Mapped_file file(path);
  const char* const data = file.data();
  const std::size_t size = file.size();

  // The header, which check_ply_header has checked line by line.
  std::size_t at = 0;
  bool binary = false, little = true;
  std::vector<Element> elements;
  for (;;) {
    const void* nl = std::memchr(data + at, '\n', size - at);
    if (!nl) return false;  // no end_header: CGAL says it
    const std::size_t length = std::size_t(static_cast<const char*>(nl) - (data + at));
    std::string line(data + at, length);
    at += length + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format == "binary_little_endian") {
        binary = true;
        little = true;
      } else if (format == "binary_big_endian") {
        binary = true;
        little = false;
      } else if (format != "ascii") {
        return false;  // CGAL says what it is
      }
    } else if (keyword == "element") {
      Element e;
      words >> e.name >> e.count;
      if (!words) return false;
      elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (elements.empty()) return false;
      std::vector<std::string> tok;
      for (std::string w; words >> w;) tok.push_back(w);
      Property p;
      if (tok.size() == 2 && parse_type(tok[0], p.value)) {
        p.name = tok[1];
      } else if (tok.size() == 4 && tok[0] == "list" && parse_type(tok[1], p.count) && parse_type(tok[2], p.value)) {
        p.list = true;
        p.name = tok[3];
        if (p.count.kind == Kind::f32 || p.count.kind == Kind::f64) return false;
      } else {
        return false;
      }
      elements.back().properties.push_back(std::move(p));
    }
  }
  // What each property gives, as read_PLY takes it.
  for (Element& e : elements) {
    if (e.vertices()) {
      for (const char* axis : {"x", "y", "z"}) {
        bool found = false;
        for (Property& p : e.properties)
          if (!found && !p.list && p.name == axis) {
            if (p.value.kind != Kind::f32 && p.value.kind != Kind::f64) return false;
            p.role = axis[0] == 'x' ? Role::x : axis[0] == 'y' ? Role::y : Role::z;
            found = true;
          }
        if (!found) return false;
      }
    } else if (e.faces()) {
      bool found = false;
      for (const char* name : {"vertex_indices", "vertex_index"})
        for (Property& p : e.properties)
          if (!found && p.list && p.name == name && (p.value.kind == Kind::i32 || p.value.kind == Kind::u32)) {
            p.role = Role::indices;
            found = true;
          }
      if (!found) return false;  // CGAL refuses it, with its own message
    }
  }

  const bool host_little = [] {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
  }();
  const bool swap = little != host_little;
  const char* const body_end = data + size;
  const char* p = data + at;
  auto truncated = [&](const Element& e, std::uint64_t item) {
    return Input_error(path, "malformed or truncated binary PLY body: element '" + e.name + "' item " +
                               std::to_string(item) + " of " + std::to_string(e.count) +
                               " ends past the end of the file (" + std::to_string(size) + " bytes)");
  };

  std::vector<Point_3> read_points;
  Polygon_list read_polygons;
  if (!binary) {
    read_ascii_body(path, data + at, data + size, elements, read_points, read_polygons);
    points = std::move(read_points);
    polygons = std::move(read_polygons);
    return true;
  }
  for (const Element& e : elements) {
    bool fixed = true;
    std::size_t stride = 0, smallest = 0;  // an item's size; its least size (lists empty)
    for (const Property& q : e.properties) {
      fixed = fixed && !q.list;
      stride += q.value.size;
      smallest += q.list ? q.count.size : q.value.size;
    }
    // Room for what the rest of the file can hold, not for what a corrupted
    // count says (a header's count is only bounded by the file's size).
    const std::size_t remaining = std::size_t(body_end - p);
    const std::size_t items = smallest > 0 ? std::min<std::size_t>(std::size_t(e.count), remaining / smallest) : 0;
    if (e.vertices()) read_points.reserve(read_points.size() + items);
    if (e.faces()) {
      read_polygons.begin.reserve(read_polygons.begin.size() + items);
      read_polygons.indices.reserve(read_polygons.indices.size() + std::min(3 * items, remaining / 4));
    }
    if (fixed) {
      // Every item has the same size: one bound check for the element
      // (the header's count is at most the file's size: check_ply_header).
      if (stride > 0 && e.count > remaining / stride) throw truncated(e, remaining / stride);
      if (!e.vertices()) {  // read past (a face element has a list: not here)
        p += std::size_t(e.count) * stride;
        continue;
      }
      for (std::uint64_t i = 0; i < e.count; ++i) {
        double xyz[3] = {0, 0, 0};
        for (const Property& q : e.properties) {
          if (q.role != Role::skip) xyz[int(q.role) - int(Role::x)] = load_real(p, q.value.kind, swap);
          p += q.value.size;
        }
        read_points.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
      continue;
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (const Property& q : e.properties) {
        if (!q.list) {
          if (std::size_t(body_end - p) < q.value.size) throw truncated(e, i);
          if (q.role != Role::skip) xyz[int(q.role) - int(Role::x)] = load_real(p, q.value.kind, swap);
          p += q.value.size;
          continue;
        }
        std::uint64_t n = 0;
        if (std::size_t(body_end - p) < q.count.size) throw truncated(e, i);
        if (!load_count(p, q.count.kind, swap, n))
          throw Input_error(path, "malformed or truncated binary PLY body: element '" + e.name + "' item " +
                                    std::to_string(i) + ": property " + q.name + " has a negative count");
        p += q.count.size;
        if (n > std::size_t(body_end - p) / q.value.size) throw truncated(e, i);
        if (q.role == Role::indices) {
          for (std::size_t k = 0; k < std::size_t(n); ++k, p += q.value.size)
            read_polygons.indices.push_back(load_index(p, q.value.kind, swap));
        } else {
          p += std::size_t(n) * q.value.size;
        }
      }
      if (e.vertices()) read_points.emplace_back(xyz[0], xyz[1], xyz[2]);
      if (e.faces()) read_polygons.begin.push_back(read_polygons.indices.size());
    }
  }
  points = std::move(read_points);
  polygons = std::move(read_polygons);
  return true;
}

} // namespace internal
} // namespace sml
