// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_PRIOR_COMMON_H
#define SML_PRIORS_PRIOR_COMMON_H

/// \file prior_common.h
/// What the orientation priors share: the unary cost table they return, the
/// test for an undefined normal, and the spherical angles of a normal.
///
/// Every prior of sml is a function from plain per-face arrays (normals,
/// centroids, labels) to a unary cost table, so that it can be called on any
/// mesh, not only on an `sml::Mesh`. The table is row-major,
/// `num_faces x num_classes`: the cost of class `l` for face `f` is
/// `costs[f * num_classes + l]`. Costs are non-negative; lower is more likely.
/// A face whose normal is undefined (the zero vector, or not finite) gets cost
/// 0 for every class and never enters the statistics of a prior.

#include <Eigen/Core>

#include <cmath>

namespace sml {

/// \returns whether `n` is a usable normal direction: finite and not zero.
/// Normals need not be unit: only their direction is used.
inline bool has_normal_direction(const Eigen::Vector3d& n)
{
  return n.allFinite() && (n.x() != 0.0 || n.y() != 0.0 || n.z() != 0.0);
}

/// Azimuth of the direction `n`, measured in the xy plane of the lattice from
/// +x towards +y: `atan2(n_y, n_x)`, in [-pi, pi). The branch cut value pi is
/// mapped to -pi so that the interval is half-open like the histogram bins.
/// \param n a direction with `has_normal_direction(n)`
inline double azimuth(const Eigen::Vector3d& n)
{
  const double a = std::atan2(n.y(), n.x());
  return a >= M_PI ? -M_PI : a;
}

/// Inclination (polar angle) of the direction `n` from +z, in [0, pi]: the
/// angle whose cosine is `n_z / |n|`. Computed as `atan2(|n_xy|, n_z)`, which
/// equals `acos(n_z)` for a unit normal but needs no normalisation and keeps
/// its accuracy near the poles, where `acos` loses half of the digits.
/// (`sqrt(x^2 + y^2)` rather than `hypot`: several times faster, and exact
/// enough for any normal shorter than 1e150.)
/// \param n a direction with `has_normal_direction(n)`
inline double inclination(const Eigen::Vector3d& n)
{
  return std::atan2(std::sqrt(n.x() * n.x() + n.y() * n.y()), n.z());
}

} // namespace sml

#endif // SML_PRIORS_PRIOR_COMMON_H
