// SPDX-License-Identifier: GPL-3.0-or-later
// "gravity": the handcrafted class orientations of Blaha et al. 2017 (gravity_prior.h).
#include "pipeline/builtin_priors.h"

#include <sml/priors/gravity_prior.h>

namespace sml::internal {

Prior_entry gravity_prior_entry()
{
  return Prior_entry{
    /* name */ "gravity",
    /* description */
    "Blaha et al. 2017: each class prefers an orientation to the up vector (--up, else the cameras'; classes.txt, --orientation)",
    /* default_weights */ {0.4, 1.0, 1.0},
    /* needs_coarse */ {},
    /* costs */
    [](const Prior_input& in, Labeling_report&) {
      return gravity_prior(in.geometry.normals, class_orientations(in.classes), prior_frame(in).up);
    },
    /* parameters */ {}};
}

} // namespace sml::internal
