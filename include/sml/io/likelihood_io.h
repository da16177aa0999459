// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_LIKELIHOOD_IO_H
#define SML_IO_LIKELIHOOD_IO_H

/// \file likelihood_io.h
/// Per-view class likelihoods: NumPy .npy scores (H, W, C) or 8-bit label PNGs.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace sml {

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
  void accumulate(int x, int y, float weight, float* out) const;

  /// Score of class c at pixel (x, y), with the conventions of accumulate().
  float score(int x, int y, int c) const;

  /// The class with the largest score at (x, y), or -1 if unknown.
  int argmax(int x, int y) const;

  float hard_confidence = 0.9f;

  // Construction, used by the readers and the synthesizer.
  static Likelihood_image from_float32(int width, int height, int num_classes, std::vector<float> data);
  static Likelihood_image from_float16(int width, int height, int num_classes, std::vector<std::uint16_t> data);
  static Likelihood_image from_uint8(int width, int height, int num_classes, std::vector<std::uint8_t> data);
  static Likelihood_image from_labels(int width, int height, int num_classes, std::vector<std::uint8_t> labels);

  /// Raw storage (row-major, C fastest; one byte per pixel for hard labels).
  const std::vector<std::uint8_t>& bytes() const { return m_bytes; }

private:
  int m_width = 0, m_height = 0, m_num_classes = 0;
  Storage m_storage = Storage::float32;
  std::vector<std::uint8_t> m_bytes;
};

/// Reads likelihoods/<stem>.npy (dtype float32, float16 or uint8, shape
/// (H, W, C), C-order, C == num_classes) or likelihoods/<stem>.png (8-bit
/// label image, values < num_classes or 255).
/// \throws Input_error naming the file and the field (dtype, shape, value) that is wrong.
Likelihood_image read_likelihood_image(const std::filesystem::path& path, int num_classes);

/// Writes a float32 (H, W, C) .npy file (atomically).
void write_npy_float32(const std::filesystem::path& path, int height, int width, int channels, const float* data);
/// Writes a uint8 (H, W, C) .npy file (atomically).
void write_npy_uint8(const std::filesystem::path& path, int height, int width, int channels, const std::uint8_t* data);

} // namespace sml

#endif // SML_IO_LIKELIHOOD_IO_H
