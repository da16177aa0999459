// SPDX-License-Identifier: GPL-3.0-or-later
// classes.txt.
#include "fuzz_input.h"

#include <sml/error.h>
#include <sml/io/scene_io.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const auto classes = sml_fuzz::input_file("classes.txt");
  sml_fuzz::write_input(classes, data, size);
  try {
    (void)sml::read_classes(classes);
  } catch (const sml::Input_error&) {
  }
  return 0;
}
