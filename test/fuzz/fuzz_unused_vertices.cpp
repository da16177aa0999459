// SPDX-License-Identifier: GPL-3.0-or-later
// Invariance, not only survival: the face-ID and depth buffers of a view must
// not change when vertices that no face uses are added, wherever they are
// (issue 16: one unused vertex at 1e7 used to clip near walls). The input
// makes a few triangles, a camera looking at them, and unused vertices whose
// positions reach up to 1e12 (the readers' bound); both backends render with
// and without them, and any difference aborts.
#include <sml/camera.h>
#include <sml/mesh.h>
#include <sml/visibility.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

struct Bytes
{
  const std::uint8_t* data;
  std::size_t size, at = 0;
  double unit()  // in [-1, 1]
  {
    const std::uint8_t b = at < size ? data[at++] : 0;
    return (double(b) - 127.5) / 127.5;
  }
};

bool same(const sml::Face_id_buffer& a, const sml::Face_id_buffer& b)
{
  if (a.face != b.face || a.subpixel_faces.size() != b.subpixel_faces.size()) return false;
  return std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)) == 0;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 12 || size > 512) return 0;
  Bytes in{data, size};
  sml::Triangle_arrays mesh;
  // Up to 6 triangles in a 10-unit box, 5 to 15 units in front of the camera.
  const int triangles = 1 + int(data[0] % 6);
  in.at = 1;
  for (int t = 0; t < triangles; ++t) {
    const auto base = std::uint32_t(mesh.points.size());
    for (int k = 0; k < 3; ++k) mesh.points.emplace_back(5 * in.unit(), 5 * in.unit(), 10 + 5 * in.unit());
    mesh.triangles.push_back({base, base + 1, base + 2});
  }
  sml::Triangle_arrays with_unused = mesh;
  const int unused = 1 + int((in.at < size ? data[in.at++] : 0) % 4);
  for (int u = 0; u < unused; ++u) {
    const double exponent = 12.0 * std::abs(in.unit());  // distances from 1 to 1e12
    const double scale = std::pow(10.0, exponent);
    with_unused.points.emplace_back(scale * in.unit(), scale * in.unit(), scale * in.unit());
  }
  sml::Camera camera;
  camera.model = sml::Camera_model::pinhole;
  camera.width = 48;
  camera.height = 32;
  camera.params = {40.0, 40.0, 24.0, 16.0};
  const sml::Pose pose;  // at the origin, looking down +z
  const sml::Visibility_context plain(mesh), extended(with_unused);
  for (const sml::Visibility_backend backend : {sml::Visibility_backend::rasterize, sml::Visibility_backend::ray_cast}) {
    sml::Visibility_options options;
    options.backend = backend;
    if (!same(plain.render(camera, pose, options), extended.render(camera, pose, options))) std::abort();
  }
  return 0;
}
