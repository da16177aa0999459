// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh loading path: CGAL's PLY/OFF reader, triangulation, index checks,
// repeated-index copies, the manifold test, orient_polygon_soup and the
// Surface_mesh. The first byte picks the format (even: .ply, odd: .off).
#include "fuzz_input.h"

#include <sml/error.h>
#include <sml/io/scene_io.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 1 || size > 4096) return 0; // large inputs only slow the search down
  static const auto ply = sml_fuzz::input_file("m.ply");
  static const auto off = sml_fuzz::input_file("m.off");
  const auto& path = (data[0] & 1) ? off : ply;
  sml_fuzz::write_input(path, data + 1, size - 1);
  try {
    sml::Mesh_read_report report;
    (void)sml::read_mesh(path, &report);
  } catch (const sml::Input_error&) {
  }
  return 0;
}
