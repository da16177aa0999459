// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MRF_POTTS_SOLVER_H
#define SML_MRF_POTTS_SOLVER_H

/// \file potts_solver.h
/// The one seam through which the pipeline solves its MRFs (the coarse and the
/// fine Potts problems): a `Potts_solver` is a name and a function. Solvers are
/// chosen as in `CGAL::alpha_expansion_graphcut`, by a tag:
/// `potts_solver(Sml_alpha_expansion_tag())` (the default: alpha-expansion on
/// Boost's Boykov-Kolmogorov max-flow over a compact CSR graph,
/// mrf/alpha_expansion.h) or `potts_solver(Cgal_alpha_expansion_tag())`
/// (CGAL's own `alpha_expansion_graphcut` with its Boost adjacency-list
/// backend, a reference). Any function with the signature below is a solver
/// too (doc/architecture.md, "How to add a solver").

#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/potts_problem.h>

#include <functional>
#include <string>
#include <vector>

namespace sml {

/// Which of the pipeline's problems a solve is.
enum class Solve_stage { coarse, fine };

/// A solver of Potts problems.
struct Potts_solver
{
  std::string name;
  /// Minimises the energy of `problem`; `labels` holds the start (empty:
  /// the solver's choice, sml's is the argmin of the unaries) and receives the
  /// result. Must return at least `energy` (of the labels returned) and
  /// `initial_energy`; `options` are the user's sweeps and tolerance.
  std::function<Alpha_expansion_result(const Potts_problem& problem, std::vector<int>& labels,
                                       const Alpha_expansion_options& options, Solve_stage stage)>
    solve;

  explicit operator bool() const { return static_cast<bool>(solve); }
};

/// Tag of sml's alpha-expansion (the default).
struct Sml_alpha_expansion_tag {};
/// Tag of CGAL's `alpha_expansion_graphcut` with the Boost adjacency-list
/// backend (`CGAL::Alpha_expansion_boost_adjacency_list_tag`). It runs its own
/// sweeps until no move lowers the energy (`max_sweeps` and the tolerance are
/// not used; `sweeps` and `expansions` are reported as 0).
struct Cgal_alpha_expansion_tag {};

Potts_solver potts_solver(Sml_alpha_expansion_tag);
Potts_solver potts_solver(Cgal_alpha_expansion_tag);

/// The solver a labeling uses: `chosen`, or sml's when `chosen` is empty.
const Potts_solver& solver_or_default(const Potts_solver& chosen);

} // namespace sml

#endif // SML_MRF_POTTS_SOLVER_H
