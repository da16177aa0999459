// SPDX-License-Identifier: GPL-3.0-or-later
#include "report_json.h"

#include "option_names.h"

#include <sml/priors/prior_registry.h>

namespace sml::cli {

nlohmann::json class_names_json(const std::vector<Class_info>& classes)
{
  nlohmann::json j = nlohmann::json::array();
  for (const Class_info& c : classes) j.push_back(c.name);
  return j;
}

nlohmann::json solve_json(const Alpha_expansion_result& r)
{
  return {{"initial_energy", r.initial_energy}, {"energy", r.energy},   {"sweep_energies", r.sweep_energies},
          {"sweeps", r.sweeps},                 {"expansions", r.expansions}, {"seconds", r.seconds}};
}

nlohmann::json labeling_options_json(const Labeling_options& o, const Labeling_report& r)
{
  nlohmann::json j;
  j["method"] = word(o.method);
  j["prior"] = o.prior.name();
  j["mu1"] = r.weights.mu1;
  j["mu2"] = r.weights.mu2;
  j["mu3"] = r.weights.mu3;
  j["coarse_smoothness"] = o.coarse_smoothness;
  j["data_epsilon"] = o.data_epsilon;
  j["local"] = {{"cell_size", o.local.cell_size},
                {"cell_fraction", o.local.cell_fraction},
                {"cell_size_used", r.local.cell_size},
                {"azimuth_bins", o.local.azimuth_bins},
                {"inclination_bins", o.local.inclination_bins},
                {"normalization", word(o.local.normalization)},
                {"epsilon", o.local.epsilon}};
  // A prior's own options, under its name (e.g. "robust"), from its registry entry.
  const Prior_entry& prior = o.prior.entry();
  if (prior.parameters) {
    nlohmann::json p = nlohmann::json::object();
    for (const Prior_parameter& v : prior.parameters(o))
      p[v.key] = v.is_bool ? nlohmann::json(v.number != 0.0) : nlohmann::json(v.number);
    j[prior.name] = p;
  }
  j["histograms_from"] = word(o.histograms_from);
  j["up"] = {o.up.x(), o.up.y(), o.up.z()};
  j["solver"] = solver_or_default(o.solver_backend).name;
  j["max_sweeps"] = o.solver.max_sweeps;
  j["tolerance"] = o.solver.relative_tolerance;
  j["hard_confidence"] = o.data.hard_confidence;
  j["visibility"] = word(o.data.visibility.backend);
  j["cull_back_faces"] = o.data.visibility.cull_back_faces;
  return j;
}

nlohmann::json labeling_report_json(const Labeling_report& r)
{
  nlohmann::json j;
  j["faces"] = r.faces;
  j["edges"] = r.edges;
  j["faces_unseen"] = r.unseen_faces;
  j["faces_without_evidence"] = r.faces_without_evidence;
  j["faces_without_normal"] = r.faces_without_normal;
  nlohmann::json views = nlohmann::json::array();
  for (const View_coverage& v : r.views)
    views.push_back({{"name", v.name},
                     {"used", v.used},
                     {"width", v.width},
                     {"height", v.height},
                     {"covered_pixels", v.covered_pixels},
                     {"visible_faces", v.visible_faces},
                     {"subpixel_faces", v.subpixel_faces}});
  j["views"] = views;
  j["coarse"] = solve_json(r.coarse);
  j["fine"] = solve_json(r.fine);
  j["local_prior"] = {{"non_empty_cells", r.local.non_empty_cells},
                      {"grid", {r.local.grid_dims[0], r.local.grid_dims[1], r.local.grid_dims[2]}},
                      {"counted_faces", r.local.counted_faces},
                      {"histogram_bytes", r.local.histogram_bytes}};
  j["energy"] = {{"total", r.total_energy},
                 {"data", r.data_energy},
                 {"prior", r.prior_energy},
                 {"disc", r.disc_energy},
                 {"smooth", r.smooth_energy}};
  return j;
}

} // namespace sml::cli
