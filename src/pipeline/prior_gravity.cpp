// SPDX-License-Identifier: GPL-3.0-or-later
// "gravity": the handcrafted class orientations of Blaha et al. 2017 (gravity_prior.h).
#include "pipeline/builtin_priors.h"

#include <sml/priors/gravity_prior.h>

namespace sml::internal {

Prior_entry gravity_prior_entry()
{
  Prior_entry e;
  e.name = "gravity";
  e.description = "Blaha et al. 2017: each class prefers an orientation to the up vector (classes.txt, --orientation)";
  e.default_weights = {0.4, 1.0, 1.0};
  e.costs = [](const Prior_input& in, Labeling_report&) {
    return gravity_prior(in.geometry.normals, class_orientations(in.classes), in.options.up);
  };
  return e;
}

} // namespace sml::internal
