// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/label_faces.h>

#include <sml/error.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/priors/gravity_prior.h>
#include <sml/priors/prior_common.h>
#include <sml/visibility.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace sml {

const char* prior_name(Prior_kind prior)
{
  switch (prior) {
  case Prior_kind::local: return "local";
  case Prior_kind::none: return "none";
  case Prior_kind::gravity: return "gravity";
  case Prior_kind::global: return "global";
  case Prior_kind::robust: return "robust";
  }
  return "?";
}

bool parse_prior(const std::string& name, Prior_kind& prior)
{
  for (Prior_kind p : {Prior_kind::local, Prior_kind::none, Prior_kind::gravity, Prior_kind::global, Prior_kind::robust})
    if (name == prior_name(p)) {
      prior = p;
      return true;
    }
  return false;
}

Energy_weights default_energy_weights(Prior_kind prior)
{
  switch (prior) {
  case Prior_kind::gravity: return {0.4, 1.0, 1.0};
  case Prior_kind::global: return {0.2, 0.4, 0.4};
  case Prior_kind::local:
  case Prior_kind::robust:
  case Prior_kind::none: break;
  }
  return {0.2, 0.2, 1.0};
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The Potts problem with edge weights mu3 + mu2 * disc_e, where disc_e is
/// the discontinuity factor exp(-angle^2 / (2 (pi/2)^2)) of edge e.
Potts_problem make_problem(const Face_geometry& g, const std::vector<double>& disc, const std::vector<float>& unary,
                           int C, double mu2, double mu3)
{
  Potts_problem p;
  p.num_nodes = g.normals.size();
  p.num_labels = C;
  p.unary.assign(unary.begin(), unary.end());
  p.edges = g.adjacency;
  p.weights.resize(disc.size());
  for (std::size_t e = 0; e < disc.size(); ++e) p.weights[e] = mu3 + mu2 * disc[e];
  return p;
}

} // namespace

Face_geometry compute_face_geometry(const Mesh& mesh, const Triangle_arrays& triangles)
{
  Face_geometry g;
  g.normals = compute_face_normals(triangles);
  g.centroids = compute_face_centroids(triangles);
  g.areas = compute_face_areas(triangles);
  g.adjacency = mesh_face_adjacency(mesh);
  return g;
}

std::vector<int> label_from_data_costs(const Face_geometry& g, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, const Labeling_options& options,
                                       Labeling_report& report, const std::vector<int>& gt_faces)
{
  using clock = std::chrono::steady_clock;
  const int C = static_cast<int>(classes.size());
  const std::size_t F = g.normals.size();
  if (data_costs.size() != F * std::size_t(C))
    throw std::invalid_argument("label_from_data_costs: data costs are not faces x classes");

  Energy_weights w = default_energy_weights(options.prior);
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
  auto t0 = clock::now();
  std::vector<int> coarse;
  const bool needs_coarse = (options.prior == Prior_kind::local && options.histograms_from == Histogram_source::coarse) ||
                            options.prior == Prior_kind::global || options.prior == Prior_kind::robust;
  if (needs_coarse) {
    Potts_problem p = make_problem(g, disc, data_costs, C, 0.0, options.coarse_smoothness);
    report.coarse = alpha_expansion(p, coarse, options.solver);
  }
  report.coarse_seconds = seconds_since(t0);
  if (options.stage_done) options.stage_done("coarse solve");

  // The orientation prior.
  t0 = clock::now();
  std::vector<float> prior;
  switch (options.prior) {
  case Prior_kind::none: break;
  case Prior_kind::local: {
    const std::vector<int>* source = &coarse;
    if (options.histograms_from == Histogram_source::ground_truth) {
      if (gt_faces.size() != F)
        throw std::invalid_argument("histograms from ground truth: the scene has no gt_faces.txt for every face");
      source = &gt_faces;
    }
    prior = local_normal_prior(g.normals, g.centroids, *source, C, options.local, &report.local);
    report.histogram_seconds = report.local.histogram_seconds;
    break;
  }
  case Prior_kind::gravity: prior = gravity_prior(g.normals, class_orientations(classes), options.up); break;
  case Prior_kind::global: prior = global_normal_prior(g.normals, coarse, C, options.global); break;
  case Prior_kind::robust:
    prior = robust_normal_prior(g.normals, g.centroids, coarse, data_costs, C, options.local, options.robust, &report.local);
    report.histogram_seconds = report.local.histogram_seconds;
    break;
  }
  report.prior_seconds = seconds_since(t0);
  if (options.stage_done) options.stage_done("prior");

  // Fine labeling: every term.
  t0 = clock::now();
  std::vector<float> unary = data_costs;
  if (!prior.empty())
    for (std::size_t i = 0; i < unary.size(); ++i) unary[i] += float(w.mu1) * prior[i];
  Potts_problem fine = make_problem(g, disc, unary, C, w.mu2, w.mu3);
  std::vector<int> labels = coarse;  // warm start from the coarse labeling when there is one
  report.fine = alpha_expansion(fine, labels, options.solver);
  report.fine_seconds = seconds_since(t0);
  if (options.stage_done) options.stage_done("fine solve");

  // The terms of the final energy, unweighted.
  report.data_energy = report.prior_energy = report.disc_energy = report.smooth_energy = 0.0;
  for (std::size_t f = 0; f < F; ++f) {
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

Scene_labeling label_views(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                           const Labeling_options& options, const std::vector<int>& gt_faces)
{
  using clock = std::chrono::steady_clock;
  Scene_labeling out;
  Labeling_report& report = out.report;
  const int C = static_cast<int>(classes.size());

  auto t0 = clock::now();
  const Visibility_context visibility(mesh);
  Data_term_options data = options.data;
  if (data.palette.empty())
    for (const Class_info& c : classes) data.palette.push_back(c.rgb);
  const Class_evidence evidence = accumulate_class_evidence(views, C, visibility, data);
  report.views = evidence.views;
  report.unseen_faces = evidence.num_unseen();
  out.posteriors = class_posteriors(evidence);
  report.data_seconds = seconds_since(t0);
  if (options.stage_done) options.stage_done("visibility+data");

  t0 = clock::now();
  const Face_geometry geometry = compute_face_geometry(mesh, visibility.triangles());
  report.graph_seconds = seconds_since(t0);
  if (options.stage_done) options.stage_done("graph");
  report.faces = mesh.number_of_faces();
  report.edges = geometry.adjacency.size();

  if (options.method == Labeling_method::argmax) {
    out.labels = argmax_labels(evidence, geometry.adjacency);
    return out;
  }
  const std::vector<float> costs = data_costs(evidence, options.data_epsilon);
  out.labels = label_from_data_costs(geometry, costs, classes, options, report, gt_faces);
  return out;
}

} // namespace sml
