// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_RUN_LABELING_H
#define SML_INTERNAL_RUN_LABELING_H

/// \file run_labeling.h
/// Internal: the one place where the stages of the method run, in order, on
/// flat inputs: visibility and data term, face geometry, coarse solve, prior,
/// fine solve (or the argmax labeling). Every entry point calls it:
/// label_views and label_scene (label_faces.h), the FaceListGraph functions
/// (face_graph_labeling.h), label_from_data_costs, the `sml` program and its
/// bench, the Python module (label, data_costs, prior_costs); none of them runs
/// a stage itself. Not part of the stable API.

#include <sml/labeling_options.h>
#include <sml/mesh.h>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace sml::internal {

using Face_adjacency = std::vector<std::array<std::uint32_t, 2>>;

/// Where run_labeling stops: after the data term (the Python module's
/// data_costs), after the prior's cost table (prior_costs), or at the end.
enum class Last_stage { data_term, prior, fine_solve };

/// Intermediate results run_labeling hands out when the input asks for them
/// (`Labeling_input::results`), for callers that run only the first stages.
struct Stage_results
{
  std::vector<float> data_costs;  ///< \f$E_{data}\f$, faces x classes (filled when the data term ran)
  std::vector<float> seen_area;   ///< visible pixel area per face (filled when the data term ran)
  std::vector<float> prior_costs; ///< the prior's cost table, faces x classes; empty for `none`
};

/// The inputs of a labeling. A stage whose result is given is skipped: with
/// `data_costs`, the data term; with `geometry`, the geometry stage.
struct Labeling_input
{
  /// The mesh as flat arrays, in the coordinates of the views' poses; needed
  /// unless both `geometry` and `data_costs` are given.
  const Triangle_arrays* triangles = nullptr;
  /// The face pairs of the user's mesh that share an edge (its own notion of
  /// neighbours, e.g. a Surface_mesh's halfedges), computed in the geometry
  /// stage; empty: mesh_face_adjacency(*triangles).
  std::function<Face_adjacency()> adjacency;
  /// Face normals of the user's own (a normal property map); null: computed.
  const std::vector<Eigen::Vector3d>* normals = nullptr;
  /// Precomputed geometry (label_from_data_costs); null: computed.
  const Face_geometry* geometry = nullptr;
  /// The views whose scores make the data term (through options.data.likelihoods).
  const std::vector<View>* views = nullptr;
  /// \f$E_{data}\f$ of the caller's own, row-major faces x classes; null: from the views.
  const std::vector<float>* data_costs = nullptr;
  /// The classes, index order (their colours decode palette PNGs, their
  /// orientations serve the gravity prior).
  const std::vector<Class_info>* classes = nullptr;
  /// Ground-truth face labels, for Histogram_source::ground_truth; null or empty: none.
  const std::vector<int>* ground_truth = nullptr;
  /// The coarse labeling of the caller's own (one label per face); null: solved
  /// when the prior needs it.
  const std::vector<int>* coarse_labels = nullptr;
  /// Corrections by hand (io/fixed_labels.h): one entry per face, -1 where the
  /// face is free, else the class it keeps. Null or empty: none. A fixed face
  /// gets hard unaries in the coarse and the fine problem (0 for its class, for
  /// the others a cost larger than anything its edges could save, so that no
  /// expansion move takes it), it feeds the prior's statistics as a face of
  /// certain evidence for its class (data cost 0, the table's largest cost for
  /// the others), and keeps its class with `argmax` too; run_labeling checks
  /// after every solve that the solver kept it (std::logic_error otherwise).
  /// A caller's `coarse_labels` must agree with it.
  const std::vector<int>* fixed_labels = nullptr;
  /// The last stage to run; before fine_solve the result has no labels.
  Last_stage last_stage = Last_stage::fine_solve;
  /// Where the intermediate results go; null: not kept.
  Stage_results* results = nullptr;
};

/// Runs the stages. `report` of the result holds every stage's seconds;
/// `options.stage_done` is called after each stage that ran.
/// \throws Input_error for a bad likelihood source, std::invalid_argument for
/// inconsistent inputs (sizes, an unknown prior, options out of range)
Scene_labeling run_labeling(const Labeling_input& input, const Labeling_options& options);

} // namespace sml::internal

#endif // SML_INTERNAL_RUN_LABELING_H
