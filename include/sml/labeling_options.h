// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_LABELING_OPTIONS_H
#define SML_LABELING_OPTIONS_H

/// \file labeling_options.h
/// What a labeling is asked to do (Labeling_options), what it did
/// (Labeling_report) and what it returns (Scene_labeling); the face geometry
/// the MRF stages read. Every entry point (label_scene, label_views, the
/// FaceListGraph label_faces, the `sml` program, the bench) takes these
/// structs, so their defaults are the library's, stated once, here.

#include <sml/data_term.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/potts_solver.h>
#include <sml/mrf/tiled_solve.h>
#include <sml/priors/global_normal_prior.h>
#include <sml/priors/local_normal_prior.h>
#include <sml/priors/robust_normal_prior.h>
#include <sml/priors/scene_frame.h>
#include <sml/scene.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sml {

enum class Labeling_method { mrf, argmax };
/// The priors that ship with sml, for code written before priors became an
/// open set (see priors/prior_registry.h): each converts to the `Prior` of the
/// same name. `robust`: the local prior estimated robustly (robust_normal_prior.h).
enum class Prior_kind { local, none, gravity, global, robust };
/// Where the local histograms come from: the coarse labeling (the method), or
/// the ground-truth face labels (an oracle, for analysis only).
enum class Histogram_source { coarse, ground_truth };
/// What the faces that no view with evidence sees get (Labeling_report::unseen_faces):
/// `neighbours`, the label the solve gives them from their neighbours (their
/// data cost is uniform); `void_label`, label -1 (no class).
enum class Unseen_faces { neighbours, void_label };

/// The registry name of a built-in prior ("local", "none", ...).
const char* prior_name(Prior_kind prior);
/// Parses the name of a built-in prior; false for any other name (a
/// registered prior is named by a Prior of its name).
bool parse_prior(const std::string& name, Prior_kind& prior);

/// The weights \f$\mu_1, \mu_2, \mu_3\f$ of the energy (label_faces.h).
struct Energy_weights
{
  double mu1 = 0.2, mu2 = 0.2, mu3 = 1.0;
};

struct Prior_entry;

/// The orientation prior of a labeling: the name of a registered prior
/// (priors/prior_registry.h), or a prior of the caller's own. Converts from
/// `Prior_kind` and from a name, so `o.prior = Prior_kind::gravity` and
/// `o.prior = "gravity"` both work.
class Prior
{
public:
  /// The paper's prior, "local".
  Prior();
  Prior(Prior_kind kind);
  Prior(std::string name);
  Prior(const char* name);
  /// A prior that is not in the registry (see custom_prior()).
  explicit Prior(std::shared_ptr<const Prior_entry> entry);

  /// The name: the registry's, or the custom entry's.
  const std::string& name() const { return m_name; }
  /// The entry: the custom one, or the registry's of this name.
  /// \throws std::invalid_argument when no prior of this name is registered
  const Prior_entry& entry() const;

  friend bool operator==(const Prior& p, Prior_kind k) { return p.m_name == prior_name(k); }
  friend bool operator!=(const Prior& p, Prior_kind k) { return !(p == k); }
  friend bool operator==(const Prior& a, const Prior& b) { return a.m_name == b.m_name && a.m_custom == b.m_custom; }

private:
  std::string m_name;
  std::shared_ptr<const Prior_entry> m_custom;
};

/// The name of a prior (its registry name).
inline const char* prior_name(const Prior& prior) { return prior.name().c_str(); }

/// The paper's weights for a built-in prior: local and none (0.2, 0.2, 1.0);
/// gravity (0.4, 1.0, 1.0); global (0.2, 0.4, 0.4). The paper gives two numbers
/// for Blaha et al. (0.4, 1.0): we read them as \f$\mu_1, \mu_2\f$ of our
/// energy and keep \f$\mu_3 = 1\f$.
Energy_weights default_energy_weights(Prior_kind prior);
/// The default weights of any prior (its registry entry's).
Energy_weights default_energy_weights(const Prior& prior);

namespace internal {
struct Tile_job;
}

/// The tiles of a tiled solve as they are known before the work
/// (Labeling_options::tiles_planned): what each tile's solve will hold.
struct Tile_plan_sizes
{
  int tile_size = 0;      ///< lattice cells per tile side (>= 1)
  int halo = 0;           ///< cells of halo around each core
  std::size_t faces = 0;  ///< faces of the whole mesh
  /// Faces of every tile's core, and of its region (core plus halo: the
  /// faces its solve holds), in tile order.
  std::vector<std::size_t> core_sizes, region_sizes;
};

