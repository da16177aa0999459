// SPDX-License-Identifier: GPL-3.0-or-later
// "none": no orientation prior (the paper's first column).
#include "pipeline/builtin_priors.h"

namespace sml::internal {

Prior_entry none_prior_entry()
{
  Prior_entry e;
  e.name = "none";
  e.description = "no orientation prior: data term, Potts smoothness and the discontinuity term only";
  e.default_weights = {0.2, 0.2, 1.0};
  return e;
}

} // namespace sml::internal
