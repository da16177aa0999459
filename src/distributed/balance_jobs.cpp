// SPDX-License-Identifier: GPL-3.0-or-later
// Jobs of known sizes spread over processes, the same way on every process (process_group.h).
#include <sml/internal/process_group.h>

#include <algorithm>
#include <numeric>

namespace sml::internal {

std::vector<int> balance_jobs(const std::vector<std::size_t>& sizes, int processes)
{
  std::vector<int> owner(sizes.size(), 0);
  if (processes <= 1) return owner;
  std::vector<std::size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  std::vector<std::size_t> load(std::size_t(processes), 0);
  for (const std::size_t j : order) {
    const int p = int(std::min_element(load.begin(), load.end()) - load.begin());  // the first of the least loaded
    owner[j] = p;
    load[std::size_t(p)] += std::max<std::size_t>(sizes[j], 1);
  }
  return owner;
}

} // namespace sml::internal