struct Labeling_options
{
  Labeling_method method = Labeling_method::mrf;
  /// The orientation prior (default "local", the paper's).
  Prior prior;
  /// Unset weights take the prior's default_energy_weights.
  std::optional<double> mu1, mu2, mu3;
  /// Weight of \f$E_{smooth}\f$ in the coarse labeling (the paper's \f$E_{simpl}\f$ has 1).
  double coarse_smoothness = 1.0;
  /// Floor of the normalised likelihood in \f$E_{data}\f$.
  float data_epsilon = 1e-4f;
  Local_prior_options local;
  /// The robust knobs of the "robust" prior (its lattice and bins are `local`'s).
  Robust_prior_options robust;
  Global_prior_options global;
  /// The "up" direction (the opposite of gravity) of the gravity prior and of
  /// the priors' orientation frame. Zero (the default): estimated from the
  /// views' cameras (estimate_up_from_views, scene_frame.h), +Z when they
  /// cannot say or there are no views; report.up says which.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  Histogram_source histograms_from = Histogram_source::coarse;
  /// Re-estimation of the prior (issue 13): after the fine solve, the prior is
  /// computed again with the fine labels in place of the coarse ones and the
  /// fine problem solved again (from the last labels), at most `prior_rounds`
  /// solves in all, stopping early when a round changes fewer than
  /// `prior_rounds_settle` of the faces. 1 (the default): one fine solve, the
  /// paper's method. Only priors that read the coarse labeling re-estimate;
  /// for the others a second round would repeat the first, so there is one.
  /// Labeling_report::rounds gives each round's energy and changed faces.
  int prior_rounds = 1;
  /// The fraction of faces below which a round's changes count as settled.
  double prior_rounds_settle = 0.001;
  /// Sweeps, tolerance and capacity precision of alpha-expansion.
  Alpha_expansion_options solver;
  /// The solver of the coarse and fine MRFs; empty: sml's alpha-expansion
  /// (potts_solver(Sml_alpha_expansion_tag())). CGAL's
  /// `alpha_expansion_graphcut` is potts_solver(Cgal_alpha_expansion_tag()).
  Potts_solver solver_backend;
  /// The tiled solve of the coarse and fine MRFs (doc/scale_out.md): tiles of
  /// `tile_size` cells of the local prior's lattice per side (lattice_tiles.h),
  /// each solved with a halo, then seam strips. `tile_size` 0 (the default):
  /// untiled; `automatic`: chosen from the scene alone, untiled up to 2^18
  /// faces (lattice_tiles.h, automatic_tile_size()), so the labels never depend
  /// on the number of threads. Untiled by default because, measured at 1M faces
  /// (doc/scale_out.md), halo 1 gives the untiled labels at three times the
  /// solve's work and halo 0 changes 0.12% of them. `by_memory`: the largest
  /// size that makes two tiles or more and whose tiles `tiles_fit` accepts,
  /// tried from the largest down (size 1 when none does, for tiles_planned
  /// to refuse it); untiled when `tiles_fit` is empty.
  struct Tiling : Tiling_options
  {
    static constexpr int automatic = -1;
    static constexpr int by_memory = -2;
    Tiling() { tile_size = 0; }
  } tiling;
  /// Visibility, likelihood source, palette and progress of the data term.
  Data_term_options data;
  /// The unseen faces: labeled from their neighbours (default) or -1. They take
  /// part in the solve either way (uniform data cost), so the seen faces' labels
  /// and the report's energies do not depend on this; `void_label` then sets
  /// the unseen faces to -1. With data costs of the caller's own no face is
  /// known to be unseen, and nothing is set.
  Unseen_faces unseen = Unseen_faces::neighbours;
  /// Fill Scene_labeling::view_count and visible_area (off: the views are not
  /// counted and neither is kept).
  bool face_visibility = false;
  /// Called at the end of each stage with its name ("visibility+data", "graph",
  /// "coarse solve", "prior", "fine solve"), in that order (a tiled run:
  /// "graph" first, see tiles_planned), by every entry point; stages an entry
  /// point skips (data costs given, argmax) are not called. Lets a caller
  /// measure what the report's wall seconds do not hold (CPU time, memory).
  /// May be empty.
  std::function<void(const char* stage)> stage_done;
  /// Called once by a run whose solves are tiled (`tiling.tile_size` other
  /// than 0, unless `automatic` leaves a small scene untiled) as soon as its
  /// tiles are known: before the data term (the tiles need the geometry, so
  /// in a tiled run the "graph" stage comes first), or, for the tile jobs'
  /// merge, before the merge. It may throw to stop the run before the work:
  /// the program refuses there a plan whose regions in flight would exceed
  /// --max-memory (doc/bad_input.md, "Memory"). May be empty.
  std::function<void(const Tile_plan_sizes&)> tiles_planned;
  /// For `tiling.tile_size == Tiling::by_memory`: whether the solves of these
  /// tiles fit (the program: within --max-memory). Called once per tile size
  /// tried, before the data term. May be empty (then by_memory is untiled).
  std::function<bool(const Tile_plan_sizes&)> tiles_fit;
  /// The file-based tiled mode's step (`sml tiles`, internal/tile_jobs.h), or
  /// null: the whole labeling. Not part of the stable API.
  std::shared_ptr<internal::Tile_job> tile_job;
};

