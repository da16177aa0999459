// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP text model: the input is split at the first NUL byte into cameras.txt
// and images.txt. Any outcome but a return or sml::Input_error is a bug.
#include "fuzz_input.h"

#include <sml/error.h>
#include <sml/io/scene_io.h>

#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const auto cameras = sml_fuzz::input_file("cameras.txt");
  static const auto images = sml_fuzz::input_file("images.txt");
  const std::uint8_t* split = std::find(data, data + size, std::uint8_t(0));
  sml_fuzz::write_input(cameras, data, std::size_t(split - data));
  const std::uint8_t* rest = split == data + size ? split : split + 1;
  sml_fuzz::write_input(images, rest, std::size_t(data + size - rest));
  try {
    (void)sml::read_colmap_text(cameras, images);
  } catch (const sml::Input_error&) {
  }
  return 0;
}
