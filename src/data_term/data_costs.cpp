// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/data_term.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace sml {

std::vector<float> class_posteriors(const Class_evidence& ev)
{
  const int C = ev.num_classes;
  const std::size_t F = ev.num_faces();
  std::vector<float> p(F * C);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const double* m = ev.mass.data() + f * C;
      double sum = 0.0;
      for (int l = 0; l < C; ++l) sum += m[l];
      for (int l = 0; l < C; ++l) p[f * C + l] = sum > 0.0 ? float(m[l] / sum) : 1.f / C;
    }
  });
  return p;
}

std::vector<float> data_costs_from_posteriors(std::vector<float> posteriors, float epsilon)
{
  const float floor_cost = -std::log(epsilon);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, posteriors.size(), 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        posteriors[i] = posteriors[i] > epsilon ? -std::log(posteriors[i]) : floor_cost;
                    });
  return posteriors;
}

std::vector<float> data_costs(const Class_evidence& ev, float epsilon)
{
  return data_costs_from_posteriors(class_posteriors(ev), epsilon);
}

} // namespace sml
