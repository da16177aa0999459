// SPDX-License-Identifier: GPL-3.0-or-later
// LAS 1.4 (ASPRS LAS Specification 1.4 R15), point data record formats 6 and 7,
// and the ASPRS codes of the scene's classes. Written by hand: Debian 12 has no
// LAS 1.4 library (liblas-dev and PDAL have no bookworm candidate).
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/las_writer.h>

#include "io/text_parsing.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <map>
#include <stdexcept>

namespace sml {

namespace {

/// Lower case, ' ' '-' '_' as '_', runs collapsed.
std::string normalized_name(const std::string& name)
{
  std::string out;
  for (const char c : name) {
    const bool sep = c == ' ' || c == '-' || c == '_' || c == '\t';
    if (sep) {
      if (!out.empty() && out.back() != '_') out.push_back('_');
    } else {
      out.push_back(char(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

/// Little-endian byte buffer (x86 and ARM Linux are little-endian; checked at compile time below).
class Le_buffer
{
public:
  template <typename T>
  void put(T value)
  {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    m_bytes.append(b, sizeof(T));
  }
  void put_chars(const std::string& s, std::size_t n)  // NUL-padded, truncated to n
  {
    std::string f = s.substr(0, n);
    f.resize(n, '\0');
    m_bytes += f;
  }
  std::string& bytes() { return m_bytes; }

private:
  std::string m_bytes;
};

static_assert(sizeof(double) == 8 && sizeof(float) == 4, "LAS needs IEEE doubles");
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "Le_buffer copies native bytes: LAS is little-endian");

constexpr std::uint16_t header_size = 375;
constexpr std::uint16_t vlr_header_size = 54;

void creation_date(const Las_write_options& o, std::uint16_t& day, std::uint16_t& year)
{
  if (o.creation_day > 0 && o.creation_year > 0) {
    day = std::uint16_t(o.creation_day);
    year = std::uint16_t(o.creation_year);
    return;
  }
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(epoch, &end, 10);
    if (end != epoch && *end == '\0' && v >= 0) t = std::time_t(v);
  }
  std::tm tm{};
  gmtime_r(&t, &tm);
  day = std::uint16_t(tm.tm_yday + 1);  // LAS: January 1 is day 1
  year = std::uint16_t(tm.tm_year + 1900);
}

} // namespace

std::uint8_t default_asprs_code(const std::string& class_name)
{
  static const std::map<std::string, std::uint8_t> codes = {
    {"ground", 2},          {"terrain", 2},          {"low_vegetation", 3}, {"medium_vegetation", 4},
    {"high_vegetation", 5}, {"vegetation", 5},       {"tree", 5},           {"building", 6},
    {"wall", 6},            {"roof", 6},             {"facade", 6},         {"water", 9},
    {"road", 11},           {"unclassified", 1}};
  const auto it = codes.find(normalized_name(class_name));
  return it == codes.end() ? asprs_unclassified : it->second;
}

std::vector<std::uint8_t> asprs_class_codes(const std::vector<Class_info>& classes,
                                            const std::filesystem::path& class_map_file)
{
  std::vector<std::uint8_t> codes(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) codes[c] = default_asprs_code(classes[c].name);
  if (class_map_file.empty()) return codes;
  internal::Text_lines lines(class_map_file);
  std::string_view line;
  std::vector<std::size_t> named_on(classes.size(), 0);
  while (lines.next(line)) {
    const std::string_view content = internal::trim(internal::strip_comment(line));
    if (content.empty()) continue;
    const std::size_t cut = content.find_last_of(" \t");
    if (cut == std::string_view::npos)
      throw Input_error(class_map_file, lines.line_number(),
                        "expected 'CLASS_NAME ASPRS_CODE', found " + internal::quoted(content));
    const std::string name(internal::trim(content.substr(0, cut)));
    const std::string_view code_text = content.substr(cut + 1);
    int code = -1;
    if (!internal::parse_int(code_text, code) || code < 0 || code > 255)
      throw Input_error(class_map_file, lines.line_number(),
                        "ASPRS code of " + internal::quoted(name) + ": expected an integer 0..255, found " +
                          internal::quoted(code_text));
    std::size_t found = classes.size();
    for (std::size_t c = 0; c < classes.size(); ++c)
      if (classes[c].name == name) found = c;
    if (found == classes.size()) {
      std::string names;
      for (const Class_info& c : classes) names += (names.empty() ? "" : ", ") + c.name;
      throw Input_error(class_map_file, lines.line_number(),
                        "class " + internal::quoted(name) + " is not a class of the scene (" + names + ")");
    }
    if (named_on[found] != 0)
      throw Input_error(class_map_file, lines.line_number(),
                        "class " + internal::quoted(name) + " already mapped on line " + std::to_string(named_on[found]));
    named_on[found] = lines.line_number();
    codes[found] = std::uint8_t(code);
  }
  return codes;
}

Las_quantization las_quantization(const Eigen::Vector3d& min, const Eigen::Vector3d& max)
{
  Las_quantization q;
  constexpr double int_limit = 2147483000.0;  // a little under INT32_MAX
  for (int a = 0; a < 3; ++a) {
    const double lo = std::isfinite(min[a]) ? min[a] : 0.0, hi = std::isfinite(max[a]) ? max[a] : lo;
    q.offset[a] = std::round(0.5 * (lo + hi));
    const double reach = std::max(std::abs(hi - q.offset[a]), std::abs(lo - q.offset[a]));
    double scale = 1e-4;
    while (reach / scale > int_limit) scale *= 10.0;
    q.scale[a] = scale;
  }
  return q;
}

void write_las(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
               const std::vector<std::uint8_t>& classification,
               const std::vector<std::array<std::uint8_t, 3>>& colors, const Las_write_options& options)
{
  if (classification.size() != points.size())
    throw std::invalid_argument("write_las: one classification per point expected");
  if (!colors.empty() && colors.size() != points.size())
    throw std::invalid_argument("write_las: one colour per point (or none) expected");
  const bool rgb = !colors.empty();
  const std::uint8_t format = rgb ? 7 : 6;
  const std::uint16_t record_length = rgb ? 36 : 30;

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (points.empty()) lo = hi = Eigen::Vector3d::Zero();
  const Las_quantization q = las_quantization(lo, hi);

  // The records, and the bounds of the quantized coordinates (what a reader computes).
  std::vector<std::array<std::int32_t, 3>> xyz(points.size());
  std::array<std::int32_t, 3> imin{{0, 0, 0}}, imax{{0, 0, 0}};
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double v = std::round((points[i][a] - q.offset[a]) / q.scale[a]);
      xyz[i][a] = std::int32_t(v);
      if (i == 0 || xyz[i][a] < imin[a]) imin[a] = xyz[i][a];
      if (i == 0 || xyz[i][a] > imax[a]) imax[a] = xyz[i][a];
    }

  std::string wkt;
  if (options.crs) {
    wkt = options.crs->wkt();
    wkt.push_back('\0');  // R15: a null-terminated string
    if (wkt.size() > 65535)
      throw Input_error(options.crs->source, "WKT of " + std::to_string(wkt.size()) +
                                               " bytes: a LAS VLR holds at most 65535");
  }
  const std::uint32_t num_vlrs = options.crs ? 1 : 0;
  const std::uint32_t point_offset = header_size + (options.crs ? vlr_header_size + std::uint32_t(wkt.size()) : 0);

  Le_buffer h;
  h.put_chars("LASF", 4);
  h.put<std::uint16_t>(0);                                   // file source ID
  h.put<std::uint16_t>(options.crs ? std::uint16_t(1u << 4) : 0);  // global encoding: bit 4 = CRS is WKT
  h.put_chars("", 16);                                       // project ID (GUID): none
  h.put<std::uint8_t>(1);                                    // version major
  h.put<std::uint8_t>(4);                                    // version minor
  h.put_chars("OTHER", 32);                                  // system identifier (not a sensor: a transfer)
  h.put_chars(options.generating_software, 31);
  h.bytes().push_back('\0');
  std::uint16_t day = 0, year = 0;
  creation_date(options, day, year);
  h.put<std::uint16_t>(day);
  h.put<std::uint16_t>(year);
  h.put<std::uint16_t>(header_size);
  h.put<std::uint32_t>(point_offset);
  h.put<std::uint32_t>(num_vlrs);
  h.put<std::uint8_t>(format);
  h.put<std::uint16_t>(record_length);
  h.put<std::uint32_t>(0);                                   // legacy number of point records: 0 for formats 6-10
  for (int r = 0; r < 5; ++r) h.put<std::uint32_t>(0);       // legacy number of points by return
  for (int a = 0; a < 3; ++a) h.put<double>(q.scale[a]);
  for (int a = 0; a < 3; ++a) h.put<double>(q.offset[a]);
  for (int a = 0; a < 3; ++a) {                              // max X, min X, max Y, min Y, max Z, min Z
    h.put<double>(q.offset[a] + q.scale[a] * imax[a]);
    h.put<double>(q.offset[a] + q.scale[a] * imin[a]);
  }
  h.put<std::uint64_t>(0);                                   // start of waveform data packet record
  h.put<std::uint64_t>(0);                                   // start of first EVLR
  h.put<std::uint32_t>(0);                                   // number of EVLRs
  h.put<std::uint64_t>(points.size());                       // number of point records
  h.put<std::uint64_t>(points.size());                       // points by return: all are return 1
  for (int r = 1; r < 15; ++r) h.put<std::uint64_t>(0);
  if (h.bytes().size() != header_size) throw std::logic_error("write_las: header size");

  if (options.crs) {
    h.put<std::uint16_t>(0);                                 // reserved
    h.put_chars("LASF_Projection", 16);
    h.put<std::uint16_t>(2112);                              // OGC coordinate system WKT
    h.put<std::uint16_t>(std::uint16_t(wkt.size()));
    h.put_chars("OGC coordinate system WKT", 32);
    h.bytes() += wkt;
  }
  if (h.bytes().size() != point_offset) throw std::logic_error("write_las: point offset");

  Atomic_output_file out(path, true);
  std::ostream& s = out.stream();
  s.write(h.bytes().data(), std::streamsize(h.bytes().size()));
  // Records in blocks of 64k points.
  std::string block;
  constexpr std::size_t block_points = 1 << 16;
  block.reserve(block_points * record_length);
  for (std::size_t begin = 0; begin < points.size(); begin += block_points) {
    block.clear();
    const std::size_t end = std::min(points.size(), begin + block_points);
    for (std::size_t i = begin; i < end; ++i) {
      char r[36] = {};
      std::memcpy(r + 0, &xyz[i][0], 4);
      std::memcpy(r + 4, &xyz[i][1], 4);
      std::memcpy(r + 8, &xyz[i][2], 4);
      // 12: intensity 0
      r[14] = char(1 | (1 << 4));  // return number 1, number of returns 1
      // 15: classification flags, scanner channel, scan direction, edge of flight line: 0
      r[16] = char(classification[i]);
      // 17: user data 0; 18: scan angle 0; 20: point source ID 0; 22: GPS time 0.0
      if (rgb)
        for (int k = 0; k < 3; ++k) {
          const std::uint16_t c16 = std::uint16_t(colors[i][k] * 257u);
          std::memcpy(r + 30 + 2 * k, &c16, 2);
        }
      block.append(r, record_length);
    }
    s.write(block.data(), std::streamsize(block.size()));
  }
  out.commit();
}

} // namespace sml
