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

nlohmann::json tiling_json(const Labeling_report& r)
{
  // The tiles are the same for both solves; an untiled run has tile_size 0.
  const Tiled_solve_report& any = r.fine_tiling.tiled ? r.fine_tiling : r.coarse_tiling;
  const auto steps = [](const Tiled_solve_report& t) {
    if (!t.tiled) return nlohmann::json();
    nlohmann::json s = nlohmann::json::array();
    for (const Tiled_solve_step& step : t.steps)
      s.push_back({{"step", step.name}, {"regions", step.regions}, {"nodes", step.nodes}, {"energy", step.energy},
                   {"accepted", step.accepted}, {"seconds", step.seconds}});
    return nlohmann::json({{"initial_energy", t.initial_energy}, {"steps", s}});
  };
  return {{"tile_size", any.tiled ? any.options.tile_size : 0}, {"halo", any.options.halo},
          {"seam_width", any.options.seam_width}, {"tiles", any.tiles}, {"largest_tile", any.largest_tile},
          {"largest_region", any.largest_region}, {"seam_strips", any.seam_strips},
          {"seam_batches", any.seam_batches}, {"coarse", steps(r.coarse_tiling)}, {"fine", steps(r.fine_tiling)}};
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
                {"frequency_weight", o.local.frequency_weight},
                {"orientation_weight", o.local.orientation_weight},
                {"epsilon", o.local.epsilon}};
  j["prior_rounds"] = o.prior_rounds;
  j["prior_rounds_settle"] = o.prior_rounds_settle;
  // A prior's own options, under its name (e.g. "robust"), from its registry entry.
  const Prior_entry& prior = o.prior.entry();
  if (prior.parameters) {
    nlohmann::json p = nlohmann::json::object();
    for (const Prior_parameter& v : prior.parameters(o))
      p[v.key] = v.is_bool ? nlohmann::json(v.number != 0.0) : nlohmann::json(v.number);
    j[prior.name] = p;
  }
  j["histograms_from"] = word(o.histograms_from);
  j["up"] = o.up.isZero(0.0) ? nlohmann::json("cameras") : nlohmann::json({o.up.x(), o.up.y(), o.up.z()});
  j["solver"] = solver_or_default(o.solver_backend).name;
  j["max_sweeps"] = o.solver.max_sweeps;
  j["tile_size"] = o.tiling.tile_size == Labeling_options::Tiling::automatic   ? nlohmann::json("auto")
                   : o.tiling.tile_size == Labeling_options::Tiling::by_memory ? nlohmann::json("memory")
                                                                               : nlohmann::json(o.tiling.tile_size);
  j["halo"] = o.tiling.halo;
  j["seam_width"] = o.tiling.seam_width;
  j["tolerance"] = o.solver.relative_tolerance;
  j["hard_confidence"] = o.data.hard_confidence;
  j["visibility"] = word(o.data.visibility.backend);
  j["cull_back_faces"] = o.data.visibility.cull_back_faces;
  j["unseen"] = word(o.unseen);
  j["face_visibility"] = o.face_visibility;
  j["visibility_cache"] = o.data.visibility_cache ? nlohmann::json(o.data.visibility_cache->folder().string())
                                                  : nlohmann::json();
  return j;
}

nlohmann::json visibility_cache_json(const std::vector<View_coverage>& views)
{
  std::size_t counts[5] = {0, 0, 0, 0, 0};
  nlohmann::json problems = nlohmann::json::array();
  for (const View_coverage& v : views) {
    ++counts[int(v.visibility_cache)];
    if (!v.visibility_cache_problem.empty()) problems.push_back(v.visibility_cache_problem);
  }
  const auto n = [&](Visibility_cache_outcome o) { return counts[int(o)]; };
  return {{"views_from_cache", n(Visibility_cache_outcome::hit)},
          {"views_rendered", n(Visibility_cache_outcome::missing) + n(Visibility_cache_outcome::stale) +
                               n(Visibility_cache_outcome::corrupt)},
          {"missing", n(Visibility_cache_outcome::missing)},
          {"stale", n(Visibility_cache_outcome::stale)},
          {"corrupt", n(Visibility_cache_outcome::corrupt)},
          {"problems", problems}};
}

