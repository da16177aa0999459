// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_LABEL_FACES_H
#define SML_LABEL_FACES_H

/// \file label_faces.h
/// The labeling of the paper end to end: data term, coarse labeling, orientation
/// prior, fine labeling. The energy minimized over the face labels \f$\mathbf{l}\f$ is
/// \f[
///   E(\mathbf{l}) = \sum_f E_{data}(l_f) + \mu_1 \sum_f E_{prior}(l_f)
///     + \mu_2 \sum_{(f,h)} E_{disc}(l_f, l_h) + \mu_3 \sum_{(f,h)} E_{smooth}(l_f, l_h)
/// \f]
/// over the pairs \f$(f,h)\f$ of faces that share an edge, with
/// \f$E_{smooth} = [l_f \neq l_h]\f$,
/// \f$E_{disc} = [l_f \neq l_h]\, e^{-\angle(n_f, n_h)^2 / (2 (\pi/2)^2)}\f$, and
/// \f$E_{prior}\f$ one of: the local normal histograms of the paper (from a coarse
/// labeling minimizing \f$\sum_f E_{data} + \sum_{(f,h)} E_{smooth}\f$), the
/// gravity prior of Blaha et al. 2017, the global normal prior of Romanoni et
/// al. 2017, or none.

#include <sml/data_term.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/priors/global_normal_prior.h>
#include <sml/priors/local_normal_prior.h>
#include <sml/priors/robust_normal_prior.h>
#include <sml/scene.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sml {

enum class Labeling_method { mrf, argmax };
/// `robust`: the local prior estimated robustly (robust_normal_prior.h, issue 7).
enum class Prior_kind { local, none, gravity, global, robust };
/// Where the local histograms come from: the coarse labeling (the method), or
/// the ground-truth face labels (an oracle, for analysis only).
enum class Histogram_source { coarse, ground_truth };

const char* prior_name(Prior_kind prior);
bool parse_prior(const std::string& name, Prior_kind& prior);

/// The weights \f$\mu_1, \mu_2, \mu_3\f$ the paper tuned for each prior:
/// local and none (0.2, 0.2, 1.0); gravity (0.4, 1.0, 1.0); global (0.2, 0.4, 0.4).
/// The paper gives two numbers for Blaha et al. (0.4, 1.0): we read them as
/// \f$\mu_1, \mu_2\f$ of our energy and keep \f$\mu_3 = 1\f$.
struct Energy_weights
{
  double mu1 = 0.2, mu2 = 0.2, mu3 = 1.0;
};
Energy_weights default_energy_weights(Prior_kind prior);

struct Labeling_options
{
  Labeling_method method = Labeling_method::mrf;
  Prior_kind prior = Prior_kind::local;
  /// Unset weights take default_energy_weights(prior).
  std::optional<double> mu1, mu2, mu3;
  /// Weight of \f$E_{smooth}\f$ in the coarse labeling (the paper's \f$E_{simpl}\f$ has 1).
  double coarse_smoothness = 1.0;
  /// Floor of the normalised likelihood in \f$E_{data}\f$.
  float data_epsilon = 1e-4f;
  Local_prior_options local;
  /// The robust knobs of Prior_kind::robust (its lattice and bins are `local`'s).
  Robust_prior_options robust;
  Global_prior_options global;
  /// The "up" direction of the gravity prior (the opposite of gravity).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Histogram_source histograms_from = Histogram_source::coarse;
  Alpha_expansion_options solver;
  Data_term_options data;
  /// Called at the end of each stage with its name ("visibility+data", "graph",
  /// "coarse solve", "prior", "fine solve"), in that order; may be empty. Lets a
  /// caller measure what the report's wall seconds do not hold (CPU time, memory).
  std::function<void(const char* stage)> stage_done;
};

/// What a run did, for report.json.
struct Labeling_report
{
  Energy_weights weights;
  std::size_t faces = 0, edges = 0, unseen_faces = 0, faces_without_normal = 0;
  std::vector<View_coverage> views;
  double data_seconds = 0;        ///< visibility and data term
  double graph_seconds = 0;       ///< face adjacency and pairwise weights
  double coarse_seconds = 0;      ///< coarse labeling
  double prior_seconds = 0;       ///< histograms (or the other priors' statistics) and costs
  double histogram_seconds = 0;   ///< of which: the lattice histograms
  double fine_seconds = 0;        ///< fine labeling
  Alpha_expansion_result coarse, fine;
  Local_prior_stats local;
  /// Energy terms of the final labeling (unweighted sums).
  double data_energy = 0, prior_energy = 0, disc_energy = 0, smooth_energy = 0, total_energy = 0;
};

/// The geometry the labeling needs, computed once per mesh: flat triangles,
/// unit normals, centroids, areas and the face adjacency.
struct Face_geometry
{
  std::vector<Eigen::Vector3d> normals, centroids;
  std::vector<double> areas;
  std::vector<std::array<std::uint32_t, 2>> adjacency;
};
Face_geometry compute_face_geometry(const Mesh& mesh, const Triangle_arrays& triangles);

/// Labels from given data costs (row-major faces x classes): the MRF stages of
/// the pipeline, usable with unaries of your own.
/// \param classes the classes (their orientation column serves the gravity prior)
/// \param gt_faces ground-truth face labels, only for Histogram_source::ground_truth
std::vector<int> label_from_data_costs(const Face_geometry& geometry, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, const Labeling_options& options,
                                       Labeling_report& report, const std::vector<int>& gt_faces = {});

/// The result of label_scene.
struct Scene_labeling
{
  std::vector<int> labels;
  std::vector<float> posteriors;  ///< normalised data-term posteriors, faces x classes
  Labeling_report report;
};

/// The whole method: visibility and data term from every view, then
/// label_from_data_costs (or argmax).
/// \param gt_faces only for Histogram_source::ground_truth
Scene_labeling label_views(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                           const Labeling_options& options = Labeling_options(),
                           const std::vector<int>& gt_faces = {});

/// label_views on a loaded scene.
inline Scene_labeling label_scene(const Scene& scene, const Labeling_options& options = Labeling_options())
{
  return label_views(scene.mesh, scene.views, scene.classes, options, scene.gt_faces);
}

/// CGAL-style entry point: labels the faces of `mesh` from `views` and writes
/// the labels into `face_label_map`.
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with `Mesh::Face_index` as key and an integer value type
/// \param mesh a triangle mesh without removed elements
/// \param views calibrated views with their likelihood files
/// \param classes the classes, index order
/// \param face_label_map receives the label of every face
/// \param options weights, prior and solver settings
/// \returns the report (energies, seconds)
template <typename FaceLabelMap>
Labeling_report label_faces(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                            FaceLabelMap face_label_map, const Labeling_options& options = Labeling_options())
{
  Scene_labeling result = label_views(mesh, views, classes, options);
  using Label = typename boost::property_traits<FaceLabelMap>::value_type;
  for (face_descriptor f : mesh.faces()) put(face_label_map, f, static_cast<Label>(result.labels[f.idx()]));
  return result.report;
}

} // namespace sml

#endif // SML_LABEL_FACES_H
