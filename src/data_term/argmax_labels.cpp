// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/data_term.h>

#include <algorithm>
#include <deque>

namespace sml {

void fill_unlabeled_from_neighbors(std::vector<int>& labels,
                                   const std::vector<std::array<std::uint32_t, 2>>& adjacency)
{
  const std::size_t F = labels.size();
  // CSR adjacency, neighbours in increasing face order (deterministic).
  std::vector<std::uint32_t> offset(F + 1, 0);
  for (const auto& e : adjacency) {
    ++offset[e[0] + 1];
    ++offset[e[1] + 1];
  }
  for (std::size_t f = 0; f < F; ++f) offset[f + 1] += offset[f];
  std::vector<std::uint32_t> nbr(offset[F]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (const auto& e : adjacency) {
      nbr[fill[e[0]]++] = e[1];
      nbr[fill[e[1]]++] = e[0];
    }
  }
  std::vector<std::size_t> count;
  for (int l : labels)
    if (l >= 0) {
      if (std::size_t(l) >= count.size()) count.resize(l + 1, 0);
      ++count[l];
    }
  // Breadth-first by rings: every unlabeled facet of ring k+1 takes the
  // smallest label among its ring-k neighbours.
  std::vector<std::uint32_t> frontier;
  for (std::size_t f = 0; f < F; ++f)
    if (labels[f] >= 0) frontier.push_back(std::uint32_t(f));
  std::vector<std::uint32_t> next;
  std::vector<int> proposal(F, -1);
  while (!frontier.empty()) {
    next.clear();
    for (std::uint32_t f : frontier)
      for (std::uint32_t k = offset[f]; k < offset[f + 1]; ++k) {
        const std::uint32_t h = nbr[k];
        if (labels[h] >= 0) continue;
        if (proposal[h] < 0) next.push_back(h);
        if (proposal[h] < 0 || labels[f] < proposal[h]) proposal[h] = labels[f];
      }
    for (std::uint32_t h : next) labels[h] = proposal[h];
    frontier.swap(next);
  }
  if (count.empty()) return;
  // Components that nothing reached: the most frequent label of the faces
  // labelled on entry (counted before the fill, so that the filled faces do not vote).
  const int majority = int(std::max_element(count.begin(), count.end()) - count.begin());
  for (int& l : labels)
    if (l < 0) l = majority;
}

std::vector<int> argmax_labels(const Class_evidence& ev, const std::vector<std::array<std::uint32_t, 2>>& adjacency)
{
  const int C = ev.num_classes;
  std::vector<int> labels(ev.num_faces(), -1);
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (!ev.seen(f)) continue;
    const double* m = ev.mass.data() + f * C;
    if (std::all_of(m, m + C, [](double v) { return v <= 0.0; })) continue; // seen only through unknown pixels
    labels[f] = int(std::max_element(m, m + C) - m);
  }
  fill_unlabeled_from_neighbors(labels, adjacency);
  return labels;
}

} // namespace sml
