// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_GRAVITY_PRIOR_H
#define SML_PRIORS_GRAVITY_PRIOR_H

/// \file gravity_prior.h
/// The handcrafted class-specific orientation prior of Blaha et al. 2017
/// ("Semantically informed multiview surface refinement", ICCV 2017), the
/// paper's first baseline: given the gravity "up" vector g, each class prefers
/// an orientation of its facet normals with respect to g, and a facet pays for
/// its deviation from the orientation of the class. With c = n.g for the unit
/// normal n and the unit up vector g:
///
///     up:         (1 - c) / 2    0 for a facet facing up, 1 facing down
///     down:       (1 + c) / 2    the mirror image (ceilings, overhangs)
///     horizontal: |c|            0 for a vertical facet (normal horizontal), 1 for a flat one
///     none:       0              no preference
///
/// The costs are linear in the cosine and lie in [0, 1] for every class, so
/// that the weight mu1 alone sets the strength of the prior (the paper tunes it
/// to 0.4). Blaha et al. state the prior as a unary on the label that favours
/// normals aligned with (ground, roof) or orthogonal to (facade) the vertical
/// direction; the text of their formula could not be consulted when this was
/// written, so this is the equivalent form stated above, documented as ours.

#include <sml/priors/prior_common.h>
#include <sml/scene.h>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sml {

/// The gravity prior.
/// \param normals face normals (need not be unit; zero = undefined: cost 0)
/// \param orientations the preferred orientation of every class; its size is
///        the number of classes
/// \param up the gravity "up" vector (any non-zero length), +Z by default
/// \returns row-major `num_faces x orientations.size()` costs in [0, 1]
/// \throws std::invalid_argument if `up` is zero or not finite, or there are no classes
std::vector<float> gravity_prior(const std::vector<Eigen::Vector3d>& normals,
                                 const std::vector<Class_orientation>& orientations,
                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// The orientation a class has when classes.txt does not give one: `up` for a
/// class named "ground", `horizontal` for "wall" (case-insensitive), `none`
/// otherwise, as documented in scene.h.
Class_orientation default_class_orientation(const std::string& class_name);

/// The orientation of every class: its own column of classes.txt when
/// present, else `default_class_orientation` of its name.
std::vector<Class_orientation> class_orientations(const std::vector<Class_info>& classes);

} // namespace sml

#endif // SML_PRIORS_GRAVITY_PRIOR_H
