// SPDX-License-Identifier: GPL-3.0-or-later
// The visibility cache: per-view face-ID buffers and sub-pixel faces in a folder.
#include <sml/visibility_cache.h>

#include <sml/atomic_file.h>
#include <sml/error.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace sml {

namespace fs = std::filesystem;

const char* visibility_cache_outcome_name(Visibility_cache_outcome outcome)
{
  switch (outcome) {
  case Visibility_cache_outcome::not_used: return "not_used";
  case Visibility_cache_outcome::hit: return "hit";
  case Visibility_cache_outcome::missing: return "missing";
  case Visibility_cache_outcome::stale: return "stale";
  case Visibility_cache_outcome::corrupt: return "corrupt";
  }
  return "not_used";
}

namespace internal {

namespace {

inline std::uint64_t rotl64(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

inline std::uint64_t fmix64(std::uint64_t k)
{
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ULL;
  k ^= k >> 33;
  return k;
}

inline std::uint64_t load_le64(const unsigned char* p)
{
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// Little-endian writer and reader of the entry's fields (the same bytes on every host).
struct Writer
{
  std::string bytes;
  void u8(std::uint8_t v) { bytes.push_back(char(v)); }
  void u32(std::uint32_t v)
  {
    for (int i = 0; i < 4; ++i) bytes.push_back(char((v >> (8 * i)) & 0xff));
  }
  void u64(std::uint64_t v)
  {
    for (int i = 0; i < 8; ++i) bytes.push_back(char((v >> (8 * i)) & 0xff));
  }
  void i32(std::int32_t v) { u32(std::uint32_t(v)); }
  void f64(double v)
  {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  void f32(float v)
  {
    std::uint32_t b;
    std::memcpy(&b, &v, 4);
    u32(b);
  }
  void raw(const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); }
};

struct Reader
{
  const unsigned char* p;
  std::size_t size, at = 0;
  bool ok = true;
  bool need(std::size_t n)
  {
    if (!ok || size - at < n) ok = false;
    return ok;
  }
  std::uint64_t uint(int n)
  {
    if (!need(std::size_t(n))) return 0;
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[at + std::size_t(i)];
    at += std::size_t(n);
    return v;
  }
  std::uint32_t u32() { return std::uint32_t(uint(4)); }
  std::uint64_t u64() { return uint(8); }
  float f32()
  {
    const std::uint32_t b = u32();
    float v;
    std::memcpy(&v, &b, 4);
    return v;
  }
};

constexpr char magic[8] = {'S', 'M', 'L', 'V', 'I', 'S', 'C', '\n'};

// A lossless PNG of rows x 4 * cols bytes (four 8-bit channels per pixel).
std::vector<unsigned char> encode_png(const unsigned char* bytes, int rows, int cols)
{
  std::vector<unsigned char> png;
  if (rows == 0 || cols == 0) return png;
  const cv::Mat image(rows, cols, CV_8UC4, const_cast<unsigned char*>(bytes));
  // Level 1 with the default filter: the measured trade-off (doc/performance.md).
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error("visibility cache: the PNG encoder failed");
  return png;
}

bool decode_png(const unsigned char* data, std::size_t size, int rows, int cols, unsigned char* out)
{
  if (rows == 0 || cols == 0) return size == 0;
  if (size == 0) return false;
  const cv::Mat encoded(1, int(size), CV_8UC1, const_cast<unsigned char*>(data));
  cv::Mat image;
  try {
    image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return false;
  }
  if (image.empty() || image.type() != CV_8UC4 || image.rows != rows || image.cols != cols || !image.isContinuous())
    return false;
  std::memcpy(out, image.data, std::size_t(rows) * std::size_t(cols) * 4);
  return true;
}

std::string file_safe(const std::string& name)
{
  std::string s;
  for (const char c : name)
    s.push_back((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' ||
                    c == '.'
                  ? c
                  : '_');
  if (s.size() > 120) s.erase(0, s.size() - 120);  // the end of a long path name tells views apart
  if (!s.empty() && s[0] == '.') s[0] = '_';       // never a hidden file (temporaries are)
  return s;
}

} // namespace

std::array<std::uint64_t, 2> murmur3_128(const void* data, std::size_t size, std::uint64_t seed)
{
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  const std::size_t blocks = size / 16;
  std::uint64_t h1 = seed, h2 = seed;
  const std::uint64_t c1 = 0x87c37b91114253d5ULL, c2 = 0x4cf5ad432745937fULL;
  for (std::size_t i = 0; i < blocks; ++i) {
    std::uint64_t k1 = load_le64(bytes + 16 * i), k2 = load_le64(bytes + 16 * i + 8);
    k1 *= c1;
    k1 = rotl64(k1, 31);
    k1 *= c2;
    h1 ^= k1;
    h1 = rotl64(h1, 27);
    h1 += h2;
    h1 = h1 * 5 + 0x52dce729;
    k2 *= c2;
    k2 = rotl64(k2, 33);
    k2 *= c1;
    h2 ^= k2;
    h2 = rotl64(h2, 31);
    h2 += h1;
    h2 = h2 * 5 + 0x38495ab5;
  }
  const unsigned char* tail = bytes + 16 * blocks;
  const std::size_t rest = size & 15;
  std::uint64_t k1 = 0, k2 = 0;
  for (std::size_t i = rest; i > 8; --i) k2 = (k2 << 8) | tail[i - 1];
  if (rest > 8) {
    k2 *= c2;
    k2 = rotl64(k2, 33);
    k2 *= c1;
    h2 ^= k2;
  }
  for (std::size_t i = std::min<std::size_t>(rest, 8); i > 0; --i) k1 = (k1 << 8) | tail[i - 1];
  if (rest > 0) {
    k1 *= c1;
    k1 = rotl64(k1, 31);
    k1 *= c2;
    h1 ^= k1;
  }
  h1 ^= std::uint64_t(size);
  h2 ^= std::uint64_t(size);
  h1 += h2;
  h2 += h1;
  h1 = fmix64(h1);
  h2 = fmix64(h2);
  h1 += h2;
  h2 += h1;
  return {h1, h2};
}

std::string visibility_entry_key(const Mesh_digest& mesh, const Camera& camera, const Pose& pose,
                                 const Visibility_options& options)
{
  Writer w;
  w.u32(visibility_cache_revision);
  w.u64(mesh.num_points);
  w.u64(mesh.num_faces);
  for (const std::uint64_t h : mesh.points) w.u64(h);
  for (const std::uint64_t h : mesh.triangles) w.u64(h);
  w.u32(std::uint32_t(camera_model_id(camera.model)));
  w.i32(camera.width);
  w.i32(camera.height);
  w.u32(std::uint32_t(camera.params.size()));
  for (const double p : camera.params) w.f64(p);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w.f64(pose.R(r, c));
  for (int r = 0; r < 3; ++r) w.f64(pose.t(r));
  w.u8(options.backend == Visibility_backend::ray_cast ? 1 : 0);
  w.u8(options.cull_back_faces ? 1 : 0);
  w.u8(options.record_subpixel_faces ? 1 : 0);
  w.f64(options.subpixel_depth_tolerance);
  return w.bytes;
}

// The entry: magic, key length and key, width, height, the face-ID PNG's
// length and bytes, the sub-pixel count, their PNG's length and bytes (one
// row of four pixels per face: face delta from the previous one, x, y and the
// area's bits, little-endian), then the MurmurHash3 of every byte before it.
std::string encode_visibility_entry(const std::string& key, const Face_id_buffer& buffer)
{
  Writer w;
  w.raw(magic, sizeof magic);
  w.u64(key.size());
  w.raw(key.data(), key.size());
  w.i32(buffer.width);
  w.i32(buffer.height);

  const std::size_t pixels = std::size_t(buffer.width) * std::size_t(buffer.height);
  std::vector<unsigned char> ids(pixels * 4);
  for (std::size_t i = 0; i < pixels; ++i) {
    const std::uint32_t v = std::uint32_t(buffer.face[i]) + 1u;  // background -1 -> 0
    for (int b = 0; b < 4; ++b) ids[4 * i + std::size_t(b)] = (unsigned char)((v >> (8 * b)) & 0xff);
  }
  const std::vector<unsigned char> id_png = encode_png(ids.data(), buffer.height, buffer.width);
  w.u64(id_png.size());
  w.raw(id_png.data(), id_png.size());

  const std::size_t n = buffer.subpixel_faces.size();
  if (n > std::size_t(INT32_MAX)) throw std::runtime_error("visibility cache: too many sub-pixel faces");
  Writer records;
  std::uint32_t previous = 0;
  for (const Subpixel_face& s : buffer.subpixel_faces) {
    records.u32(s.face - previous);  // unsigned wrap-around: exact in any order
    previous = s.face;
    records.i32(s.x);
    records.i32(s.y);
    records.f32(s.area);
  }
  const std::vector<unsigned char> sub_png =
    encode_png(reinterpret_cast<const unsigned char*>(records.bytes.data()), int(n), 4);
  w.u64(n);
  w.u64(sub_png.size());
  w.raw(sub_png.data(), sub_png.size());

  const std::array<std::uint64_t, 2> sum = murmur3_128(w.bytes.data(), w.bytes.size());
  w.u64(sum[0]);
  return std::move(w.bytes);
}

Visibility_cache_outcome decode_visibility_entry(const std::string& bytes, const std::string& key,
                                                 Face_id_buffer& buffer, std::string& problem)
{
  const auto corrupt = [&](const std::string& why) {
    problem = why;
    return Visibility_cache_outcome::corrupt;
  };
  if (bytes.size() < sizeof magic + 8 || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
    return corrupt(bytes.size() < sizeof magic ? "truncated (" + std::to_string(bytes.size()) + " bytes)"
                                               : "not a visibility cache entry (no SMLVISC header)");
  const std::size_t body = bytes.size() - 8;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  if (murmur3_128(p, body)[0] != load_le64(p + body))
    return corrupt("checksum mismatch (truncated or damaged, " + std::to_string(bytes.size()) + " bytes)");
  Reader r{p, body};
  r.at = sizeof magic;
  const std::uint64_t key_size = r.u64();
  if (!r.need(key_size)) return corrupt("truncated key");
  const bool same_key = key_size == key.size() && std::memcmp(p + r.at, key.data(), key.size()) == 0;
  if (!same_key) return Visibility_cache_outcome::stale;
  r.at += key_size;
  const std::int32_t width = std::int32_t(r.u32()), height = std::int32_t(r.u32());
  const std::uint64_t id_size = r.u64();
  if (!r.ok || width < 0 || height < 0 || !r.need(id_size)) return corrupt("truncated face-ID image");
  Face_id_buffer out;
  out.width = width;
  out.height = height;
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  std::vector<unsigned char> ids(pixels * 4);
  if (!decode_png(p + r.at, id_size, height, width, ids.data())) return corrupt("unreadable face-ID image");
  r.at += id_size;
  out.face.resize(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    const std::uint32_t v = std::uint32_t(ids[4 * i]) | std::uint32_t(ids[4 * i + 1]) << 8 |
                            std::uint32_t(ids[4 * i + 2]) << 16 | std::uint32_t(ids[4 * i + 3]) << 24;
    out.face[i] = std::int32_t(v - 1u);
  }
  ids = {};
  const std::uint64_t n = r.u64(), sub_size = r.u64();
  if (!r.ok || n > std::uint64_t(INT32_MAX) || !r.need(sub_size)) return corrupt("truncated sub-pixel faces");
  std::vector<unsigned char> records(std::size_t(n) * 16);
  if (!decode_png(p + r.at, sub_size, int(n), 4, records.data())) return corrupt("unreadable sub-pixel faces");
  r.at += sub_size;
  if (r.at != body) return corrupt("unexpected bytes after the sub-pixel faces");
  out.subpixel_faces.resize(std::size_t(n));
  Reader s{records.data(), records.size()};
  std::uint32_t previous = 0;
  for (Subpixel_face& f : out.subpixel_faces) {
    f.face = previous + s.u32();
    previous = f.face;
    f.x = std::int32_t(s.u32());
    f.y = std::int32_t(s.u32());
    f.area = s.f32();
  }
  buffer = std::move(out);
  problem.clear();
  return Visibility_cache_outcome::hit;
}

} // namespace internal

Mesh_digest mesh_digest(const Triangle_arrays& triangles)
{
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "points are packed doubles");
  static_assert(sizeof(std::array<std::uint32_t, 3>) == 12, "triangles are packed index triples");
  Mesh_digest d;
  d.num_points = triangles.points.size();
  d.num_faces = triangles.triangles.size();
  d.points = internal::murmur3_128(triangles.points.data(), triangles.points.size() * sizeof(Eigen::Vector3d), 1);
  d.triangles = internal::murmur3_128(triangles.triangles.data(), triangles.triangles.size() * 12, 2);
  return d;
}

Visibility_cache::Visibility_cache(std::filesystem::path folder) : m_folder(std::move(folder))
{
  const std::string what = m_folder.string() + ": the visibility cache folder ";
  std::error_code ec;
  if (fs::exists(m_folder, ec) && !fs::is_directory(m_folder, ec))
    throw Output_error(what + "is not a folder");
  fs::create_directories(m_folder, ec);
  if (ec) throw Output_error(what + "cannot be created (" + ec.message() + ")");
  // A probe file: created exclusively and removed, the rights of a real entry's temporary.
  const fs::path probe = m_folder / (".sml-probe-" + std::to_string(::getpid()) + ".tmp");
  std::FILE* f = std::fopen(probe.c_str(), "wbx");
  if (!f) {
    const int e = errno;
    throw Output_error(what + "cannot be written (" + std::strerror(e) + ")");
  }
  std::fclose(f);
  fs::remove(probe, ec);
}

std::filesystem::path Visibility_cache::entry_path(const std::string& view_name, std::size_t view_index) const
{
  const std::string name = view_name.empty() ? "view-" + std::to_string(view_index) : view_name;
  const std::array<std::uint64_t, 2> h = internal::murmur3_128(name.data(), name.size());
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", unsigned(h[0] & 0xffffffffu));
  return m_folder / (internal::file_safe(name) + "-" + hex + ".smlvis");
}

Visibility_cache::Result Visibility_cache::render(const Visibility_context& context, const Mesh_digest& mesh,
                                                  const std::string& view_name, std::size_t view_index,
                                                  const Camera& camera, const Pose& pose,
                                                  const Visibility_options& options) const
{
  Result result;
  const fs::path path = entry_path(view_name, view_index);
  const std::string key = internal::visibility_entry_key(mesh, camera, pose, options);
  result.outcome = Visibility_cache_outcome::missing;
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (in.bad()) {
        result.outcome = Visibility_cache_outcome::corrupt;
        result.problem = path.string() + ": cannot be read";
      } else {
        std::string problem;
        result.outcome = internal::decode_visibility_entry(bytes, key, result.buffer, problem);
        if (result.outcome == Visibility_cache_outcome::hit) return result;
        if (!problem.empty()) result.problem = path.string() + ": " + problem;
      }
    }
  }
  result.buffer = context.render(camera, pose, options);
  result.buffer.depth = {};
  try {
    write_file_atomically(path, internal::encode_visibility_entry(key, result.buffer));
    result.written = true;
  } catch (const std::exception& e) {
    // The labeling stays right without the entry: said, not fatal.
    result.problem += std::string(result.problem.empty() ? "" : "; ") + e.what();
  }
  return result;
}

} // namespace sml
