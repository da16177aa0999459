// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/colmap_cameras.h"

#include <sml/atomic_file.h>
#include <sml/error.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sml {
namespace internal {

void make_sparse_dir(const std::filesystem::path& sparse_dir)
{
  create_output_folders(sparse_dir);
}

std::map<int, const Camera*> distinct_cameras(const std::vector<View>& views, const char* who)
{
  std::map<int, const Camera*> cameras;
  for (const View& v : views) {
    auto [it, inserted] = cameras.emplace(v.camera.id, &v.camera);
    const Camera& c = *it->second;
    if (!inserted && (c.model != v.camera.model || c.width != v.camera.width || c.height != v.camera.height ||
                      c.params != v.camera.params))
      throw std::invalid_argument(std::string(who) + ": two different cameras share camera id " +
                                  std::to_string(v.camera.id));
  }
  return cameras;
}

double quaternion_norm(const double* q)
{
  double largest = 0.0;
  for (int k = 0; k < 4; ++k) largest = std::max(largest, std::abs(q[k]));
  if (!(largest > 0.0)) return 0.0;
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) sum += (q[k] / largest) * (q[k] / largest);
  return largest * std::sqrt(sum);
}

} // namespace internal
} // namespace sml
