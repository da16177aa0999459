// SPDX-License-Identifier: GPL-3.0-or-later
// NumPy .npy files (format versions 1.0, 2.0, 3.0) of per-view class scores,
// and the dispatch of read_likelihood_image between .npy and label .png.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>

#include "io/text_parsing.h"

#include <cctype>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <variant>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "sml reads little-endian .npy bodies by copying memory: a little-endian host is required"
#endif

namespace sml {

namespace {

// --- The header: a Python dict literal such as
//     {'descr': '<f4', 'fortran_order': False, 'shape': (480, 640, 4), }

using Npy_value = std::variant<std::string, bool, std::vector<long long>>;

class Npy_header_parser
{
public:
  Npy_header_parser(const std::filesystem::path& path, std::string_view text) : m_path(path), m_s(text) {}

  std::map<std::string, Npy_value> parse()
  {
    std::map<std::string, Npy_value> dict;
    expect('{');
    for (;;) {
      skip_blanks();
      if (peek() == '}') break;
      const std::string key = parse_string();
      expect(':');
      dict[key] = parse_value();
      skip_blanks();
      if (peek() == ',') {
        ++m_i;
        continue;
      }
      if (peek() == '}') break;
      fail("expected ',' or '}'");
    }
    return dict;
  }

private:
  [[noreturn]] void fail(const std::string& what) const
  {
    throw Input_error(m_path, "npy header: " + what + " at character " + std::to_string(m_i) + " of " +
                                internal::quoted(m_s));
  }
  void skip_blanks()
  {
    while (m_i < m_s.size() && std::isspace(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
  }
  char peek() const { return m_i < m_s.size() ? m_s[m_i] : '\0'; }
  void expect(char c)
  {
    skip_blanks();
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++m_i;
  }
  std::string parse_string()
  {
    skip_blanks();
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    const std::size_t end = m_s.find(q, m_i + 1);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string s(m_s.substr(m_i + 1, end - m_i - 1));
    m_i = end + 1;
    return s;
  }
  long long parse_integer()
  {
    skip_blanks();
    const std::size_t b = m_i;
    while (m_i < m_s.size() && std::isdigit(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
    long long v = 0;
    if (m_i == b || !internal::parse_long(m_s.substr(b, m_i - b), v)) fail("expected a non-negative integer");
    // Python 2 era files may write 640L.
    if (peek() == 'L') ++m_i;
    return v;
  }
  Npy_value parse_value()
  {
    skip_blanks();
    const char c = peek();
    if (c == '\'' || c == '"') return parse_string();
    if (m_s.substr(m_i, 4) == "True") {
      m_i += 4;
      return true;
    }
    if (m_s.substr(m_i, 5) == "False") {
      m_i += 5;
      return false;
    }
    if (c == '(') {
      ++m_i;
      std::vector<long long> shape;
      for (;;) {
        skip_blanks();
        if (peek() == ')') {
          ++m_i;
          break;
        }
        shape.push_back(parse_integer());
        skip_blanks();
        if (peek() == ',') ++m_i;
        else if (peek() != ')') fail("expected ',' or ')' in the shape tuple");
      }
      return shape;
    }
    fail("expected a string, True, False or a tuple");
  }

  const std::filesystem::path& m_path;
  std::string_view m_s;
  std::size_t m_i = 0;
};

struct Npy_file_header
{
  std::string descr;
  bool fortran_order = false;
  std::vector<long long> shape;
  std::size_t body_offset = 0;
};

using File_ptr = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

Npy_file_header read_npy_header(const std::filesystem::path& path, std::FILE* file)
{
  unsigned char prefix[12];
  if (std::fread(prefix, 1, 10, file) != 10 || std::memcmp(prefix, "\x93NUMPY", 6) != 0)
    throw Input_error(path, "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = prefix[6], minor = prefix[7];
  std::size_t header_len = 0, offset = 10;
  if (major == 1) {
    header_len = std::size_t(prefix[8]) | (std::size_t(prefix[9]) << 8);
  } else if (major == 2 || major == 3) {
    if (std::fread(prefix + 10, 1, 2, file) != 2) throw Input_error(path, "npy header: truncated");
    header_len = std::size_t(prefix[8]) | (std::size_t(prefix[9]) << 8) | (std::size_t(prefix[10]) << 16) |
                 (std::size_t(prefix[11]) << 24);
    offset = 12;
  } else {
    throw Input_error(path, "npy format version " + std::to_string(major) + "." + std::to_string(minor) +
                              " is not supported, expected 1.0, 2.0 or 3.0");
  }
  if (header_len > (1u << 24)) throw Input_error(path, "npy header: implausible length " + std::to_string(header_len));
  std::string text(header_len, '\0');
  if (std::fread(text.data(), 1, header_len, file) != header_len) throw Input_error(path, "npy header: truncated");

  const auto dict = Npy_header_parser(path, text).parse();
  Npy_file_header h;
  h.body_offset = offset + header_len;
  const auto descr = dict.find("descr");
  const auto fortran = dict.find("fortran_order");
  const auto shape = dict.find("shape");
  if (descr == dict.end() || !std::holds_alternative<std::string>(descr->second))
    throw Input_error(path, "npy header: field descr missing or not a string");
  if (fortran == dict.end() || !std::holds_alternative<bool>(fortran->second))
    throw Input_error(path, "npy header: field fortran_order missing or not True/False");
  if (shape == dict.end() || !std::holds_alternative<std::vector<long long>>(shape->second))
    throw Input_error(path, "npy header: field shape missing or not a tuple");
  h.descr = std::get<std::string>(descr->second);
  h.fortran_order = std::get<bool>(fortran->second);
  h.shape = std::get<std::vector<long long>>(shape->second);
  return h;
}

std::string shape_string(const std::vector<long long>& shape)
{
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

[[noreturn]] void bad_value(const std::filesystem::path& path, std::size_t index, int width, int num_classes,
                            const char* what)
{
  const std::size_t c = index % num_classes, pixel = index / num_classes;
  throw Input_error(path, "value at pixel (x=" + std::to_string(pixel % width) + ", y=" +
                            std::to_string(pixel / width) + ") class " + std::to_string(c) + " is " + what +
                            ", expected a finite score >= 0");
}

// Rejects NaN, inf and negative scores (-0 is accepted: it is zero), by bit
// tests on the raw storage of an IEEE type of `Bits` bits, in one pass; names
// the first bad value.
template <typename Bits>
void check_ieee(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, int width, int C,
                Bits exponent_mask, Bits mantissa_mask)
{
  const Bits sign_mask = Bits(Bits(1) << (8 * sizeof(Bits) - 1));
  const std::size_t n = bytes.size() / sizeof(Bits);
  const std::uint8_t* p = bytes.data();
  for (std::size_t i = 0; i < n; ++i) {
    Bits b;
    std::memcpy(&b, p + sizeof(Bits) * i, sizeof(Bits));
    if ((b & exponent_mask) == exponent_mask) bad_value(path, i, width, C, (b & mantissa_mask) ? "NaN" : "infinite");
    if ((b & sign_mask) && (b & Bits(~sign_mask))) bad_value(path, i, width, C, "negative");
  }
}

void check_float32(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, int width, int C)
{
  check_ieee<std::uint32_t>(path, bytes, width, C, 0x7f800000u, 0x007fffffu);
}

void check_float16(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, int width, int C)
{
  check_ieee<std::uint16_t>(path, bytes, width, C, 0x7c00u, 0x03ffu);
}

Likelihood_image read_npy_likelihood(const std::filesystem::path& path, int num_classes)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing");
  File_ptr file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw Input_error(path, "cannot be opened for reading");
  const Npy_file_header h = read_npy_header(path, file.get());

  Likelihood_image::Storage storage;
  std::size_t item = 0;
  if (h.descr == "<f4") storage = Likelihood_image::Storage::float32, item = 4;
  else if (h.descr == "<f2") storage = Likelihood_image::Storage::float16, item = 2;
  else if (h.descr == "|u1" || h.descr == "<u1") storage = Likelihood_image::Storage::uint8, item = 1;
  else
    throw Input_error(path, "field descr: dtype " + internal::quoted(h.descr) +
                              " is not supported, expected '<f4' (float32), '<f2' (float16) or '|u1' (uint8)");
  if (h.fortran_order) throw Input_error(path, "field fortran_order: True, expected False (C order)");
  if (h.shape.size() != 3 || h.shape[0] <= 0 || h.shape[1] <= 0 || h.shape[2] != num_classes ||
      h.shape[0] > (1 << 20) || h.shape[1] > (1 << 20))
    throw Input_error(path, "field shape: " + shape_string(h.shape) + ", expected (H, W, " +
                              std::to_string(num_classes) + "): height, width, one score per class of classes.txt");
  const int height = static_cast<int>(h.shape[0]), width = static_cast<int>(h.shape[1]);
  const std::size_t body = std::size_t(height) * std::size_t(width) * std::size_t(num_classes) * item;
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) throw Input_error(path, "cannot determine the file size");
  if (file_size != h.body_offset + body)
    throw Input_error(path, "data: " + std::to_string(file_size - std::min<std::uintmax_t>(file_size, h.body_offset)) +
                              " bytes after the header, expected " + std::to_string(body) + " for shape " +
                              shape_string(h.shape) + " of " + h.descr);

  // The body goes straight into the image's storage: one read, no copy.
  std::vector<std::uint8_t> bytes(body);
  if (std::fread(bytes.data(), 1, body, file.get()) != body) throw Input_error(path, "data: read error");
  if (storage == Likelihood_image::Storage::float32) check_float32(path, bytes, width, num_classes);
  if (storage == Likelihood_image::Storage::float16) check_float16(path, bytes, width, num_classes);
  return Likelihood_image::from_bytes(width, height, num_classes, storage, std::move(bytes));
}

Likelihood_image read_png_likelihood(const std::filesystem::path& path, int num_classes)
{
  int width = 0, height = 0;
  std::vector<std::uint8_t> labels = read_label_png(path, 0, 0, &width, &height);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] != 255 && labels[i] >= num_classes)
      throw Input_error(path, "pixel (x=" + std::to_string(i % width) + ", y=" + std::to_string(i / width) +
                                ") has label " + std::to_string(labels[i]) + ", expected a class index < " +
                                std::to_string(num_classes) + " or 255 (unknown)");
  return Likelihood_image::from_bytes(width, height, num_classes, Likelihood_image::Storage::hard_labels,
                                      std::move(labels));
}

void write_npy(const std::filesystem::path& path, const char* descr, int height, int width, int channels,
               const void* data, std::size_t item)
{
  if (height <= 0 || width <= 0 || channels <= 0)
    throw std::invalid_argument("write_npy: height, width and channels must be positive");
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" +
                     std::to_string(height) + ", " + std::to_string(width) + ", " + std::to_string(channels) + "), }";
  // Version 1.0; pad with spaces so that the data starts on a 64-byte boundary, as NumPy does.
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict.push_back('\n');
  std::string prefix("\x93NUMPY\x01\x00", 8);
  prefix.push_back(static_cast<char>(dict.size() & 0xff));
  prefix.push_back(static_cast<char>((dict.size() >> 8) & 0xff));
  Atomic_output_file out(path, true);
  out.stream().write(prefix.data(), static_cast<std::streamsize>(prefix.size()));
  out.stream().write(dict.data(), static_cast<std::streamsize>(dict.size()));
  const std::size_t n = std::size_t(height) * std::size_t(width) * std::size_t(channels) * item;
  out.stream().write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  out.commit();
}

} // namespace

Likelihood_image read_likelihood_image(const std::filesystem::path& path, int num_classes)
{
  if (num_classes <= 0 || num_classes > 255)
    throw std::invalid_argument("read_likelihood_image: num_classes must be 1..255");
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".npy") return read_npy_likelihood(path, num_classes);
  if (ext == ".png") return read_png_likelihood(path, num_classes);
  throw Input_error(path, "unknown likelihood format " + internal::quoted(ext) + ", expected .npy or .png");
}

void write_npy_float32(const std::filesystem::path& path, int height, int width, int channels, const float* data)
{
  write_npy(path, "<f4", height, width, channels, data, 4);
}

void write_npy_float16(const std::filesystem::path& path, int height, int width, int channels,
                       const std::uint16_t* data)
{
  write_npy(path, "<f2", height, width, channels, data, 2);
}

void write_npy_uint8(const std::filesystem::path& path, int height, int width, int channels, const std::uint8_t* data)
{
  write_npy(path, "|u1", height, width, channels, data, 1);
}

} // namespace sml
