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
/// \f$E_{prior}\f$ the cost table of the chosen prior (priors/prior_registry.h):
/// the local normal histograms of the paper (from a coarse labeling minimizing
/// \f$\sum_f E_{data} + \sum_{(f,h)} E_{smooth}\f$), the gravity prior of Blaha
/// et al. 2017, the global normal prior of Romanoni et al. 2017, the robust
/// local prior, none, or one of the caller's own.
///
/// Every function here, and those of face_graph_labeling.h, runs the one
/// pipeline of internal/run_labeling.h.

#include <sml/labeling_options.h>
#include <sml/priors/prior_registry.h>
#include <sml/scene.h>

#include <array>
#include <cstdint>
#include <vector>

namespace sml {

/// The geometry the labeling needs, from a mesh and its flat arrays
/// (`make_triangle_arrays(mesh)`): the adjacency of the mesh's halfedges.
Face_geometry compute_face_geometry(const Mesh& mesh, const Triangle_arrays& triangles);

/// The geometry from flat arrays and a face adjacency of the caller's.
/// \param normals the caller's face normals, or null: computed from the triangles
Face_geometry compute_face_geometry(const Triangle_arrays& triangles,
                                    std::vector<std::array<std::uint32_t, 2>> adjacency,
                                    const std::vector<Eigen::Vector3d>* normals = nullptr);

/// Labels from given data costs (row-major faces x classes): the MRF stages of
/// the pipeline, usable with unaries of your own.
/// \param classes the classes (their orientation column serves the gravity prior)
/// \param report receives the MRF's figures (its views and data seconds are kept)
/// \param gt_faces ground-truth face labels, only for Histogram_source::ground_truth
/// \param fixed_labels corrections by hand: one entry per face, -1 free, else the
///        class the face keeps (see below); empty: none
std::vector<int> label_from_data_costs(const Face_geometry& geometry, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, const Labeling_options& options,
                                       Labeling_report& report, const std::vector<int>& gt_faces = {},
                                       const std::vector<int>& fixed_labels = {});

/// The whole method: visibility and data term from every view (their scores
/// from `options.data.likelihoods`, by default the views' files), then the MRF
/// stages (or argmax).
/// \param gt_faces only for Histogram_source::ground_truth
/// \param fixed_labels corrections by hand (`sml label --fixed-labels`,
///        read_fixed_labels in io/fixed_labels.h): one entry per face, -1 where
///        the face is free, else the class it keeps. A fixed face keeps its class
///        (hard unaries in the coarse and the fine MRF, a certain face in the
///        prior's statistics, its class with argmax too) and its neighbours feel
///        it through the pairwise terms; the report's data and prior energies
///        leave the fixed faces out (their unary is 0). Empty: none.
/// \throws std::invalid_argument when `fixed_labels` is not empty, not one per
///        face, or holds something else than -1 and class indices
Scene_labeling label_views(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                           const Labeling_options& options = Labeling_options(),
                           const std::vector<int>& gt_faces = {}, const std::vector<int>& fixed_labels = {});

/// label_views on a loaded scene, with its corrections `fixed_labels` (see label_views).
inline Scene_labeling label_scene(const Scene& scene, const Labeling_options& options = Labeling_options(),
                                  const std::vector<int>& fixed_labels = {})
{
  return label_views(scene.mesh, scene.views, scene.classes, options, scene.gt_faces, fixed_labels);
}

/// The entry point for an `sml::Mesh`: labels its faces from `views` and
/// writes the labels into `face_label_map`. (face_graph_labeling.h has the
/// same for any FaceListGraph, with named parameters.)
/// \tparam FaceLabelMap a model of `WritablePropertyMap` with `Mesh::Face_index` as key and an integer value type
/// \param mesh a triangle mesh without removed elements
/// \param views calibrated views with their likelihood sources
/// \param classes the classes, index order
/// \param face_label_map receives the label of every face
/// \param options weights, prior and solver settings
/// \param fixed_labels corrections by hand, one per face in face-index order (see label_views)
/// \returns the report (energies, seconds)
template <typename FaceLabelMap>
Labeling_report label_faces(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                            FaceLabelMap face_label_map, const Labeling_options& options = Labeling_options(),
                            const std::vector<int>& fixed_labels = {})
{
  Scene_labeling result = label_views(mesh, views, classes, options, {}, fixed_labels);
  using Label = typename boost::property_traits<FaceLabelMap>::value_type;
  for (face_descriptor f : mesh.faces()) put(face_label_map, f, static_cast<Label>(result.labels[f.idx()]));
  return result.report;
}

} // namespace sml

#endif // SML_LABEL_FACES_H
