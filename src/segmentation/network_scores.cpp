// SPDX-License-Identifier: GPL-3.0-or-later
// From a network's output (NCHW logits or probabilities) to the scene
// classes' scores at the size the data term wants: softmax, the class map,
// the ignored mass, bilinear resampling, the storage.
#include <sml/segmentation.h>

#include "segmentation/network_scores.h"

#include <opencv2/core.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace sml {

namespace {

/// Storage for the scores (tens of MB a view, written once, then read by the
/// data term or written to a file). On Linux it asks for transparent huge
/// pages: a fresh 4 KiB page costs a page fault, and on the project's virtual
/// machine 50 MB of them took 0.19 s, in 2 MiB pages 0.005 s (doc/performance.md,
/// "Segmentation"). Elsewhere, or when the kernel says no, plain pages.
std::shared_ptr<std::uint8_t> large_buffer(std::size_t bytes)
{
  constexpr std::size_t huge = std::size_t(2) << 20;
  if (bytes >= 2 * huge) {
    const std::size_t rounded = (bytes + huge - 1) / huge * huge;
    if (void* p = std::aligned_alloc(huge, rounded)) {
#ifdef __linux__
      ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure only costs the page faults
#endif
      return std::shared_ptr<std::uint8_t>(static_cast<std::uint8_t*>(p), [](std::uint8_t* q) { std::free(q); });
    }
  }
  // Small, or aligned_alloc failed: operator new (throws std::bad_alloc).
  return std::shared_ptr<std::uint8_t>(new std::uint8_t[std::max<std::size_t>(bytes, 1)],
                                       std::default_delete<std::uint8_t[]>());
}

} // namespace

namespace internal {

Bilinear_taps bilinear_taps(int in, int out)
{
  Bilinear_taps t;
  t.i0.resize(std::size_t(out));
  t.i1.resize(std::size_t(out));
  t.w1.resize(std::size_t(out));
  const double scale = double(in) / double(out);
  for (int d = 0; d < out; ++d) {
    const double f = (d + 0.5) * scale - 0.5;
    int i = int(std::floor(f));
    double a = f - i;
    if (i < 0) {
      i = 0;
      a = 0;
    }
    if (i >= in - 1) {
      i = in - 1;
      a = 0;
    }
    t.i0[std::size_t(d)] = i;
    t.i1[std::size_t(d)] = std::min(i + 1, in - 1);
    t.w1[std::size_t(d)] = float(a);
  }
  return t;
}

Likelihood_image scores_from_network_output(const float* values, int channels, int width, int height, bool logits,
                                            const Segmentation_class_map& map, int out_width, int out_height,
                                            const Segmentation_options& options, std::vector<float>& mass)
{
  using Storage = Likelihood_image::Storage;
  if (!values || channels <= 0 || width <= 0 || height <= 0 || out_width <= 0 || out_height <= 0)
    throw std::invalid_argument("scores_from_network_output: empty input or output");
  if (std::size_t(channels) != map.target.size())
    throw std::invalid_argument("scores_from_network_output: " + std::to_string(channels) +
                                " channels, the class map has " + std::to_string(map.target.size()));
  if (map.num_classes <= 0) throw std::invalid_argument("scores_from_network_output: no scene class");
  if (options.storage == Storage::hard_labels)
    throw std::invalid_argument("scores_from_network_output: scores cannot be stored as hard labels");
  const int C = map.num_classes;
  const int K = C + 1;  // the scene classes, then the ignored mass
  const std::size_t HW = std::size_t(width) * std::size_t(height);
  std::vector<int> slot(static_cast<std::size_t>(channels));
  for (int k = 0; k < channels; ++k) {
    const int t = map.target[std::size_t(k)];
    if (t >= C || t < -1) throw std::invalid_argument("scores_from_network_output: bad target in the class map");
    slot[std::size_t(k)] = t >= 0 ? t : C;
  }

  // Per network pixel: the probability mass of each scene class and the
  // ignored mass, interleaved (K floats per pixel), summing to 1. A pixel
  // whose values are not finite gets ignored mass 1 (no evidence).
  mass.assign(HW * std::size_t(K), 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    std::vector<float> top(static_cast<std::size_t>(width)), sum(static_cast<std::size_t>(width));
    for (int y = rows.begin(); y != rows.end(); ++y) {
      float* dst = mass.data() + std::size_t(y) * std::size_t(width) * std::size_t(K);
      const float* src = values + std::size_t(y) * std::size_t(width);
      std::fill(sum.begin(), sum.end(), 0.f);
      if (logits) {
        std::fill(top.begin(), top.end(), -std::numeric_limits<float>::infinity());
        for (int k = 0; k < channels; ++k) {
          const float* v = src + std::size_t(k) * HW;
          for (int x = 0; x < width; ++x) top[std::size_t(x)] = std::max(top[std::size_t(x)], v[x]);
        }
        for (int k = 0; k < channels; ++k) {
          const float* v = src + std::size_t(k) * HW;
          const int s = slot[std::size_t(k)];
          for (int x = 0; x < width; ++x) {
            const float e = std::exp(v[x] - top[std::size_t(x)]);
            dst[std::size_t(x) * K + s] += e;
            sum[std::size_t(x)] += e;
          }
        }
      } else {
        for (int k = 0; k < channels; ++k) {
          const float* v = src + std::size_t(k) * HW;
          const int s = slot[std::size_t(k)];
          for (int x = 0; x < width; ++x) {
            const float p = v[x] > 0.f ? v[x] : 0.f;  // NaN and negatives add nothing
            dst[std::size_t(x) * K + s] += p;
            sum[std::size_t(x)] += p;
          }
        }
      }
      for (int x = 0; x < width; ++x) {
        float* m = dst + std::size_t(x) * K;
        const float total = sum[std::size_t(x)];
        if (total > 0.f && std::isfinite(total)) {
          const float inv = 1.f / total;
          for (int j = 0; j < K; ++j) m[j] *= inv;
        } else {
          for (int j = 0; j < C; ++j) m[j] = 0.f;
          m[C] = 1.f;
        }
      }
    }
  });

