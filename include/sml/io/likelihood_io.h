// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_LIKELIHOOD_IO_H
#define SML_IO_LIKELIHOOD_IO_H

/// \file likelihood_io.h
/// Per-view class likelihoods: NumPy .npy scores (H, W, C) or 8-bit label PNGs.

#include <array>
#include <cstdint>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <memory>
#include <vector>

namespace sml {

namespace internal {
/// IEEE 754 binary16 -> binary32, exact for every value (zeros, subnormals,
/// normals, inf, NaN). Done with integer arithmetic rather than a 65536-entry
/// table: it needs no memory and no cache (a table would compete with the
/// face-ID buffers of the data term for L2).
inline float half_to_float(std::uint16_t h)
{
  const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu;
  const std::uint32_t mantissa = h & 0x3ffu;
  std::uint32_t bits;
  if (exponent == 0x1fu) {
    bits = sign | 0x7f800000u | (mantissa << 13); // inf, NaN
  } else if (exponent != 0) {
    bits = sign | ((exponent + (127 - 15)) << 23) | (mantissa << 13);
  } else {
    // Zero or subnormal: mantissa * 2^-24, exact in float.
    float f = float(mantissa) * (1.0f / 16777216.0f);
    std::uint32_t fb;
    std::memcpy(&fb, &f, 4);
    bits = sign | fb;
  }
  float out;
  std::memcpy(&out, &bits, 4);
  return out;
}

/// binary32 -> binary16, round to nearest even (used by writers and tests).
std::uint16_t float_to_half(float f);
} // namespace internal

/// The class scores of one view, stored in the file's own precision (a 12 MP
/// image with 4 classes is 48 MB as uint8, 192 MB as float32).
class Likelihood_image
{
public:
  enum class Storage { float32, float16, uint8, hard_labels };

  int width() const { return m_width; }
  int height() const { return m_height; }
  int num_classes() const { return m_num_classes; }
  Storage storage() const { return m_storage; }

  /// Adds `weight * score(x, y, c)` to `out[c]` for every class c. For hard
  /// labels, the labelled class gets `hard_confidence` and every other class
  /// `(1 - hard_confidence) / (C - 1)`; a pixel labelled 255 (unknown) adds
  /// nothing. Scores of uint8 files are value / 255.
  /// Defined inline below: it is called for every pixel of every view.
  void accumulate(int x, int y, float weight, float* out) const;

  /// Score of class c at pixel (x, y), with the conventions of accumulate().
  float score(int x, int y, int c) const;

  /// The class with the largest score at (x, y), or -1 if unknown (a hard
  /// label 255, or scores that are all zero: no evidence). Ties go to the
  /// smallest class index.
  int argmax(int x, int y) const;

  float hard_confidence = 0.9f;

  // Construction, used by the readers and the synthesizer.
  // \throws std::invalid_argument when the size of `data` is not width*height*C
  // (width*height for labels), or a label is neither < C nor 255.
  static Likelihood_image from_float32(int width, int height, int num_classes, std::vector<float> data);
  static Likelihood_image from_float16(int width, int height, int num_classes, std::vector<std::uint16_t> data);
  static Likelihood_image from_uint8(int width, int height, int num_classes, std::vector<std::uint8_t> data);
  static Likelihood_image from_labels(int width, int height, int num_classes, std::vector<std::uint8_t> labels);
  /// Takes raw little-endian storage as is, without a copy (the .npy reader
  /// reads the file body straight into `bytes`). Values are not checked.
  static Likelihood_image from_bytes(int width, int height, int num_classes, Storage storage,
                                     std::vector<std::uint8_t> bytes);

  /// Wraps storage that the caller keeps alive through `owner` (a NumPy
  /// array, a network's output buffer): no copy. `data` holds `width * height`
  /// pixels of the storage's layout; values are not checked.
  /// \throws std::invalid_argument when `size` is not what the sizes need
  static Likelihood_image from_shared(int width, int height, int num_classes, Storage storage,
                                      std::shared_ptr<const std::uint8_t> data, std::size_t size);

  /// A read-only view of the raw storage.
  class Bytes
  {
  public:
    Bytes(const std::uint8_t* data, std::size_t size) : m_data(data), m_size(size) {}
    const std::uint8_t* data() const { return m_data; }
    std::size_t size() const { return m_size; }
    const std::uint8_t* begin() const { return m_data; }
    const std::uint8_t* end() const { return m_data + m_size; }
    friend bool operator==(const Bytes& a, const std::vector<std::uint8_t>& b)
    {
      return a.m_size == b.size() && std::equal(a.begin(), a.end(), b.begin());
    }

  private:
    const std::uint8_t* m_data;
    std::size_t m_size;
  };
  /// Raw storage (row-major, C fastest; one byte per pixel for hard labels).
  /// Copies of an image share it.
  Bytes bytes() const { return Bytes(m_data.get(), m_size); }

private:
  std::size_t pixel_index(int x, int y) const { return std::size_t(y) * std::size_t(m_width) + std::size_t(x); }

