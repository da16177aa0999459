// SPDX-License-Identifier: GPL-3.0-or-later
// The visibility cache: per-view face-ID buffers and sub-pixel faces in a folder.
#include <sml/visibility_cache.h>

#include <sml/atomic_file.h>
#include <sml/error.h>

#include <zstd.h>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <algorithm>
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
};

constexpr char magic[8] = {'S', 'M', 'L', 'V', 'I', 'S', 'C', '\n'};

void put_u32(unsigned char* p, std::uint32_t v)
{
  for (int i = 0; i < 4; ++i) p[i] = (unsigned char)((v >> (8 * i)) & 0xff);
}

std::uint32_t get_u32(const unsigned char* p)
{
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// zstd level 1 on delta-coded IDs: about 5 times faster to decode than
// OpenCV's PNG of the same bytes, and smaller (doc/performance.md).
constexpr int zstd_level = 1;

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

// The entry: magic, key length and key, width, height, the sub-pixel count,
// the zstd frame's length and the frame, then the first half of the
// MurmurHash3 of every byte before it. The frame holds, little-endian, the
// face IDs + 1 of each row as differences from the pixel before (the first
// from 0), then the sub-pixel faces as four arrays: face minus the previous
// face, x, y, the area's bits. Differences are uint32, wrapping: exact in any order.
std::string encode_visibility_entry(const std::string& key, const Face_id_buffer& buffer)
{
  const std::size_t W = std::size_t(buffer.width), H = std::size_t(buffer.height), pixels = W * H;
  const std::size_t n = buffer.subpixel_faces.size();
  if (buffer.face.size() != pixels) throw std::invalid_argument("visibility cache: buffer size is not width x height");
  std::vector<unsigned char> raw(4 * pixels + 16 * n);
  for (std::size_t y = 0; y < H; ++y) {
    std::uint32_t previous = 0;
    for (std::size_t x = 0; x < W; ++x) {
      const std::uint32_t v = std::uint32_t(buffer.face[y * W + x]) + 1u;  // background -1 -> 0
      put_u32(&raw[4 * (y * W + x)], v - previous);
      previous = v;
    }
  }
  unsigned char* sub = raw.data() + 4 * pixels;
  std::uint32_t previous = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Subpixel_face& s = buffer.subpixel_faces[i];
    std::uint32_t area;
    std::memcpy(&area, &s.area, 4);
    put_u32(sub + 4 * i, s.face - previous);
    put_u32(sub + 4 * (n + i), std::uint32_t(s.x));
    put_u32(sub + 4 * (2 * n + i), std::uint32_t(s.y));
    put_u32(sub + 4 * (3 * n + i), area);
    previous = s.face;
  }
  std::string frame(ZSTD_compressBound(raw.size()), '\0');
  const std::size_t size = ZSTD_compress(frame.data(), frame.size(), raw.data(), raw.size(), zstd_level);
  if (ZSTD_isError(size))
    throw std::runtime_error(std::string("visibility cache: zstd compression failed: ") + ZSTD_getErrorName(size));
  frame.resize(size);

  Writer w;
  w.raw(magic, sizeof magic);
  w.u64(key.size());
  w.raw(key.data(), key.size());
  w.i32(buffer.width);
  w.i32(buffer.height);
  w.u64(n);
  w.u64(frame.size());
  w.raw(frame.data(), frame.size());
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
  if (std::memcmp(bytes.data(), magic, std::min(bytes.size(), sizeof magic)) != 0)
    return corrupt("not a visibility cache entry (no SMLVISC header)");
  if (bytes.size() < sizeof magic + 8) return corrupt("truncated (" + std::to_string(bytes.size()) + " bytes)");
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
  const std::uint64_t n = r.u64(), frame_size = r.u64();
  if (!r.ok || width < 0 || height < 0 || n > std::uint64_t(INT32_MAX) || !r.need(frame_size))
    return corrupt("truncated header");
  if (r.at + frame_size != body) return corrupt("unexpected bytes after the compressed buffer");
  const std::size_t W = std::size_t(width), H = std::size_t(height), pixels = W * H;
  const std::size_t expected = 4 * pixels + 16 * std::size_t(n);
  if (ZSTD_getFrameContentSize(p + r.at, frame_size) != expected) return corrupt("compressed buffer of another size");
  std::vector<unsigned char> raw(expected);
  const std::size_t got = ZSTD_decompress(raw.data(), raw.size(), p + r.at, frame_size);
  if (ZSTD_isError(got) || got != expected) return corrupt("unreadable compressed buffer");
  Face_id_buffer out;
  out.width = width;
  out.height = height;
  out.face.resize(pixels);
  for (std::size_t y = 0; y < H; ++y) {
    std::uint32_t v = 0;
    for (std::size_t x = 0; x < W; ++x) {
      v += get_u32(&raw[4 * (y * W + x)]);
      out.face[y * W + x] = std::int32_t(v - 1u);
    }
  }
  const unsigned char* sub = raw.data() + 4 * pixels;
  out.subpixel_faces.resize(std::size_t(n));
  std::uint32_t face = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Subpixel_face& f = out.subpixel_faces[i];
    face += get_u32(sub + 4 * i);
    f.face = face;
    f.x = std::int32_t(get_u32(sub + 4 * (n + i)));
    f.y = std::int32_t(get_u32(sub + 4 * (2 * n + i)));
    const std::uint32_t area = get_u32(sub + 4 * (3 * n + i));
    std::memcpy(&f.area, &area, 4);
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
