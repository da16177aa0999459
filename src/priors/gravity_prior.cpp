// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/gravity_prior.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace sml {

std::vector<float> gravity_prior(const std::vector<Eigen::Vector3d>& normals,
                                 const std::vector<Class_orientation>& orientations, const Eigen::Vector3d& up)
{
  if (orientations.empty()) throw std::invalid_argument("gravity_prior: no classes");
  if (!has_normal_direction(up)) throw std::invalid_argument("gravity_prior: the up vector must be finite and non-zero");
  const Eigen::Vector3d g = up.normalized();
  const std::size_t F = normals.size();
  const std::size_t L = orientations.size();
  std::vector<float> costs(F * L);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 13), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      float* out = costs.data() + f * L;
      const Eigen::Vector3d& n = normals[f];
      if (!has_normal_direction(n)) {
        std::fill(out, out + L, 0.0f);
        continue;
      }
      const double c = std::min(1.0, std::max(-1.0, n.dot(g) / n.norm()));
      for (std::size_t l = 0; l < L; ++l) {
        double cost = 0.0;
        switch (orientations[l]) {
          case Class_orientation::up: cost = 0.5 * (1.0 - c); break;
          case Class_orientation::down: cost = 0.5 * (1.0 + c); break;
          case Class_orientation::horizontal: cost = std::abs(c); break;
          case Class_orientation::none: cost = 0.0; break;
        }
        out[l] = static_cast<float>(cost);
      }
    }
  });
  return costs;
}

Class_orientation default_class_orientation(const std::string& class_name)
{
  std::string name = class_name;
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (name == "ground") return Class_orientation::up;
  if (name == "wall") return Class_orientation::horizontal;
  return Class_orientation::none;
}

std::vector<Class_orientation> class_orientations(const std::vector<Class_info>& classes)
{
  std::vector<Class_orientation> out;
  out.reserve(classes.size());
  for (const Class_info& c : classes) out.push_back(c.orientation ? *c.orientation : default_class_orientation(c.name));
  return out;
}

} // namespace sml
