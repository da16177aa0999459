// SPDX-License-Identifier: GPL-3.0-or-later
// "robust": the local histograms with confidence weights and shrinkage to
// larger cells (robust_normal_prior.h).
#include "pipeline/builtin_priors.h"

namespace sml::internal {

Prior_entry robust_prior_entry()
{
  return Prior_entry{
    /* name */ "robust",
    /* description */ "the local histograms weighted by data-term confidence and shrunk towards larger cells",
    /* default_weights */ {0.2, 0.2, 1.0},
    /* needs_coarse */ [](const Labeling_options&) { return true; },
    /* costs */
    [](const Prior_input& in, Labeling_report& report) {
      Local_prior_options local = in.options.local;
      if (!local.frame) local.frame = prior_frame(in);  // the scene's frame, not the file's axes
      std::vector<float> costs =
        robust_normal_prior(in.geometry.normals, in.geometry.centroids, in.coarse_labels, in.data_costs,
                            in.num_classes(), local, in.options.robust, &report.local);
      report.histogram_seconds = report.local.histogram_seconds;
      return costs;
    },
    /* parameters */
    [](const Labeling_options& o) {
      return std::vector<Prior_parameter>{{"confidence_exponent", o.robust.confidence_exponent, false},
                                          {"require_agreement", double(o.robust.require_agreement), true},
                                          {"pseudo_count", o.robust.pseudo_count, false},
                                          {"multiscale", double(o.robust.multiscale), true}};
    }};
}

} // namespace sml::internal
