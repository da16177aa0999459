// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_GLOBAL_NORMAL_PRIOR_H
#define SML_PRIORS_GLOBAL_NORMAL_PRIOR_H

/// \file global_normal_prior.h
/// The "global" orientation prior of Romanoni et al. 2017 ("Multi-view stereo
/// with single-view semantic mesh refinement"), the paper's second baseline:
/// per class, the mean normal and its spread over the coarse labeling; a facet
/// whose normal is close to the mean of a class with a low spread is favoured
/// to take that class.
///
/// Romanoni et al. describe the term only in words (mean and variance per
/// class, a bias towards classes with a strong unimodal tendency); the exact
/// formula could not be consulted when this was written, so it is made
/// precise here as follows. Each class l with labelled faces has the
/// resultant S_l = sum_f w_f n_f of its unit normals, the mean resultant
/// length R_l = |S_l| / sum_f w_f in [0, 1] and the mean direction
/// mu_l = S_l / |S_l|. Its spread is the angular deviation
/// s_l = sqrt(2 (1 - R_l)) (radians; it is the RMS angle to the mean for a
/// concentrated class, and grows to sqrt(2) for normals spread over the sphere
/// or split between opposite directions, e.g. the two facades of a street).
///
/// - A class with s_l <= max_angular_deviation is "informative": its normals
///   follow a von Mises-Fisher density on the sphere,
///   f_l(n) = kappa_l / (4 pi sinh kappa_l) exp(kappa_l mu_l.n), with the
///   concentration from Banerjee et al. (2005),
///   kappa_l = R_l (3 - R_l^2) / (1 - R_l^2), bounded by
///   2 / min_angular_deviation^2 (a mesh's normals are never better than that).
/// - Any other class (too spread, or without faces) has no preference: the
///   uniform density 1 / (4 pi).
///
/// The cost is the negative log of the posterior under equal class priors,
///   E(f, l) = -log(max(eps, f_l(n_f) / sum_k f_k(n_f))),
/// so costs are comparable across classes (the vMF density is normalised on
/// the sphere like the uniform one): a facet near the mean of a tight class
/// costs ~0 for that class and more for the others, a facet far from every
/// informative class costs the same for all the uninformative ones.

#include <sml/priors/prior_common.h>

#include <Eigen/Core>

#include <vector>

namespace sml {

struct Global_prior_options
{
  /// A class whose angular deviation exceeds this (radians) gives no
  /// preference. Default 1.0, i.e. a mean resultant length below 0.5: a
  /// single dominant orientation with at most a third of the normals elsewhere.
  double max_angular_deviation = 1.0;
  /// Floor of the angular deviation (radians) used for the concentration.
  /// Default 0.1 (about 6 degrees): a perfectly flat class would otherwise get
  /// an unbounded concentration and reject a facet tilted by a few degrees.
  double min_angular_deviation = 0.1;
  /// Floor of the posterior: the cost is at most -log(eps).
  double epsilon = 1e-3;
};

/// The orientation statistics of one class over the coarse labeling.
struct Class_normal_statistics
{
  double weight = 0.0;                 ///< number (or total weight) of its faces with a normal
  Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero(); ///< mu_l; zero if undefined
  double mean_resultant_length = 0.0;  ///< R_l in [0, 1]
  double angular_deviation = 0.0;      ///< s_l = sqrt(2 (1 - R_l)), radians
  double concentration = 0.0;          ///< kappa_l used (0 if not informative)
  bool informative = false;            ///< whether it expresses a preference
};

/// Per-class statistics of the normals of the labelled faces.
/// \param normals face normals (need not be unit; zero = undefined: excluded)
/// \param labels label of every face in [-1, num_classes); -1 = excluded
/// \param num_classes number of classes L >= 1
/// \param options thresholds that decide `informative` and `concentration`
/// \param face_weights empty (each face counts 1) or a finite weight >= 0 per face
/// \returns L statistics, identical whatever the thread count (sums are
///          taken over fixed blocks of faces, then in block order)
std::vector<Class_normal_statistics> class_normal_statistics(const std::vector<Eigen::Vector3d>& normals,
                                                             const std::vector<int>& labels, int num_classes,
                                                             const Global_prior_options& options = Global_prior_options(),
                                                             const std::vector<double>& face_weights = {});

/// The global prior's cost table from given statistics.
/// \returns row-major `num_faces x statistics.size()` costs in [0, -log(eps)];
///          0 for faces without a normal
std::vector<float> global_normal_costs(const std::vector<Eigen::Vector3d>& normals,
                                       const std::vector<Class_normal_statistics>& statistics,
                                       const Global_prior_options& options = Global_prior_options());

/// The global prior in one call: `class_normal_statistics` then `global_normal_costs`.
/// \param statistics if not null, receives the per-class statistics
/// \returns row-major `num_faces x num_classes` costs
std::vector<float> global_normal_prior(const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& labels,
                                       int num_classes,
                                       const Global_prior_options& options = Global_prior_options(),
                                       std::vector<Class_normal_statistics>* statistics = nullptr,
                                       const std::vector<double>& face_weights = {});

} // namespace sml

#endif // SML_PRIORS_GLOBAL_NORMAL_PRIOR_H
