// SPDX-License-Identifier: GPL-3.0-or-later
// The stage sequence of the method, once: every entry point calls run_labeling.
#include <sml/internal/run_labeling.h>

#include <sml/data_term.h>
#include <sml/label_faces.h>
#include <sml/likelihood_source.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tiled_labeling.h>
#include <sml/internal/tile_jobs.h>
#include <sml/priors/prior_common.h>
#include <sml/priors/prior_registry.h>

#include <sml/error.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

namespace sml::internal {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void stage_done(const Labeling_options& options, const char* stage)
{
  if (options.stage_done) options.stage_done(stage);
}

/// The options the priors get: when several processes label the scene (MPI),
/// each counts the local histograms of its range of faces (faces_begin) and
/// the counts are summed over the processes (doc/scale_out.md); integer
/// sums, so the same histograms as one process's, byte for byte.
Labeling_options prior_options_of_processes(const Labeling_options& options, std::size_t faces)
{
  Labeling_options o = options;
  internal::Process_group& group = internal::current_process_group();
  if (group.size() <= 1 || o.local.counting.sum_over_processes) return o;
  o.local.counting.faces_begin = internal::faces_begin(group.rank(), faces, group.size());
  o.local.counting.faces_end = internal::faces_begin(group.rank() + 1, faces, group.size());
  o.local.counting.sum_over_processes = [&group](std::vector<std::uint64_t>& counts) {
    group.sum_over_processes(counts);
  };
  return o;
}

/// Stage 2: normals, centroids, areas and the face adjacency.
Face_geometry geometry_stage(const Labeling_input& in)
{
  return compute_face_geometry(*in.triangles, in.adjacency ? in.adjacency() : mesh_face_adjacency(*in.triangles),
                               in.normals);
}

/// The faces that Labeling_input::fixed_labels fixes, in increasing order, with their classes.
struct Fixed_faces
{
  std::vector<std::uint32_t> faces;
  std::vector<int> classes;
  bool empty() const { return faces.empty(); }
};

/// The fixed faces of `in`, checked against the mesh's faces and the classes.
Fixed_faces fixed_faces(const Labeling_input& in, std::size_t F, int C)
{
  Fixed_faces fixed;
  if (!in.fixed_labels || in.fixed_labels->empty()) return fixed;
  const std::vector<int>& l = *in.fixed_labels;
  if (l.size() != F)
    throw std::invalid_argument("labeling: " + std::to_string(l.size()) + " fixed labels for " + std::to_string(F) +
                                " faces");
  for (std::size_t f = 0; f < F; ++f) {
    if (l[f] < -1 || l[f] >= C)
      throw std::invalid_argument("labeling: fixed label " + std::to_string(l[f]) + " of face " + std::to_string(f) +
                                  " is not -1 (free) or a class index < " + std::to_string(C));
    if (l[f] >= 0) {
      fixed.faces.push_back(std::uint32_t(f));
      fixed.classes.push_back(l[f]);
    }
  }
  return fixed;
}

/// The data costs the coarse solve and the prior see: a fixed face's row says
/// its class for certain, cost 0 for it and the table's largest cost (at least
/// 1) for the others, so that the prior's statistics count it as a face of its
/// class with the strongest evidence there is.
void certain_rows(std::vector<float>& costs, const Fixed_faces& fixed, int C)
{
  float largest = 1.f;
  for (const float c : costs)
    if (std::isfinite(c)) largest = std::max(largest, c);
  for (std::size_t i = 0; i < fixed.faces.size(); ++i) {
    float* row = costs.data() + std::size_t(fixed.faces[i]) * std::size_t(C);
    for (int l = 0; l < C; ++l) row[l] = l == fixed.classes[i] ? 0.f : largest;
  }
}

/// The pipeline's guarantee: every fixed face has its class after a solve.
void check_kept(const std::vector<int>& labels, const Fixed_faces& fixed, const char* what, const Potts_solver& solver)
{
  for (std::size_t i = 0; i < fixed.faces.size(); ++i)
    if (labels[fixed.faces[i]] != fixed.classes[i])
      throw std::logic_error(std::string("labeling: the ") + what + " (solver '" + solver.name + "') moved fixed face " +
                             std::to_string(fixed.faces[i]) + " from class " + std::to_string(fixed.classes[i]) +
                             " to " + std::to_string(labels[fixed.faces[i]]) +
                             "; a solver must not raise the energy of a hard unary");
}

/// Tells Labeling_options::tiles_planned what the tiles' solves will hold.
void announce_tiles(const Tile_plan& plan, const Labeling_options& options)
{
  if (options.tiles_planned) options.tiles_planned(tile_plan_sizes(plan, options.tiling.halo));
}

/// Stages 3 to 5: the coarse solve (when the prior needs it), the prior's cost
/// table, the fine solve; then the terms of the final energy. `tiles`: the
/// solves' tiles (labeling_tile_plan), none: untiled.
std::vector<int> mrf_stages(const Face_geometry& g, const std::vector<float>& data_costs, const Labeling_input& in,
                            const Fixed_faces& fixed, const std::vector<int>& ground_truth,
                            const std::optional<Tile_plan>& tiles, const Labeling_options& options,
                            Labeling_report& report)
{
  const std::vector<Class_info>& classes = *in.classes;
  const int C = static_cast<int>(classes.size());
  const std::size_t F = g.normals.size();
  if (data_costs.size() != F * std::size_t(C))
    throw std::invalid_argument("labeling: data costs are not faces x classes");
  const Prior_entry& prior_entry = options.prior.entry();
  const Potts_solver& solver = solver_or_default(options.solver_backend);

  Energy_weights w = prior_entry.default_weights;
  if (options.mu1) w.mu1 = *options.mu1;
  if (options.mu2) w.mu2 = *options.mu2;
  if (options.mu3) w.mu3 = *options.mu3;
  report.weights = w;
  report.faces = F;
  report.edges = g.adjacency.size();
  report.faces_without_normal = 0;
  for (const auto& n : g.normals)
    if (!has_normal_direction(n)) ++report.faces_without_normal;

  // The discontinuity factor of every edge, shared by the coarse and fine problems.
  const std::vector<double> disc = potts_edge_weights(g.adjacency, g.normals, 1.0, 0.0);
  // Coarse labeling: E_data + coarse_smoothness * E_smooth (the paper's E_simpl).
  auto t0 = Clock::now();
  std::vector<int> coarse;
  if (in.coarse_labels) {
    if (in.coarse_labels->size() != F)
      throw std::invalid_argument("labeling: " + std::to_string(in.coarse_labels->size()) +
                                  " coarse labels for " + std::to_string(F) + " faces");
    for (const int l : *in.coarse_labels)
      if (l < 0 || l >= C) throw std::invalid_argument("labeling: a coarse label is not a class index");
    coarse = *in.coarse_labels;
    for (std::size_t i = 0; i < fixed.faces.size(); ++i)
      if (coarse[fixed.faces[i]] != fixed.classes[i])
        throw std::invalid_argument("labeling: the coarse label of fixed face " + std::to_string(fixed.faces[i]) +
                                    " is not its fixed class " + std::to_string(fixed.classes[i]));
  } else if (prior_entry.needs_coarse && prior_entry.needs_coarse(options)) {
    // Edge weights coarse_smoothness (mu2 = 0); the fixed faces' rows hard (Potts_terms::set_hard_rows).
    Potts_terms p(F, C, g.adjacency, data_costs.data(), nullptr, 0.f, disc, 0.0, options.coarse_smoothness);
    p.set_hard_rows(fixed.faces, fixed.classes);
    report.coarse = solve_labeling_mrf(p, coarse, Solve_stage::coarse, solver, options, tiles, report.coarse_tiling);
    check_kept(coarse, fixed, "coarse solve", solver);
  }
  report.coarse_seconds = seconds_since(t0);
  stage_done(options, "coarse solve");

  // The orientation prior, from `statistics` (the coarse labeling, or the
  // previous round's labels).
  if (prior_entry.costs && !tiles) report.frame = scene_frame(g.normals, g.centroids, g.areas, report.up.up);  // one frame for every prior
  const Labeling_options prior_options = prior_options_of_processes(options, F);
  const auto prior_table = [&](const std::vector<int>& statistics) {
    std::vector<float> table;
    if (!prior_entry.costs) return table;
    const Prior_input input{g, statistics, data_costs, classes, ground_truth, prior_options, &report.frame};
    table = prior_entry.costs(input, report);
    if (!table.empty() && table.size() != F * std::size_t(C))
      throw std::invalid_argument("prior '" + prior_entry.name + "' returned " + std::to_string(table.size()) +
                                  " costs, expected faces x classes = " + std::to_string(F * std::size_t(C)));
    return table;
  };
  t0 = Clock::now();
  std::vector<float> prior = prior_table(coarse);
  report.prior_seconds = seconds_since(t0);
  stage_done(options, "prior");
  if (in.results) in.results->prior_costs = in.last_stage == Last_stage::prior ? std::move(prior) : prior;
  if (in.last_stage == Last_stage::prior) return {};

  // Fine labeling: every term; then, with prior_rounds > 1 and a prior that
  // reads a labeling, the prior again from the fine labels and the fine solve
  // again from them, until a round changes fewer than prior_rounds_settle of
  // the faces.
  const bool reestimates = prior_entry.costs && prior_entry.needs_coarse && prior_entry.needs_coarse(options);
  const int max_rounds = reestimates ? options.prior_rounds : 1;
  std::vector<int> labels = coarse;  // warm start from the coarse labeling when there is one
  report.rounds.clear();
  report.fine_seconds = 0.0;
  for (int round = 1; round <= max_rounds; ++round) {
    Prior_round r;
    if (round > 1) {
      t0 = Clock::now();
      prior = prior_table(labels);
      r.prior_seconds = seconds_since(t0);
      report.prior_seconds += r.prior_seconds;
    } else {
      r.prior_seconds = report.prior_seconds;
    }
    t0 = Clock::now();
    // The unaries data + mu1 prior, summed in float as the tables are, the
    // edge weights mu3 + mu2 disc_e, read from the tables by the solve (a tiled
    // solve a region at a time: no faces x classes doubles held through it).
    Potts_terms fine(F, C, g.adjacency, data_costs.data(), prior.empty() ? nullptr : prior.data(), float(w.mu1), disc,
                     w.mu2, w.mu3);
    fine.set_hard_rows(fixed.faces, fixed.classes);  // the whole unary of a fixed face, prior included
    const std::vector<int> before = labels;
    report.fine = solve_labeling_mrf(fine, labels, Solve_stage::fine, solver, options, tiles, report.fine_tiling);
    check_kept(labels, fixed, "fine solve", solver);
    r.solve_seconds = seconds_since(t0);
    report.fine_seconds += r.solve_seconds;
    r.energy = report.fine.energy;
    if (before.size() == labels.size())
      for (std::size_t f = 0; f < F; ++f) r.faces_changed += before[f] != labels[f] ? 1 : 0;
    report.rounds.push_back(r);
    if (round > 1 && double(r.faces_changed) < options.prior_rounds_settle * double(F)) break;
  }
  stage_done(options, "fine solve");

  // The terms of the final energy, unweighted; a fixed face adds nothing to
  // the data and prior terms (its unary is 0), so that the total is still
  // data + mu1 prior + mu2 disc + mu3 smooth.
  report.data_energy = report.prior_energy = report.disc_energy = report.smooth_energy = 0.0;
  for (std::size_t f = 0, next_fixed = 0; f < F; ++f) {
    if (next_fixed < fixed.faces.size() && fixed.faces[next_fixed] == f) {
      ++next_fixed;
      continue;
    }
    report.data_energy += data_costs[f * C + labels[f]];
    if (!prior.empty()) report.prior_energy += prior[f * C + labels[f]];
  }
  for (std::size_t e = 0; e < g.adjacency.size(); ++e)
    if (labels[g.adjacency[e][0]] != labels[g.adjacency[e][1]]) {
      report.smooth_energy += 1.0;
      report.disc_energy += disc[e];
    }
  report.total_energy = report.fine.energy;
  return labels;
}

} // namespace

