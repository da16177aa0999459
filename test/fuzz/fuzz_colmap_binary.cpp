// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP binary model: the first 4 bytes (little-endian) give the length n of
// cameras.bin (clamped to what follows), the next n bytes are cameras.bin and
// the rest is images.bin. Any outcome but a return or sml::Input_error is a bug.
#include "fuzz_input.h"

#include <sml/error.h>
#include <sml/io/colmap_binary.h>

#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const auto cameras = sml_fuzz::input_file("cameras.bin");
  static const auto images = sml_fuzz::input_file("images.bin");
  if (size < 4) return 0;
  const std::size_t n = std::min<std::size_t>(
    size - 4, std::size_t(data[0]) | std::size_t(data[1]) << 8 | std::size_t(data[2]) << 16 | std::size_t(data[3]) << 24);
  sml_fuzz::write_input(cameras, data + 4, n);
  sml_fuzz::write_input(images, data + 4 + n, size - 4 - n);
  try {
    (void)sml::read_colmap_binary(cameras, images);
  } catch (const sml::Input_error&) {
  }
  return 0;
}
