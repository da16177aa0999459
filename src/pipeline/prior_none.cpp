// SPDX-License-Identifier: GPL-3.0-or-later
// "none": no orientation prior (the paper's first column).
#include "pipeline/builtin_priors.h"

namespace sml::internal {

Prior_entry none_prior_entry()
{
  return Prior_entry{
    /* name */ "none",
    /* description */ "no orientation prior: data term, Potts smoothness and the discontinuity term only",
    /* default_weights */ {0.2, 0.2, 1.0},
    /* needs_coarse */ {},
    /* costs */ {},
    /* parameters */ {}};
}

} // namespace sml::internal
