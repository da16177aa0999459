// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_EVALUATION_VIEW_COMPARISON_H
#define SML_EVALUATION_VIEW_COMPARISON_H

// Internal to sml_evaluation: the pixel-by-pixel comparison of one rendered
// view with its ground-truth image, and the three-panel picture of it.

#include <sml/evaluation.h>

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace sml {
namespace internal {

/// Counts of one view: the confusion matrix of the scored pixels and the
/// pixels left out, and (when `panels` is not null) the picture
/// ground truth | prediction | errors, `3 * width` x `height`, BGR.
/// \param gt the ground-truth labels, `width * height`, already validated (< C or 255)
/// \param faces the rendered face IDs, `width * height`, -1 = background
/// \param labels one label per face, in [-1, C)
/// \param colours the class colours, RGB
void compare_view(int width, int height, const std::uint8_t* gt, const std::int32_t* faces,
                  const std::vector<int>& labels, const std::vector<std::array<std::uint8_t, 3>>& colours,
                  View_evaluation& counts, cv::Mat* panels);

/// Whether an image of `width` x `height` is the `camera_width` x
/// `camera_height` image scaled by one factor, each side rounded to whole
/// pixels in any direction: with w = s W + e1, h = s H + e2, |e1|, |e2| < 1,
/// |w H - h W| = |e1 H - e2 W| < W + H.
bool is_uniform_scaling(int camera_width, int camera_height, int width, int height);

} // namespace internal
} // namespace sml

#endif // SML_EVALUATION_VIEW_COMPARISON_H
