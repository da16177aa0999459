// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/robust_normal_prior.h>

#include "priors/input_checks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sml {
namespace {

void check_robust_options(const Robust_prior_options& o)
{
  if (!std::isfinite(o.confidence_exponent) || o.confidence_exponent < 0.0)
    throw std::invalid_argument("robust_normal_prior: confidence_exponent must be finite and >= 0");
  if (!std::isfinite(o.pseudo_count) || o.pseudo_count < 0.0)
    throw std::invalid_argument("robust_normal_prior: pseudo_count must be finite and >= 0");
}

// Per cell of one lattice level: the class totals n_kl and the cell total n_k,
// computed once so that the per-face loop only reads.
struct Level
{
  Local_normal_histograms h;
  std::vector<double> class_totals; // num_cells x L
  std::vector<double> cell_totals;  // num_cells
};

Level make_level(Local_normal_histograms h)
{
  Level level;
  const std::size_t L = std::size_t(h.num_classes);
  level.class_totals.assign(h.num_cells() * L, 0.0);
  level.cell_totals.assign(h.num_cells(), 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, h.num_cells(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      std::uint64_t total = 0; // integer sum: exact, the same in any order
      for (std::size_t l = 0; l < L; ++l) {
        const std::uint64_t n = h.class_total(c, int(l));
        level.class_totals[c * L + l] = double(n);
        total += n;
      }
      level.cell_totals[c] = double(total);
    }
  });
  level.h = std::move(h);
  return level;
}

} // namespace

std::vector<double> robust_face_weights(const std::vector<float>& data_costs, const std::vector<int>& coarse_labels,
                                        int num_classes, const Robust_prior_options& options)
{
  const char* who = "robust_face_weights";
  check_robust_options(options);
  const std::size_t F = coarse_labels.size();
  internal::check_labels(who, coarse_labels, F, num_classes);
  const std::size_t L = std::size_t(num_classes);
  if (data_costs.size() != F * L)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(data_costs.size()) + " data costs for " +
                                std::to_string(F) + " faces x " + std::to_string(L) + " classes");
  std::vector<double> weights(F, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 13), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      if (coarse_labels[f] < 0) continue;
      const float* c = data_costs.data() + f * L;
      const std::size_t best = std::size_t(std::min_element(c, c + L) - c);
      if (options.require_agreement && best != std::size_t(coarse_labels[f])) continue;
      if (options.confidence_exponent == 0.0) { weights[f] = 1.0; continue; }
      // p_l = exp(c_best - c_l) / sum: shifted by the smallest cost, so the exponentials do not underflow
      double sum = 0.0, second = 0.0;
      for (std::size_t l = 0; l < L; ++l) {
        const double e = std::exp(double(c[best]) - double(c[l]));
        sum += e;
        if (l != best) second = std::max(second, e);
      }
      if (!std::isfinite(sum)) throw std::invalid_argument(std::string(who) + ": data cost of face " +
                                                           std::to_string(f) + " is not finite");
      const double margin = (1.0 - second) / sum;
      weights[f] = std::pow(std::max(0.0, margin), options.confidence_exponent);
    }
  });
  return weights;
}

