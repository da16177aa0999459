// SPDX-License-Identifier: GPL-3.0-or-later
// "local_gravity" (issue 13): the local prior plus the gravity prior's unary.
#include "pipeline/builtin_priors.h"

#include <sml/priors/gravity_prior.h>

#include <stdexcept>

namespace sml::internal {

Prior_entry local_gravity_prior_entry()
{
  const Prior_entry local = local_prior_entry();
  // Each term at its own paper weight under the local prior's mu1 = 0.2:
  // gravity's mu1 is 0.4, twice it.
  constexpr float gravity_factor = 2.0f;
  return Prior_entry{
    /* name */ "local_gravity",
    /* description */
    "local plus twice the gravity prior's cost (each at its paper weight for mu1 = 0.2)",
    /* default_weights */ local.default_weights,
    /* needs_coarse */ local.needs_coarse,
    /* costs */
    [local_costs = local.costs, gravity_factor](const Prior_input& in, Labeling_report& report) {
      std::vector<float> costs = local_costs(in, report);
      const std::vector<float> gravity =
        gravity_prior(in.geometry.normals, class_orientations(in.classes), prior_frame(in).up);
      if (gravity.size() != costs.size()) throw std::logic_error("local_gravity: tables of different sizes");
      for (std::size_t i = 0; i < costs.size(); ++i) costs[i] += gravity_factor * gravity[i];
      return costs;
    },
    /* parameters */ {}};
}

} // namespace sml::internal
