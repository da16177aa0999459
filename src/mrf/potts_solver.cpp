// SPDX-License-Identifier: GPL-3.0-or-later
// The solvers behind the pipeline's one seam (potts_solver.h).
#include <sml/mrf/potts_solver.h>

#include <sml/internal/cgal_alpha_expansion_input.h>

// Boost's Boykov-Kolmogorov code inside CGAL's adjacency-list backend trips
// GCC 12's -Wmaybe-uninitialized (a false positive in Boost, not ours).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>
#pragma GCC diagnostic pop

#include <chrono>

namespace sml {

Potts_solver potts_solver(Sml_alpha_expansion_tag)
{
  return {"sml", [](const Potts_problem& problem, std::vector<int>& labels, const Alpha_expansion_options& options,
                    Solve_stage) { return alpha_expansion(problem, labels, options); }};
}

Potts_solver potts_solver(Cgal_alpha_expansion_tag)
{
  return {"cgal", [](const Potts_problem& problem, std::vector<int>& labels, const Alpha_expansion_options&,
                     Solve_stage) {
            validate_potts_problem(problem, labels);
            const auto t0 = std::chrono::steady_clock::now();
            if (labels.empty()) labels = argmin_unary_labels(problem);
            Alpha_expansion_result r;
            r.initial_energy = potts_energy(problem, labels);
            internal::Cgal_alpha_expansion_input in = internal::cgal_alpha_expansion_input(problem, labels);
            CGAL::alpha_expansion_graphcut(in.edges, problem.weights, in.cost, in.labels,
                                           CGAL::Alpha_expansion_boost_adjacency_list_tag());
            labels.assign(in.labels.begin(), in.labels.end());
            // CGAL's returned energy is its own sum; ours is recomputed in sml's order for the report.
            r.energy = potts_energy(problem, labels);
            r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            return r;
          }};
}

const Potts_solver& solver_or_default(const Potts_solver& chosen)
{
  static const Potts_solver sml_solver = potts_solver(Sml_alpha_expansion_tag());
  return chosen ? chosen : sml_solver;
}

} // namespace sml
