// SPDX-License-Identifier: GPL-3.0-or-later
// "global": one von Mises-Fisher normal distribution per class over the whole
// scene, from the coarse labeling (Romanoni et al. 2017, global_normal_prior.h).
#include "pipeline/builtin_priors.h"

namespace sml::internal {

Prior_entry global_prior_entry()
{
  return Prior_entry{
    /* name */ "global",
    /* description */ "Romanoni et al. 2017: one normal distribution per class over the scene, from a coarse labeling",
    /* default_weights */ {0.2, 0.4, 0.4},
    /* needs_coarse */ [](const Labeling_options&) { return true; },
    /* costs */
    [](const Prior_input& in, Labeling_report&) {
      return global_normal_prior(in.geometry.normals, in.coarse_labels, in.num_classes(), in.options.global);
    },
    /* parameters */ {}};
}

} // namespace sml::internal
