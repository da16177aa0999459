// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_NAMED_PARAMETERS_H
#define SML_NAMED_PARAMETERS_H

/// \file named_parameters.h
/// sml's own CGAL named parameters, for the free functions of
/// face_graph_labeling.h. They are `CGAL::Named_function_parameters` like
/// CGAL's, so they mix with CGAL's in one chain: CGAL's member functions chain
/// after ours, and ours take an optional chain to extend:
/// \code
/// auto np = sml::parameters::mu1(0.3, sml::parameters::prior(sml::Prior_kind::local))
///             .face_index_map(fim).vertex_point_map(vpm);
/// \endcode
/// A parameter not given takes its default in `sml::Labeling_options` (or in
/// the options passed with `labeling_options`, which the others override).

#include <sml/label_faces.h>

#include <CGAL/Named_function_parameters.h>

namespace sml {

/// The tags of sml's named parameters (as CGAL's `internal_np` tags).
namespace internal_np {
enum mu1_t { mu1 };
enum mu2_t { mu2 };
enum mu3_t { mu3 };
enum prior_t { prior };
enum method_t { method };
enum cell_size_t { cell_size };
enum azimuth_bins_t { azimuth_bins };
enum inclination_bins_t { inclination_bins };
enum threads_t { threads };
enum labeling_options_t { labeling_options };
} // namespace internal_np

namespace parameters {

using CGAL::parameters::default_values;
using Default_named_parameters = CGAL::parameters::Default_named_parameters;

// Each function makes the parameter `value`, prepended to the chain `base`.
#define SML_NAMED_PARAMETER(NAME, TYPE)                                                                \
  template <typename Base = Default_named_parameters>                                              \
  CGAL::Named_function_parameters<TYPE, internal_np::NAME##_t, Base> NAME(const TYPE& value,       \
                                                                           const Base& base = Base()) \
  {                                                                                                \
    return CGAL::Named_function_parameters<TYPE, internal_np::NAME##_t, Base>(value, base);        \
  }

/// \fn mu1
/// Weight \f$\mu_1\f$ of the orientation prior (default: per prior, default_energy_weights).
SML_NAMED_PARAMETER(mu1, double)
/// Weight \f$\mu_2\f$ of the discontinuity term.
SML_NAMED_PARAMETER(mu2, double)
/// Weight \f$\mu_3\f$ of the Potts smoothness term.
SML_NAMED_PARAMETER(mu3, double)
/// The orientation prior (default Prior_kind::local, the paper's).
SML_NAMED_PARAMETER(prior, Prior_kind)
/// mrf (default) or argmax.
SML_NAMED_PARAMETER(method, Labeling_method)
/// Edge of the lattice cells of the local prior, in mesh units (default: 0.15 of the largest extent).
SML_NAMED_PARAMETER(cell_size, double)
/// Azimuth bins of the local normal histograms (default 16).
SML_NAMED_PARAMETER(azimuth_bins, int)
/// Inclination bins of the local normal histograms (default 8).
SML_NAMED_PARAMETER(inclination_bins, int)
/// Worker threads (default 0: all cores); the result does not depend on it.
SML_NAMED_PARAMETER(threads, int)
/// Every other option at once; the named parameters above override it.
SML_NAMED_PARAMETER(labeling_options, Labeling_options)

#undef SML_NAMED_PARAMETER

} // namespace parameters

namespace internal {

/// Labeling_options from a chain of named parameters.
template <typename NamedParameters>
Labeling_options labeling_options_from(const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  Labeling_options o = choose_parameter(get_parameter(np, internal_np::labeling_options), Labeling_options());
  const auto set_optional = [](std::optional<double>& dst, const auto& p) {
    if constexpr (!std::is_same_v<std::decay_t<decltype(p)>, CGAL::internal_np::Param_not_found>) dst = p;
  };
  set_optional(o.mu1, get_parameter(np, internal_np::mu1));
  set_optional(o.mu2, get_parameter(np, internal_np::mu2));
  set_optional(o.mu3, get_parameter(np, internal_np::mu3));
  o.prior = choose_parameter(get_parameter(np, internal_np::prior), o.prior);
  o.method = choose_parameter(get_parameter(np, internal_np::method), o.method);
  o.local.azimuth_bins = choose_parameter(get_parameter(np, internal_np::azimuth_bins), o.local.azimuth_bins);
  o.local.inclination_bins = choose_parameter(get_parameter(np, internal_np::inclination_bins), o.local.inclination_bins);
  if constexpr (!std::is_same_v<std::decay_t<decltype(get_parameter(np, internal_np::cell_size))>,
                                CGAL::internal_np::Param_not_found>)
    o.local.cell_size = get_parameter(np, internal_np::cell_size);
  return o;
}

} // namespace internal
} // namespace sml

#endif // SML_NAMED_PARAMETERS_H