/// Faces whose class masses are all zero.
static std::size_t faces_without_evidence(const Class_evidence& evidence)
{
  const std::size_t C = std::size_t(evidence.num_classes);
  std::size_t n = 0;
  for (std::size_t f = 0; f < evidence.num_faces(); ++f) {
    const double* m = evidence.mass.data() + f * C;
    n += std::all_of(m, m + C, [](double x) { return x == 0.0; }) ? 1 : 0;
  }
  return n;
}

/// The weights the user set: finite and >= 0 (a negative weight rewards what the
/// term penalises; NaN or infinity reaches the solver as a non-finite cost).
static void check_weights(const Labeling_options& options)
{
  const std::pair<const char*, const std::optional<double>*> weights[] = {
    {"mu1", &options.mu1}, {"mu2", &options.mu2}, {"mu3", &options.mu3}};
  for (const auto& [name, value] : weights)
    if (value->has_value() && !(std::isfinite(**value) && **value >= 0.0)) {
      char text[96];
      std::snprintf(text, sizeof text, "expected a finite weight >= 0, found %g", **value);
      throw Option_error(name, text);
    }
  if (options.prior_rounds < 1 || options.prior_rounds > 1000)
    throw Option_error("prior_rounds", "expected a number of fine solves in [1, 1000], found " +
                                         std::to_string(options.prior_rounds));
  if (!(options.prior_rounds_settle >= 0.0 && options.prior_rounds_settle <= 1.0)) {
    char text[96];
    std::snprintf(text, sizeof text, "expected a fraction of the faces in [0, 1], found %g", options.prior_rounds_settle);
    throw Option_error("prior_rounds_settle", text);
  }
}

