// SPDX-License-Identifier: GPL-3.0-or-later
// "local": the paper's per-cell, per-class normal histograms (local_normal_prior.h).
#include "pipeline/builtin_priors.h"

#include <stdexcept>

namespace sml::internal {

Prior_entry local_prior_entry()
{
  return Prior_entry{
    /* name */ "local",
    /* description */
    "the paper's per-cell, per-class histograms of normal azimuth and inclination from a coarse labeling",
    /* default_weights */ {0.2, 0.2, 1.0},
    /* needs_coarse */ [](const Labeling_options& o) { return o.histograms_from == Histogram_source::coarse; },
    /* costs */
    [](const Prior_input& in, Labeling_report& report) {
      const std::vector<int>* labels = &in.coarse_labels;
      if (in.options.histograms_from == Histogram_source::ground_truth) {
        if (in.ground_truth.size() != in.num_faces())
          throw std::invalid_argument("histograms from ground truth: the scene has no gt_faces.txt for every face");
        labels = &in.ground_truth;
      }
      Local_prior_options local = in.options.local;
      if (!local.frame) local.frame = prior_frame(in);  // the scene's frame, not the file's axes
      std::vector<float> costs = local_normal_prior(in.geometry.normals, in.geometry.centroids, *labels,
                                                    in.num_classes(), local, &report.local);
      report.histogram_seconds = report.local.histogram_seconds;
      return costs;
    },
    /* parameters */ {}};  // report.json's "local" holds its options
}

} // namespace sml::internal