nlohmann::json labeling_report_json(const Labeling_report& r, const Labeling_options& o)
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
                     {"evidence", v.evidence},
                     {"subpixel_faces", v.subpixel_faces},
                     {"visibility_cache", visibility_cache_outcome_name(v.visibility_cache)}});
  j["views"] = views;
  j["visibility_cache"] = o.data.visibility_cache ? visibility_cache_json(r.views) : nlohmann::json();
  j["coarse"] = solve_json(r.coarse);
  j["fine"] = solve_json(r.fine);
  j["tiling"] = tiling_json(r);
  nlohmann::json rounds = nlohmann::json::array();  // every fine solve (Labeling_options::prior_rounds)
  for (const Prior_round& round : r.rounds)
    rounds.push_back({{"energy", round.energy}, {"faces_changed", round.faces_changed},
                      {"prior_seconds", round.prior_seconds}, {"solve_seconds", round.solve_seconds}});
  j["prior_rounds"] = rounds;
  j["local_prior"] = {{"non_empty_cells", r.local.non_empty_cells},
                      {"grid", {r.local.grid_dims[0], r.local.grid_dims[1], r.local.grid_dims[2]}},
                      {"counted_faces", r.local.counted_faces},
                      {"histogram_bytes", r.local.histogram_bytes}};
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json({v.x(), v.y(), v.z()}); };
  j["up"] = {{"direction", vec(r.up.up)},
             {"source", up_source_word(r.up.source)},
             {"cameras_estimate", vec(r.up.cameras_up)},
             {"trusted", r.up.trusted},
             {"views", r.up.views},
             {"upright_views", r.up.inliers},
             {"mean_resultant_length", r.up.mean_resultant_length},
             {"median_angle_degrees", r.up.median_angle},
             {"max_angle_degrees", r.up.max_angle},
             {"median_roll_degrees", r.up.median_roll},
             {"max_roll_degrees", r.up.max_roll},
             {"note", r.up.note}};
  j["frame"] = {{"e1", vec(r.frame.e1)}, {"e2", vec(r.frame.e2)}, {"up", vec(r.frame.up)},
                {"reference", r.frame.reference}, {"wall_alignment", r.frame.wall_alignment}};
  j["energy"] = {{"total", r.total_energy},
                 {"data", r.data_energy},
                 {"prior", r.prior_energy},
                 {"disc", r.disc_energy},
                 {"smooth", r.smooth_energy}};
  if (o.method == Labeling_method::argmax) {
    // No MRF, no energy: null, not 0.
    for (const char* solve : {"coarse", "fine"}) {
      j[solve]["initial_energy"] = nullptr;
      j[solve]["energy"] = nullptr;
    }
    for (auto& term : j["energy"]) term = nullptr;
  }
  return j;
}

nlohmann::json mesh_repairs_json(const Mesh_read_report& r, std::size_t mesh_vertices)
{
  const auto first = [](std::size_t i) { return i == Mesh_read_report::none ? nlohmann::json() : nlohmann::json(i); };
  nlohmann::json j;
  j["repaired"] = r.needs_repair();
  j["file_vertices"] = r.num_points;
  j["file_polygons"] = r.num_polygons;
  j["faces"] = r.num_triangles;
  j["internal_vertices"] = mesh_vertices;  // the repaired mesh's; the outputs have the file's
  j["non_manifold_edges"] = r.non_manifold_edges;
  j["non_manifold_vertices"] = r.non_manifold_vertices;
  j["vertices_duplicated"] = r.duplicated_vertices;
  j["faces_reversed"] = r.reversed_faces;
  j["repeated_index_faces"] = r.repeated_index_faces;
  j["vertices_copied"] = r.copied_vertices;
  j["first_non_manifold_edge"] = r.non_manifold_edges > 0 ? nlohmann::json(r.first_non_manifold_edge) : nlohmann::json();
  j["first_non_manifold_vertex"] = first(r.first_non_manifold_vertex);
  j["first_reversed_face"] = first(r.first_reversed_face);
  j["first_repeated_index_face"] = first(r.first_repeated_index_face);
  j["found_not_repaired"] = {{"zero_area_faces", r.zero_area_faces}, {"coincident_vertices", r.coincident_vertices}};
  return j;
}

} // namespace sml::cli