/// A value of a prior's parameters in the report.
struct Prior_parameter
{
  std::string key;
  double number = 0.0;
  bool is_bool = false;
};

/// One fine solve of a labeling (Labeling_options::prior_rounds).
struct Prior_round
{
  /// The energy of the round's labels under the round's own prior table.
  double energy = 0.0;
  /// Faces whose label the round changed (round 1: against the coarse
  /// labeling, 0 without one; later rounds: against the previous round).
  std::size_t faces_changed = 0;
  double prior_seconds = 0.0;  ///< the round's prior table
  double solve_seconds = 0.0;  ///< the round's fine solve
};

/// What a run did, for report.json.
struct Labeling_report
{
  Energy_weights weights;
  std::size_t faces = 0, edges = 0, unseen_faces = 0, faces_without_normal = 0;
  /// Faces whose every score is zero, seen or not (all-zero or "unknown"
  /// likelihoods): the data term knows nothing of them.
  std::size_t faces_without_evidence = 0;
  std::vector<View_coverage> views;
  double data_seconds = 0;        ///< visibility and data term
  double graph_seconds = 0;       ///< face geometry and adjacency
  double coarse_seconds = 0;      ///< coarse labeling
  double prior_seconds = 0;       ///< histograms (or the other priors' statistics) and costs
  double histogram_seconds = 0;   ///< of which: the lattice histograms
  double fine_seconds = 0;        ///< fine labeling
  Alpha_expansion_result coarse, fine;
  /// The tiles and the energy after every step of a tiled solve (`tiled` false: untiled).
  Tiled_solve_report coarse_tiling, fine_tiling;
  Local_prior_stats local;
  /// The up direction used, where it came from and how consistent the cameras were.
  Up_estimate up;
  /// The priors' orientation frame (reference "file" when no prior computed one).
  Scene_frame frame;
  /// Every fine solve, in order (one unless Labeling_options::prior_rounds > 1;
  /// empty for argmax).
  std::vector<Prior_round> rounds;
  /// Energy terms of the final labeling (unweighted sums).
  double data_energy = 0, prior_energy = 0, disc_energy = 0, smooth_energy = 0, total_energy = 0;
};

/// The geometry the labeling needs, computed once per mesh: unit normals,
/// centroids, areas and the face adjacency (one pair per interior edge).
struct Face_geometry
{
  std::vector<Eigen::Vector3d> normals, centroids;
  std::vector<double> areas;
  std::vector<std::array<std::uint32_t, 2>> adjacency;
};

/// The result of a labeling.
struct Scene_labeling
{
  std::vector<int> labels;
  std::vector<float> posteriors;  ///< normalised data-term posteriors, faces x classes (empty when costs were given)
  /// With Labeling_options::face_visibility (else empty; empty too when the data
  /// costs were given): per face, the number of views with evidence
  /// (View_coverage::evidence) that see it, and its visible projected area in
  /// those views' pixels (Class_evidence::seen_area: whole pixels plus the
  /// fractions of sub-pixel facets). A face is unseen where both are 0.
  std::vector<std::uint32_t> view_count;
  std::vector<float> visible_area;
  Labeling_report report;
};

} // namespace sml

#endif // SML_LABELING_OPTIONS_H
