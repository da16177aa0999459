// SPDX-License-Identifier: GPL-3.0-or-later
#include "evaluation/view_comparison.h"

#include <sml/internal/label_pictures.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdlib>

namespace sml {
namespace internal {
namespace {

// Rows per block of the parallel loop: large enough that a block's private
// confusion matrix costs nothing, small enough to balance two threads on one view.
constexpr int rows_per_block = 32;

struct Block_counts
{
  std::vector<std::uint64_t> cells;  // C x (C + 1): column C is "unlabeled"
  std::uint64_t void_pixels = 0;
  std::uint64_t background_pixels = 0;
};

} // namespace

bool is_uniform_scaling(int camera_width, int camera_height, int width, int height)
{
  if (camera_width <= 0 || camera_height <= 0 || width <= 0 || height <= 0) return false;
  const long long W = camera_width, H = camera_height;
  return std::llabs(width * H - height * W) < W + H;
}

void compare_view(int width, int height, const std::uint8_t* gt, const std::int32_t* faces,
                  const std::vector<int>& labels, const std::vector<std::array<std::uint8_t, 3>>& colours,
                  View_evaluation& counts, cv::Mat* panels)
{
  const int C = int(colours.size());
  const std::size_t stride = std::size_t(C) + 1;
  const std::vector<cv::Vec3b> bgr = class_colours_bgr(colours);
  if (panels) panels->create(height, 3 * width, CV_8UC3);

  const int num_blocks = (height + rows_per_block - 1) / rows_per_block;
  std::vector<Block_counts> blocks(static_cast<std::size_t>(num_blocks));
  tbb::parallel_for(tbb::blocked_range<int>(0, num_blocks), [&](const tbb::blocked_range<int>& range) {
    for (int b = range.begin(); b != range.end(); ++b) {
      Block_counts& k = blocks[std::size_t(b)];
      k.cells.assign(std::size_t(C) * stride, 0);
      const int y_end = std::min(height, (b + 1) * rows_per_block);
      for (int y = b * rows_per_block; y < y_end; ++y) {
        const std::size_t row = std::size_t(y) * std::size_t(width);
        cv::Vec3b* out = panels ? panels->ptr<cv::Vec3b>(y) : nullptr;
        for (int x = 0; x < width; ++x) {
          const int g = gt[row + std::size_t(x)];
          const std::int32_t f = faces[row + std::size_t(x)];
          const int p = f < 0 ? -2 : labels[std::size_t(f)];  // -2: background, -1: unlabeled face
          if (g == 255)
            ++k.void_pixels;
          else if (p == -2)
            ++k.background_pixels;
          else
            ++k.cells[std::size_t(g) * stride + (p < 0 ? std::size_t(C) : std::size_t(p))];
          if (out) {
            out[x] = g == 255 ? picture_black : bgr[std::size_t(g)];
            out[width + x] = p == -2 ? picture_black : p == -1 ? unlabeled_grey : bgr[std::size_t(p)];
            out[2 * width + x] = p == -2 ? picture_black : g == 255 ? void_grey : g == p ? correct_green : wrong_red;
          }
        }
      }
    }
  });

  // Reduce in block order (integer counts: any order gives the same sums, but
  // a fixed one keeps the code obviously deterministic).
  counts.confusion = Confusion_matrix(C);
  counts.void_pixels = counts.background_pixels = counts.unlabeled_pixels = 0;
  for (const Block_counts& k : blocks) {
    counts.void_pixels += k.void_pixels;
    counts.background_pixels += k.background_pixels;
    for (int g = 0; g < C; ++g) {
      for (int p = 0; p < C; ++p) counts.confusion.add(g, p, k.cells[std::size_t(g) * stride + std::size_t(p)]);
      const std::uint64_t u = k.cells[std::size_t(g) * stride + std::size_t(C)];
      counts.confusion.add(g, -1, u);
      counts.unlabeled_pixels += u;
    }
  }
}

} // namespace internal
} // namespace sml
