// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SRC_SEGMENTATION_NETWORK_SCORES_H
#define SML_SRC_SEGMENTATION_NETWORK_SCORES_H

// Private to sml_segmentation: the pieces of scores_from_network_output that
// Segmentation_model shares.

#include <sml/segmentation.h>

#include <vector>

namespace sml::internal {

/// One axis of a bilinear resampling, as cv::resize (INTER_LINEAR) does it:
/// the centre of output pixel d sits at (d + 0.5) * in / out - 0.5 in input
/// pixels; outside [0, in - 1] the border pixel is repeated.
struct Bilinear_taps
{
  std::vector<int> i0, i1;
  std::vector<float> w1;  ///< weight of i1; i0 gets 1 - w1
};
Bilinear_taps bilinear_taps(int in, int out);

/// scores_from_network_output with the per-pixel class masses at the
/// network's resolution kept in `scratch` (reused from call to call: fresh
/// memory costs page faults).
Likelihood_image scores_from_network_output(const float* values, int channels, int width, int height, bool logits,
                                            const Segmentation_class_map& map, int out_width, int out_height,
                                            const Segmentation_options& options, std::vector<float>& scratch);

} // namespace sml::internal

#endif // SML_SRC_SEGMENTATION_NETWORK_SCORES_H
