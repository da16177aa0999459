// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PIPELINE_BUILTIN_PRIORS_H
#define SML_PIPELINE_BUILTIN_PRIORS_H

// The priors that ship with sml, in the order of `sml label --help`. Adding a
// prior to the library: a file prior_NAME.cpp defining
// `Prior_entry NAME_prior_entry()`, and NAME in this list (doc/architecture.md).

#include <sml/priors/prior_registry.h>

#define SML_BUILTIN_PRIORS(X) X(local) X(none) X(gravity) X(global) X(robust) X(local_gravity)

namespace sml::internal {
#define SML_DECLARE_BUILTIN_PRIOR(NAME) Prior_entry NAME##_prior_entry();
SML_BUILTIN_PRIORS(SML_DECLARE_BUILTIN_PRIOR)
#undef SML_DECLARE_BUILTIN_PRIOR
} // namespace sml::internal

#endif // SML_PIPELINE_BUILTIN_PRIORS_H
