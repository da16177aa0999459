// SPDX-License-Identifier: GPL-3.0-or-later
#include "priors/input_checks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sml {
namespace internal {

void check_labels(const char* who, const std::vector<int>& labels, std::size_t num_faces, int num_classes)
{
  if (num_classes < 1)
    throw std::invalid_argument(std::string(who) + ": num_classes must be >= 1, got " + std::to_string(num_classes));
  if (labels.size() != num_faces)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(num_faces) + " faces");
  // In parallel (a serial pass was a measurable part of the histogram time);
  // the error names the first bad face whatever the threads.
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  const std::size_t bad = tbb::parallel_reduce(
    tbb::blocked_range<std::size_t>(0, num_faces, 1 << 15), none,
    [&](const tbb::blocked_range<std::size_t>& r, std::size_t first) {
      for (std::size_t f = r.begin(); f != r.end() && f < first; ++f)
        if (labels[f] < -1 || labels[f] >= num_classes) return f;
      return first;
    },
    [](std::size_t a, std::size_t b) { return std::min(a, b); });
  if (bad != none)
    throw std::invalid_argument(std::string(who) + ": label " + std::to_string(labels[bad]) + " of face " +
                                std::to_string(bad) + " is outside [-1, " + std::to_string(num_classes) + ")");
}

void check_face_weights(const char* who, const std::vector<double>& weights, std::size_t num_faces)
{
  if (weights.empty()) return;
  if (weights.size() != num_faces)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(weights.size()) + " face weights for " +
                                std::to_string(num_faces) + " faces");
  for (std::size_t f = 0; f < num_faces; ++f)
    if (!std::isfinite(weights[f]) || weights[f] < 0.0)
      throw std::invalid_argument(std::string(who) + ": weight of face " + std::to_string(f) +
                                  " is not a finite number >= 0");
}

void check_epsilon(const char* who, double epsilon)
{
  if (!(epsilon > 0.0 && epsilon <= 1.0))
    throw std::invalid_argument(std::string(who) + ": epsilon must be in (0, 1]");
}

} // namespace internal
} // namespace sml
