// SPDX-License-Identifier: GPL-3.0-or-later
// The .npy likelihood reader (header dict, dtypes, shape, body checks), 4 classes.
#include "fuzz_input.h"

#include <sml/error.h>
#include <sml/io/likelihood_io.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const auto npy = sml_fuzz::input_file("l.npy");
  sml_fuzz::write_input(npy, data, size);
  try {
    (void)sml::read_likelihood_image(npy, 4);
  } catch (const sml::Input_error&) {
  }
  return 0;
}