std::vector<float> robust_normal_prior(const std::vector<Eigen::Vector3d>& normals,
                                       const std::vector<Eigen::Vector3d>& centroids,
                                       const std::vector<int>& coarse_labels, const std::vector<float>& data_costs,
                                       int num_classes, const Local_prior_options& local,
                                       const Robust_prior_options& robust, Local_prior_stats* stats)
{
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t F = normals.size();
  if (coarse_labels.size() != F)
    throw std::invalid_argument("robust_normal_prior: " + std::to_string(coarse_labels.size()) + " labels for " +
                                std::to_string(F) + " normals");
  const std::vector<double> weights = robust_face_weights(data_costs, coarse_labels, num_classes, robust);
  const std::size_t L = std::size_t(num_classes);

  // The lattices, finest first; the last one is a single cell (the scene).
  std::vector<Level> levels;
  levels.push_back(make_level(
    build_local_normal_histograms(normals, centroids, coarse_labels, num_classes, local, weights, stats)));
  const double d0 = levels[0].h.cell_size;
  const auto single_cell = [](const Local_normal_histograms& h) {
    return h.grid_dims[0] <= 1 && h.grid_dims[1] <= 1 && h.grid_dims[2] <= 1;
  };
  if (robust.pseudo_count > 0.0 && F > 0) {
    Local_prior_options coarser = local;
    if (robust.multiscale) {
      for (double d = 2.0 * d0; !single_cell(levels.back().h); d *= 2.0) {
        coarser.cell_size = d;
        levels.push_back(make_level(
          build_local_normal_histograms(normals, centroids, coarse_labels, num_classes, coarser, weights)));
      }
    } else if (!single_cell(levels[0].h)) {
      // every centroid is less than grid_dims[a] * d0 from the origin along axis a
      const std::int64_t g = std::max({levels[0].h.grid_dims[0], levels[0].h.grid_dims[1], levels[0].h.grid_dims[2]});
      coarser.cell_size = double(g) * d0;
      levels.push_back(make_level(
        build_local_normal_histograms(normals, centroids, coarse_labels, num_classes, coarser, weights)));
    }
  }

  // tau in the units of the fixed-point counts: pseudo_count facets of mean weight.
  const Level& top = levels.back();
  double scene_total = 0.0;
  for (double n : top.cell_totals) scene_total += n; // one cell when blending, else ignored
  const std::size_t weighted_faces = tbb::parallel_reduce(
    tbb::blocked_range<std::size_t>(0, F, 1 << 14), std::size_t(0),
    [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
      for (std::size_t f = r.begin(); f != r.end(); ++f)
        n += weights[f] > 0.0 && has_normal_direction(normals[f]) ? 1 : 0;
      return n;
    },
    [](std::size_t a, std::size_t b) { return a + b; });
  if (stats) stats->counted_faces = weighted_faces;
  const double tau = weighted_faces > 0 ? robust.pseudo_count * scene_total / double(weighted_faces) : 0.0;
  const bool per_cell = local.normalization == Histogram_normalization::per_cell;
  const double cap = -std::log(local.epsilon);
  const int A = local.azimuth_bins;

  std::vector<float> costs(F * L, 0.0f);
  if (weighted_faces == 0) return costs; // nothing to learn from: no preference
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 12), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<double> p_az(L), p_inc(L), p_class(L); // per chunk, not per face
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const std::uint32_t bins = levels[0].h.face_bins[f];
      if (bins == Local_normal_histograms::no_normal) continue;
      const std::size_t az = bins & 0xFFFFu, inc = std::size_t(A) + (bins >> 16);
      // Joint probabilities p(az, l | cell), p(inc, l | cell), p(l | cell), from the coarsest level down.
      std::fill(p_az.begin(), p_az.end(), 0.0);
      std::fill(p_inc.begin(), p_inc.end(), 0.0);
      std::fill(p_class.begin(), p_class.end(), 0.0);
      for (std::size_t j = levels.size(); j-- > 0;) {
        const Level& level = levels[j];
        const std::size_t cell = level.h.face_cell[f];
        const double n = level.cell_totals[cell];
        const double t = j + 1 == levels.size() ? 0.0 : tau; // the top level has no parent
        if (n + t <= 0.0) continue;                          // no support here: keep the parent's
        for (std::size_t l = 0; l < L; ++l) {
          const std::uint64_t* b = level.h.block(cell, int(l));
          p_az[l] = (double(b[az]) + t * p_az[l]) / (n + t);
          p_inc[l] = (double(b[inc]) + t * p_inc[l]) / (n + t);
          p_class[l] = (level.class_totals[cell * L + l] + t * p_class[l]) / (n + t);
        }
      }
      float* out = costs.data() + f * L;
      for (std::size_t l = 0; l < L; ++l) {
        double p = 0.0;
        if (p_class[l] > 0.0) p = p_az[l] * p_inc[l] / (per_cell ? p_class[l] : p_class[l] * p_class[l]);
        out[l] = static_cast<float>(p > 0.0 ? std::min(cap, std::max(0.0, -std::log(p))) : cap);
      }
    }
  });
  if (stats) stats->cost_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() -
                                   stats->histogram_seconds;
  return costs;
}

} // namespace sml
