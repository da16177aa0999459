// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_PRIOR_REGISTRY_H
#define SML_PRIORS_PRIOR_REGISTRY_H

/// \file prior_registry.h
/// The orientation priors are an open set: a table of entries, each with a
/// name, its default weights, whether it needs the coarse labeling, and the
/// function that returns its face x class cost table \f$E_{prior}\f$. The
/// pipeline, the `sml` program's `--prior` choices and help, and report.json
/// read this table; nothing else names a prior.
///
/// The built-in entries (local, none, gravity, global, robust) are each one
/// file of src/pipeline/priors/ and one line of src/pipeline/prior_registry.cpp.
/// A program can add its own with register_prior(), or pass one to a single
/// labeling with custom_prior(), without touching the library
/// (doc/architecture.md, "How to add a prior").

#include <sml/labeling_options.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sml {

/// What a prior may read. References stay valid during the call only.
struct Prior_input
{
  const Face_geometry& geometry;
  /// The coarse labeling when the entry's needs_coarse() said so; empty otherwise.
  const std::vector<int>& coarse_labels;
  /// \f$E_{data}\f$, row-major faces x classes.
  const std::vector<float>& data_costs;
  const std::vector<Class_info>& classes;
  /// Ground-truth face labels (-1 = void) when the caller has them; empty otherwise.
  const std::vector<int>& ground_truth;
  const Labeling_options& options;
  /// The scene's orientation frame (scene_frame.h) computed once by the
  /// pipeline for every prior; null: prior_frame() computes it.
  const Scene_frame* frame = nullptr;

  int num_classes() const { return static_cast<int>(classes.size()); }
  std::size_t num_faces() const { return geometry.normals.size(); }
};

/// The orientation frame a prior measures normals in: `input.frame` when the
/// pipeline gave one, else scene_frame() of the geometry for `options.up`
/// (+Z when that is zero).
Scene_frame prior_frame(const Prior_input& input);

/// One prior of the table.
struct Prior_entry
{
  /// The name users pass (`--prior NAME`, Labeling_options::prior).
  std::string name;
  /// One line for `sml label --help` and the manual.
  std::string description;
  /// Its \f$\mu_1, \mu_2, \mu_3\f$ when the user gives none.
  Energy_weights default_weights;
  /// Whether the pipeline must compute the coarse labeling first (empty: no).
  std::function<bool(const Labeling_options&)> needs_coarse;
  /// The cost table, row-major `num_faces x num_classes`, lower is more
  /// likely; an empty table means no prior term. The report may receive the
  /// prior's figures (local, histogram_seconds). Empty function: no prior term.
  std::function<std::vector<float>(const Prior_input&, Labeling_report&)> costs;
  /// The options of this prior for report.json (empty function: none).
  std::function<std::vector<Prior_parameter>(const Labeling_options&)> parameters;
};

/// Every registered prior, built-in ones first, then those of register_prior
/// in their order. The pointers stay valid for the life of the program.
std::vector<const Prior_entry*> registered_priors();

/// The registered prior of this name, or null.
const Prior_entry* find_prior(const std::string& name);

/// Adds a prior to the table (thread-safe; usually at the start of a program).
/// \throws std::invalid_argument if the name is empty or taken, or `costs` is
/// empty while the name is not "none"
void register_prior(Prior_entry entry);

/// A prior for one labeling, outside the registry: a fixed cost table
/// (row-major faces x classes, in face-index order).
/// \param name its name in the report
/// \param costs the table; checked against the mesh when the labeling runs
/// \param weights its default \f$\mu_1, \mu_2, \mu_3\f$
Prior custom_prior(std::string name, std::vector<float> costs, Energy_weights weights = Energy_weights());

/// A prior for one labeling, outside the registry, computed by `costs` from
/// the coarse labeling (when `needs_coarse`) and the other inputs.
Prior custom_prior(std::string name, std::function<std::vector<float>(const Prior_input&)> costs,
                   bool needs_coarse = true, Energy_weights weights = Energy_weights());

} // namespace sml

#endif // SML_PRIORS_PRIOR_REGISTRY_H