/// Unseen_faces::void_label: label -1 for every face that no view with evidence sees.
static void void_unseen_faces(std::vector<int>& labels, const std::vector<float>& seen_area)
{
  for (std::size_t f = 0; f < labels.size() && f < seen_area.size(); ++f)
    if (!(seen_area[f] > 0.f)) labels[f] = -1;
}

Scene_labeling run_labeling(const Labeling_input& in, const Labeling_options& options)
{
  check_weights(options);
  if (!in.classes || in.classes->empty()) throw std::invalid_argument("labeling: no classes");
  if ((!in.data_costs || !in.geometry) && !in.triangles)
    throw std::invalid_argument("labeling: no triangles");
  static const std::vector<int> no_ground_truth;
  const std::vector<int>& ground_truth = in.ground_truth ? *in.ground_truth : no_ground_truth;
  options.prior.entry();  // an unknown prior fails before any work
  Scene_labeling out;
  Labeling_report& report = out.report;
  report.up = labeling_up(options.up, in.views);  // the user's, else the cameras'

  std::optional<Class_evidence> evidence;
  std::vector<float> own_costs;
  std::vector<float> void_seen_area;  // kept for Unseen_faces::void_label
  std::optional<Face_geometry> own_geometry;
  if (options.tile_job && (in.data_costs || !in.triangles || in.geometry))
    throw std::invalid_argument("labeling: the tile jobs need the triangles and the views, not data costs or geometry");
  // The tiles of both solves (doc/scale_out.md; none: untiled), known before
  // the data term when the solves are tiled, so that tiles_planned can refuse
  // a plan before the work.
  std::optional<Tile_plan> tiles;
  bool tiles_known = false;
  const bool argmax = options.method == Labeling_method::argmax && in.last_stage == Last_stage::fine_solve;
  if (!argmax && options.tiling.tile_size != 0 && !options.tile_job && in.last_stage != Last_stage::data_term) {
    if (!in.geometry) {
      const auto t0 = Clock::now();
      own_geometry = geometry_stage(in);
      report.graph_seconds = seconds_since(t0);
      stage_done(options, "graph");
    }
    tiles = labeling_tile_plan(in.geometry ? *in.geometry : *own_geometry, options, report);
    tiles_known = true;
    if (tiles) announce_tiles(*tiles, options);
  }
  if (!in.data_costs) {
    if (!in.views) throw std::invalid_argument("labeling: neither views nor data costs");
    const auto t0 = Clock::now();
    Data_term_options data = options.data;
    data.count_views = data.count_views || options.face_visibility;
    if (options.tile_job) {  // the file-based tiled mode (tile_jobs.h): its tiles need the geometry first
      Tile_job& job = *options.tile_job;
      const auto tg = Clock::now();
      own_geometry = geometry_stage(in);
      report.graph_seconds = seconds_since(tg);
      const Tile_job_layout layout = tile_job_layout(*in.triangles, *own_geometry, *in.views, options, report);
      if (job.step == Tile_job::Step::plan) {
        write_tile_plan(layout, in.views->size(), job);
        return out;
      }
      if (job.step == Tile_job::Step::run) {
        run_tile_job(*in.triangles, *in.views, *in.classes, data, layout, job);
        return out;
      }
      if (layout.tiled_solves) announce_tiles(layout.plan, options);  // before the merge reads the results
      evidence = merge_tile_jobs(layout, in.views->size(), int(in.classes->size()), data.count_views, job);
    } else {
      evidence = class_evidence_of_triangles(*in.triangles, *in.views, *in.classes, data);  // stage 1
    }
    report.views = std::move(evidence->views);
    report.unseen_faces = evidence->num_unseen();
    report.faces_without_evidence = faces_without_evidence(*evidence);
    out.posteriors = class_posteriors(*evidence);
    if (in.results) in.results->seen_area = evidence->seen_area;
    if (options.face_visibility) {
      out.view_count = std::move(evidence->view_count);
      out.visible_area = evidence->seen_area;
    }
    if (options.unseen == Unseen_faces::void_label) void_seen_area = evidence->seen_area;
    report.data_seconds = seconds_since(t0);
    stage_done(options, "visibility+data");
    if (in.last_stage == Last_stage::data_term) {
      if (in.results) in.results->data_costs = data_costs_from_posteriors(out.posteriors, options.data_epsilon);
      return out;
    }
  } else if (in.last_stage == Last_stage::data_term) {
    return out;  // the caller's own costs: nothing to run
  }

  if (!in.geometry && !own_geometry) {
    const auto t0 = Clock::now();
    own_geometry = geometry_stage(in);
    report.graph_seconds = seconds_since(t0);
    stage_done(options, "graph");
  }
  const Face_geometry& geometry = in.geometry ? *in.geometry : *own_geometry;
  report.faces = geometry.normals.size();
  report.edges = geometry.adjacency.size();

  const int C = static_cast<int>(in.classes->size());
  const Fixed_faces fixed = fixed_faces(in, geometry.normals.size(), C);
  for (const std::uint32_t f : fixed.faces)  // the user said its class: not void
    if (f < void_seen_area.size()) void_seen_area[f] = std::max(void_seen_area[f], 1.f);
  if (argmax) {
    if (!evidence) throw std::invalid_argument("labeling: the argmax method needs views, not data costs");
    // A fixed face is a seen face whose evidence is all for its class: it keeps
    // it, and unseen faces take their labels from it as from any seen face.
    for (std::size_t i = 0; i < fixed.faces.size(); ++i) {
      double* m = evidence->mass.data() + std::size_t(fixed.faces[i]) * std::size_t(C);
      std::fill(m, m + C, 0.0);
      m[fixed.classes[i]] = 1.0;
      evidence->seen_area[fixed.faces[i]] = std::max(evidence->seen_area[fixed.faces[i]], 1.f);
    }
    out.labels = argmax_labels(*evidence, geometry.adjacency);
    check_kept(out.labels, fixed, "argmax labeling", solver_or_default(options.solver_backend));
    void_unseen_faces(out.labels, void_seen_area);
    return out;
  }
  if (evidence) {
    evidence.reset();  // the evidence is F x C doubles: not kept through the solves
    own_costs = data_costs_from_posteriors(out.posteriors, options.data_epsilon);
  }
  if (!fixed.empty()) {
    if (in.data_costs) own_costs = *in.data_costs;  // the caller's table stays as given
    if (own_costs.size() == geometry.normals.size() * std::size_t(C)) certain_rows(own_costs, fixed, C);
  }
  const std::vector<float>& costs = in.data_costs && fixed.empty() ? *in.data_costs : own_costs;
  if (!tiles_known) tiles = labeling_tile_plan(geometry, options, report);  // data costs given, or the tile jobs' merge
  out.labels = mrf_stages(geometry, costs, in, fixed, ground_truth, tiles, options, report);
  void_unseen_faces(out.labels, void_seen_area);  // after the solve: see Labeling_options::unseen
  return out;
}

} // namespace sml::internal
