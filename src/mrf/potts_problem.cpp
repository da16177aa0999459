// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/mrf/potts_problem.h>

#include <sml/internal/potts_terms.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sml {

// The checks, the energy and the argmin are those of the problem's terms
// (internal::Potts_terms, potts_terms.h): one implementation for a
// Potts_problem and for the tables a tiled solve reads.

void validate_potts_problem(const Potts_problem& problem, const std::vector<int>& labels)
{
  if (problem.num_labels < 1 && problem.num_nodes > 0)
    throw std::invalid_argument("Potts problem: num_labels must be at least 1");
  if (problem.unary.size() != problem.num_nodes * static_cast<std::size_t>(std::max(problem.num_labels, 0)))
    throw std::invalid_argument("Potts problem: unary has " + std::to_string(problem.unary.size()) +
                                " costs, expected num_nodes x num_labels = " +
                                std::to_string(problem.num_nodes * static_cast<std::size_t>(std::max(problem.num_labels, 0))));
  if (problem.weights.size() != problem.edges.size())
    throw std::invalid_argument("Potts problem: " + std::to_string(problem.edges.size()) + " edges but " +
                                std::to_string(problem.weights.size()) + " weights");
  internal::Potts_terms(problem).validate(labels);
}

double potts_energy(const Potts_problem& problem, const std::vector<int>& labels)
{
  return internal::Potts_terms(problem).energy(labels);
}

std::vector<int> argmin_unary_labels(const Potts_problem& problem)
{
  return internal::Potts_terms(problem).argmin_labels();
}

} // namespace sml
