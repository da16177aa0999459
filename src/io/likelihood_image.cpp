// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/io/likelihood_io.h>

#include <stdexcept>
#include <string>

namespace sml {

namespace internal {

std::uint16_t float_to_half(float f)
{
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint16_t sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  const std::uint32_t abs = x & 0x7fffffffu;
  if (abs >= 0x7f800000u) // inf or NaN (keep NaN a NaN)
    return static_cast<std::uint16_t>(sign | 0x7c00u | (abs > 0x7f800000u ? 0x200u : 0u));
  if (abs >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u); // rounds to >= 65520: inf
  if (abs < 0x38800000u) {
    // Subnormal half (or zero): value / 2^-24, rounded to nearest even.
    float a;
    std::memcpy(&a, &abs, 4);
    const float scaled = a * 16777216.0f; // exact: a power-of-two scale
    std::uint32_t m = static_cast<std::uint32_t>(scaled);
    const float rest = scaled - float(m);
    if (rest > 0.5f || (rest == 0.5f && (m & 1u))) ++m;
    return static_cast<std::uint16_t>(sign | m); // m == 0x400 is the smallest normal, as it should be
  }
  // Normal: rebias the exponent, round the 13 dropped mantissa bits to nearest even.
  std::uint32_t h = ((abs >> 13) - ((127u - 15u) << 10));
  const std::uint32_t dropped = abs & 0x1fffu;
  if (dropped > 0x1000u || (dropped == 0x1000u && (h & 1u))) ++h;
  return static_cast<std::uint16_t>(sign | h);
}

} // namespace internal

namespace {

void check_size(const char* what, int width, int height, int num_classes, std::size_t values, std::size_t per_pixel)
{
  if (width <= 0 || height <= 0 || num_classes <= 0)
    throw std::invalid_argument(std::string(what) + ": width, height and number of classes must be positive");
  const std::size_t expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * per_pixel;
  if (values != expected)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(values) + " values, expected " +
                                std::to_string(expected));
}

std::size_t bytes_per_pixel(Likelihood_image::Storage s, int num_classes)
{
  switch (s) {
  case Likelihood_image::Storage::float32: return 4 * std::size_t(num_classes);
  case Likelihood_image::Storage::float16: return 2 * std::size_t(num_classes);
  case Likelihood_image::Storage::uint8: return std::size_t(num_classes);
  case Likelihood_image::Storage::hard_labels: return 1;
  }
  return 0;
}

} // namespace

Likelihood_image Likelihood_image::from_bytes(int width, int height, int num_classes, Storage storage,
                                              std::vector<std::uint8_t> bytes)
{
  check_size("Likelihood_image::from_bytes", width, height, num_classes, bytes.size(),
             bytes_per_pixel(storage, num_classes));
  Likelihood_image image;
  image.m_width = width;
  image.m_height = height;
  image.m_num_classes = num_classes;
  image.m_storage = storage;
  auto owned = std::make_shared<const std::vector<std::uint8_t>>(std::move(bytes));
  image.m_size = owned->size();
  image.m_data = std::shared_ptr<const std::uint8_t>(owned, owned->data());  // aliasing: owns the vector
  return image;
}

Likelihood_image Likelihood_image::from_shared(int width, int height, int num_classes, Storage storage,
                                               std::shared_ptr<const std::uint8_t> data, std::size_t size)
{
  check_size("Likelihood_image::from_shared", width, height, num_classes, size, bytes_per_pixel(storage, num_classes));
  if (!data) throw std::invalid_argument("Likelihood_image::from_shared: no data");
  Likelihood_image image;
  image.m_width = width;
  image.m_height = height;
  image.m_num_classes = num_classes;
  image.m_storage = storage;
  image.m_data = std::move(data);
  image.m_size = size;
  return image;
}

Likelihood_image Likelihood_image::from_float32(int width, int height, int num_classes, std::vector<float> data)
{
  check_size("Likelihood_image::from_float32", width, height, num_classes, data.size(), std::size_t(num_classes));
  std::vector<std::uint8_t> bytes(data.size() * 4);
  std::memcpy(bytes.data(), data.data(), bytes.size());
  return from_bytes(width, height, num_classes, Storage::float32, std::move(bytes));
}

Likelihood_image Likelihood_image::from_float16(int width, int height, int num_classes,
                                                std::vector<std::uint16_t> data)
{
  check_size("Likelihood_image::from_float16", width, height, num_classes, data.size(), std::size_t(num_classes));
  std::vector<std::uint8_t> bytes(data.size() * 2);
  std::memcpy(bytes.data(), data.data(), bytes.size());
  return from_bytes(width, height, num_classes, Storage::float16, std::move(bytes));
}

Likelihood_image Likelihood_image::from_uint8(int width, int height, int num_classes, std::vector<std::uint8_t> data)
{
  return from_bytes(width, height, num_classes, Storage::uint8, std::move(data));
}

Likelihood_image Likelihood_image::from_labels(int width, int height, int num_classes,
                                               std::vector<std::uint8_t> labels)
{
  check_size("Likelihood_image::from_labels", width, height, num_classes, labels.size(), 1);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] != 255 && labels[i] >= num_classes)
      throw std::invalid_argument("Likelihood_image::from_labels: pixel " + std::to_string(i) + " has label " +
                                  std::to_string(labels[i]) + ", expected < " + std::to_string(num_classes) +
                                  " or 255");
  return from_bytes(width, height, num_classes, Storage::hard_labels, std::move(labels));
}

} // namespace sml