  // Resampled to the output size, separably as cv::resize does (each source
  // row resampled along x once, then output rows between two such rows),
  // then per output pixel: no evidence where the ignored share exceeds the
  // threshold, else the kept mass renormalised.
  const Bilinear_taps tx = bilinear_taps(width, out_width), ty = bilinear_taps(height, out_height);
  const std::size_t out_values = std::size_t(out_width) * std::size_t(out_height) * std::size_t(C);
  const std::size_t value_bytes = options.storage == Storage::float32 ? 4 : options.storage == Storage::float16 ? 2 : 1;
  const std::shared_ptr<std::uint8_t> storage = large_buffer(out_values * value_bytes);
  float* const f32 = reinterpret_cast<float*>(storage.get());
  std::uint16_t* const f16 = reinterpret_cast<std::uint16_t*>(storage.get());
  std::uint8_t* const u8 = storage.get();
  const float max_ignored = options.max_ignored;
  const std::size_t row_values = std::size_t(out_width) * std::size_t(K);
  const std::size_t row_values_out = std::size_t(out_width) * std::size_t(C);
  tbb::parallel_for(tbb::blocked_range<int>(0, out_height), [&](const tbb::blocked_range<int>& rows) {
    // Two source rows resampled along x, by source row index (-1: none yet).
    std::vector<float> cache[2] = {std::vector<float>(row_values), std::vector<float>(row_values)};
    int cached[2] = {-1, -1};
    std::vector<float> v(static_cast<std::size_t>(K));
    std::vector<float> row_buffer(options.storage == Storage::float32 ? 0 : row_values_out);
    auto row_along_x = [&](int i) -> const float* {
      for (int k = 0; k < 2; ++k)
        if (cached[k] == i) return cache[k].data();
      const int k = cached[0] == -1 || (cached[1] != -1 && cached[0] < cached[1]) ? 0 : 1;  // the older row
      const float* src = mass.data() + std::size_t(i) * std::size_t(width) * K;
      float* dst = cache[k].data();
      for (int x = 0; x < out_width; ++x) {
        const float w = tx.w1[std::size_t(x)];
        const float* a = src + std::size_t(tx.i0[std::size_t(x)]) * K;
        const float* b = src + std::size_t(tx.i1[std::size_t(x)]) * K;
        for (int j = 0; j < K; ++j) dst[std::size_t(x) * K + j] = a[j] + w * (b[j] - a[j]);
      }
      cached[k] = i;
      return dst;
    };
    for (int y = rows.begin(); y != rows.end(); ++y) {
      const float wy = ty.w1[std::size_t(y)];
      const float* r0 = row_along_x(ty.i0[std::size_t(y)]);
      const float* r1 = row_along_x(ty.i1[std::size_t(y)]);
      const std::size_t o_row = std::size_t(y) * row_values_out;
      float* row = options.storage == Storage::float32 ? f32 + o_row : row_buffer.data();
      for (int x = 0; x < out_width; ++x) {
        const float* a = r0 + std::size_t(x) * K;
        const float* b = r1 + std::size_t(x) * K;
        float kept = 0.f;
        for (int j = 0; j < K; ++j) {
          v[std::size_t(j)] = a[j] + wy * (b[j] - a[j]);
          if (j < C) kept += v[std::size_t(j)];
        }
        const float ignored = v[std::size_t(C)];
        const bool evidence = kept > 0.f && !(ignored > max_ignored * (kept + ignored));
        // A division, not a product with 1 / kept: a class alone gets exactly 1.
        const float norm = evidence ? kept : std::numeric_limits<float>::infinity();
        float* o = row + std::size_t(x) * std::size_t(C);
        for (int c = 0; c < C; ++c) o[c] = v[std::size_t(c)] / norm;
      }
      // float16: OpenCV's conversion, vectorised where the CPU has F16C and
      // rounding to nearest even as internal::float_to_half does (a test
      // checks that they agree), about 20 times faster than calling it.
      switch (options.storage) {
      case Storage::float16: {
        const cv::Mat from(1, int(row_values_out), CV_32F, row);
        cv::Mat to(1, int(row_values_out), CV_16F, f16 + o_row);
        from.convertTo(to, CV_16F);
        break;
      }
      case Storage::uint8:
        for (std::size_t i = 0; i < row_values_out; ++i)
          u8[o_row + i] = std::uint8_t(std::lround(std::min(1.f, row[i]) * 255.f));
        break;
      default: break;
      }
    }
  });
  return Likelihood_image::from_shared(out_width, out_height, C, options.storage, storage, out_values * value_bytes);
}

} // namespace internal

Likelihood_image scores_from_network_output(const float* values, int channels, int width, int height, bool logits,
                                            const Segmentation_class_map& map, int out_width, int out_height,
                                            const Segmentation_options& options)
{
  std::vector<float> scratch;
  return internal::scores_from_network_output(values, channels, width, height, logits, map, out_width, out_height,
                                              options, scratch);
}

} // namespace sml
