// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/global_normal_prior.h>

#include "priors/input_checks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sml {
namespace {

void check_options(const char* who, const Global_prior_options& o)
{
  if (!(o.max_angular_deviation >= 0.0) || !(o.min_angular_deviation > 0.0) ||
      !std::isfinite(o.min_angular_deviation))
    throw std::invalid_argument(std::string(who) +
                                ": max_angular_deviation must be >= 0 and min_angular_deviation finite and > 0");
  internal::check_epsilon(who, o.epsilon);
}

// log of the von Mises-Fisher density on the unit sphere at cosine t = mu.n,
// kappa / (4 pi sinh kappa) exp(kappa t), written as
// kappa / (2 pi (1 - exp(-2 kappa))) exp(kappa (t - 1)) so that it neither
// overflows for a large kappa nor loses its digits for a small one.
double log_vmf_density(double kappa, double t)
{
  return std::log(kappa) - std::log(2.0 * M_PI) - std::log1p(-std::exp(-2.0 * kappa)) + kappa * (t - 1.0);
}

const double log_uniform_density = -std::log(4.0 * M_PI);

} // namespace

std::vector<Class_normal_statistics> class_normal_statistics(const std::vector<Eigen::Vector3d>& normals,
                                                             const std::vector<int>& labels, int num_classes,
                                                             const Global_prior_options& options,
                                                             const std::vector<double>& face_weights)
{
  const char* who = "global_normal_prior";
  const std::size_t F = normals.size();
  internal::check_labels(who, labels, F, num_classes);
  internal::check_face_weights(who, face_weights, F);
  check_options(who, options);
  const std::size_t L = std::size_t(num_classes);

  // Floating-point sums depend on their order: each fixed block of faces is
  // summed by one task, and the blocks are added in their order, so the result
  // is the same for any number of threads.
  const std::size_t block_size = 1 << 14;
  const std::size_t num_blocks = (F + block_size - 1) / block_size;
  std::vector<Eigen::Vector4d> partial(num_blocks * L, Eigen::Vector4d::Zero()); // (S_l, W_l) per block
  tbb::parallel_for(std::size_t(0), num_blocks, [&](std::size_t blk) {
    Eigen::Vector4d* acc = partial.data() + blk * L;
    const std::size_t end = std::min(F, (blk + 1) * block_size);
    for (std::size_t f = blk * block_size; f < end; ++f) {
      if (labels[f] < 0 || !has_normal_direction(normals[f])) continue;
      const double w = face_weights.empty() ? 1.0 : face_weights[f];
      acc[labels[f]].head<3>() += w * normals[f].normalized();
      acc[labels[f]][3] += w;
    }
  });
  std::vector<Eigen::Vector4d> total(L, Eigen::Vector4d::Zero());
  for (std::size_t blk = 0; blk < num_blocks; ++blk)
    for (std::size_t l = 0; l < L; ++l) total[l] += partial[blk * L + l];

  const double kappa_max = 2.0 / (options.min_angular_deviation * options.min_angular_deviation);
  std::vector<Class_normal_statistics> stats(L);
  for (std::size_t l = 0; l < L; ++l) {
    Class_normal_statistics& s = stats[l];
    s.weight = total[l][3];
    const double length = total[l].head<3>().norm();
    if (!(s.weight > 0.0) || !(length > 0.0)) continue;
    s.mean_direction = total[l].head<3>() / length;
    s.mean_resultant_length = std::min(1.0, length / s.weight);
    s.angular_deviation = std::sqrt(2.0 * (1.0 - s.mean_resultant_length));
    s.informative = s.angular_deviation <= options.max_angular_deviation;
    if (s.informative) {
      const double r = s.mean_resultant_length;
      const double one_minus_r2 = 1.0 - r * r;
      s.concentration = one_minus_r2 > 0.0 ? std::min(kappa_max, r * (3.0 - r * r) / one_minus_r2) : kappa_max;
      // kappa -> 0 is the uniform density; below this the vMF formula only adds rounding.
      if (s.concentration < 1e-9) s.informative = false;
    }
    if (!s.informative) s.concentration = 0.0;
  }
  return stats;
}

std::vector<float> global_normal_costs(const std::vector<Eigen::Vector3d>& normals,
                                       const std::vector<Class_normal_statistics>& statistics,
                                       const Global_prior_options& options)
{
  check_options("global_normal_costs", options);
  if (statistics.empty()) throw std::invalid_argument("global_normal_costs: no classes");
  const std::size_t F = normals.size();
  const std::size_t L = statistics.size();
  const double cap = -std::log(options.epsilon);
  std::vector<float> costs(F * L);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 12), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<double> log_density(L);
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      float* out = costs.data() + f * L;
      if (!has_normal_direction(normals[f])) {
        std::fill(out, out + L, 0.0f);
        continue;
      }
      const Eigen::Vector3d n = normals[f].normalized();
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < L; ++l) {
        const Class_normal_statistics& s = statistics[l];
        log_density[l] = s.informative ? log_vmf_density(s.concentration, s.mean_direction.dot(n))
                                       : log_uniform_density;
        best = std::max(best, log_density[l]);
      }
      double sum = 0.0;
      for (std::size_t l = 0; l < L; ++l) sum += std::exp(log_density[l] - best);
      const double log_normaliser = best + std::log(sum);
      for (std::size_t l = 0; l < L; ++l)
        out[l] = static_cast<float>(std::min(cap, log_normaliser - log_density[l]));
    }
  });
  return costs;
}

std::vector<float> global_normal_prior(const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& labels,
                                       int num_classes, const Global_prior_options& options,
                                       std::vector<Class_normal_statistics>* statistics,
                                       const std::vector<double>& face_weights)
{
  std::vector<Class_normal_statistics> s = class_normal_statistics(normals, labels, num_classes, options, face_weights);
  std::vector<float> costs = global_normal_costs(normals, s, options);
  if (statistics) *statistics = std::move(s);
  return costs;
}

} // namespace sml