  int m_width = 0, m_height = 0, m_num_classes = 0;
  Storage m_storage = Storage::float32;
  std::shared_ptr<const std::uint8_t> m_data;  ///< shared by copies; owns a vector or the caller's buffer
  std::size_t m_size = 0;
};

/// Reads likelihoods/<stem>.npy (dtype float32, float16 or uint8, shape
/// (H, W, C), C-order, C == num_classes) or likelihoods/<stem>.png (8-bit
/// label image, values < num_classes or 255).
/// \throws Input_error naming the file and the field (dtype, shape, value) that is wrong.
Likelihood_image read_likelihood_image(const std::filesystem::path& path, int num_classes);

/// The colour of each class (classes.txt), index order, for colour-palette PNGs.
using Class_palette = std::vector<std::array<std::uint8_t, 3>>;

/// read_likelihood_image, also accepting 8-bit RGB (or RGBA, alpha ignored)
/// PNGs whose colours are those of `palette`: each pixel becomes a hard label,
/// the class of its colour, or unknown (255) for a colour no class has.
/// Single-channel PNGs and .npy files are read as by read_likelihood_image.
/// \param palette class colours, `palette.size() == num_classes`; empty: colour PNGs are rejected
/// 	hrows Input_error for a malformed file, or two classes with the same colour
Likelihood_image read_likelihood_image(const std::filesystem::path& path, int num_classes,
                                       const Class_palette& palette);

/// Decodes a colour-palette PNG into hard labels (255 where the colour is no class's).
/// \param width, height receive the image size when not null
/// 	hrows Input_error if missing, not 8-bit RGB(A), or two classes share a colour
std::vector<std::uint8_t> read_palette_png(const std::filesystem::path& path, const Class_palette& palette,
                                           int* width = nullptr, int* height = nullptr);

/// Writes a float32 (H, W, C) .npy file (atomically).
void write_npy_float32(const std::filesystem::path& path, int height, int width, int channels, const float* data);
/// Writes a float16 (H, W, C) .npy file (atomically); `data` holds IEEE binary16 bit patterns.
void write_npy_float16(const std::filesystem::path& path, int height, int width, int channels,
                       const std::uint16_t* data);
/// Writes a uint8 (H, W, C) .npy file (atomically).
void write_npy_uint8(const std::filesystem::path& path, int height, int width, int channels, const std::uint8_t* data);

// ---------------------------------------------------------------------------
// Inline definitions of the per-pixel accessors.

inline void Likelihood_image::accumulate(int x, int y, float weight, float* out) const
{
  const int C = m_num_classes;
  const std::size_t p = pixel_index(x, y);
  switch (m_storage) {
  case Storage::float32: {
    const std::uint8_t* src = m_data.get() + p * C * 4;
    for (int c = 0; c < C; ++c) {
      float v;
      std::memcpy(&v, src + 4 * c, 4);
      out[c] += weight * v;
    }
    return;
  }
  case Storage::float16: {
    const std::uint8_t* src = m_data.get() + p * C * 2;
    for (int c = 0; c < C; ++c) {
      std::uint16_t h;
      std::memcpy(&h, src + 2 * c, 2);
      out[c] += weight * internal::half_to_float(h);
    }
    return;
  }
  case Storage::uint8: {
    const std::uint8_t* src = m_data.get() + p * C;
    const float w = weight * (1.0f / 255.0f);
    for (int c = 0; c < C; ++c) out[c] += w * float(src[c]);
    return;
  }
  case Storage::hard_labels: {
    const int label = m_data.get()[p];
    if (label == 255) return;
    if (C == 1) {
      out[0] += weight * hard_confidence;
      return;
    }
    const float other = weight * ((1.0f - hard_confidence) / float(C - 1));
    for (int c = 0; c < C; ++c) out[c] += other;
    out[label] += weight * hard_confidence - other;
    return;
  }
  }
}

inline float Likelihood_image::score(int x, int y, int c) const
{
  const std::size_t p = pixel_index(x, y);
  switch (m_storage) {
  case Storage::float32: {
    float v;
    std::memcpy(&v, m_data.get() + (p * m_num_classes + c) * 4, 4);
    return v;
  }
  case Storage::float16: {
    std::uint16_t h;
    std::memcpy(&h, m_data.get() + (p * m_num_classes + c) * 2, 2);
    return internal::half_to_float(h);
  }
  case Storage::uint8: return float(m_data.get()[p * m_num_classes + c]) * (1.0f / 255.0f);
  case Storage::hard_labels: {
    const int label = m_data.get()[p];
    if (label == 255) return 0.0f;
    if (label == c) return hard_confidence;
    return m_num_classes > 1 ? (1.0f - hard_confidence) / float(m_num_classes - 1) : 0.0f;
  }
  }
  return 0.0f;
}

inline int Likelihood_image::argmax(int x, int y) const
{
  const std::size_t p = pixel_index(x, y);
  if (m_storage == Storage::hard_labels) {
    const int label = m_data.get()[p];
    return label == 255 ? -1 : label;
  }
  if (m_storage == Storage::uint8) {
    // Compare the bytes directly: same order as value / 255.
    const std::uint8_t* src = m_data.get() + p * m_num_classes;
    int best = 0;
    for (int c = 1; c < m_num_classes; ++c)
      if (src[c] > src[best]) best = c;
    return src[best] > 0 ? best : -1;
  }
  int best = 0;
  float best_score = score(x, y, 0);
  for (int c = 1; c < m_num_classes; ++c) {
    const float s = score(x, y, c);
    if (s > best_score) {
      best_score = s;
      best = c;
    }
  }
  return best_score > 0.0f ? best : -1;
}

} // namespace sml

#endif // SML_IO_LIKELIHOOD_IO_H
