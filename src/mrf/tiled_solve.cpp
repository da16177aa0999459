// SPDX-License-Identifier: GPL-3.0-or-later
// A Potts problem solved in tiles, then seam strips (tiled_solve.h, doc/scale_out.md).
#include <sml/mrf/tiled_solve.h>

#include <sml/internal/potts_terms.h>
#include <sml/internal/process_group.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace sml {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint32_t npos = std::numeric_limits<std::uint32_t>::max();

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Division rounded towards minus infinity (cells may have negative coordinates).
std::int32_t floor_div(std::int32_t a, std::int32_t b)
{
  const std::int32_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

/// Lexicographic (z, y, x) order of blocks and cells.
bool zyx_less(const Cell_coordinates& a, const Cell_coordinates& b)
{
  if (a[2] != b[2]) return a[2] < b[2];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[0] < b[0];
}

struct Zyx_less
{
  bool operator()(const Cell_coordinates& a, const Cell_coordinates& b) const { return zyx_less(a, b); }
};

/// A node-sized scratch array per thread, reset after use (only the touched
/// entries), so that a region costs its own size, not the problem's.
class Node_scratch
{
public:
  explicit Node_scratch(std::size_t num_nodes) : m_pool([num_nodes] { return std::vector<std::uint32_t>(num_nodes, npos); }) {}
  std::vector<std::uint32_t>& local() { return m_pool.local(); }

private:
  tbb::enumerable_thread_specific<std::vector<std::uint32_t>> m_pool;
};

using internal::Potts_terms;
using Edge = Potts_terms::Edge;

Potts_problem restrict_with(const Potts_terms& terms, const Potts_incidence& incidence,
                            const std::vector<std::uint32_t>& region, const std::vector<int>& labels,
                            std::vector<std::uint32_t>& local)
{
  const std::size_t L = std::size_t(terms.num_labels());
  const std::vector<Edge>& edges = terms.edges();
  Potts_problem sub;
  sub.num_nodes = region.size();
  sub.num_labels = terms.num_labels();
  sub.unary.resize(region.size() * L);
  for (std::size_t i = 0; i < region.size(); ++i) {
    local[region[i]] = std::uint32_t(i);
    terms.unary_row(region[i], sub.unary.data() + i * L);
  }
  std::vector<std::uint32_t> kept;
  for (std::size_t i = 0; i < region.size(); ++i) {
    const std::uint32_t v = region[i];
    for (std::size_t k = incidence.offsets[v]; k < incidence.offsets[v + 1]; ++k) {
      const std::uint32_t e = incidence.edges[k];
      const std::uint32_t u = edges[e][0] == v ? edges[e][1] : edges[e][0];
      if (local[u] != npos) {
        if (u >= v) kept.push_back(e);  // each inner edge once (a self-loop is listed once)
        continue;
      }
      // u is fixed: w [l_v != l_u] is w for every label of v but l_u.
      const double w = terms.weight(e);
      const int lu = labels[u];
      double* row = sub.unary.data() + i * L;
      for (int l = 0; l < terms.num_labels(); ++l)
        if (l != lu) row[l] += w;
    }
  }
  std::sort(kept.begin(), kept.end());
  sub.edges.resize(kept.size());
  sub.weights.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const auto& e = edges[kept[k]];
    sub.edges[k] = {local[e[0]], local[e[1]]};
    sub.weights[k] = terms.weight(kept[k]);
  }
  for (const std::uint32_t v : region) local[v] = npos;
  return sub;
}

Region_solve solve_with(const Potts_terms& terms, const Potts_incidence& incidence,
                        const std::vector<std::uint32_t>& region, const std::vector<int>& labels,
                        const Potts_solver& solver, const Alpha_expansion_options& options, Solve_stage stage,
                        std::vector<std::uint32_t>& local)
{
  const Potts_problem sub = restrict_with(terms, incidence, region, labels, local);
  Region_solve out;
  out.labels.resize(region.size());
  for (std::size_t i = 0; i < region.size(); ++i) out.labels[i] = labels[region[i]];
  out.result = solver.solve(sub, out.labels, options, stage);
  if (out.labels.size() != region.size())
    throw std::invalid_argument("tiled_solve: solver '" + solver.name + "' returned " +
                                std::to_string(out.labels.size()) + " labels for a region of " +
                                std::to_string(region.size()) + " nodes");
  return out;
}

void check_region(std::size_t num_nodes, const std::vector<std::uint32_t>& region)
{
  for (std::size_t i = 0; i < region.size(); ++i)
    if (region[i] >= num_nodes || (i > 0 && region[i] <= region[i - 1]))
      throw std::invalid_argument("tiled_solve: a region's nodes must be increasing node indices");
}

/// What a region's solve hands back: the labels the step keeps (the core's,
/// in core order, for a tile; the region's, in region order, for a strip or a
/// core), the solver's counts and the region's size.
struct Region_outcome
{
  std::vector<int> labels;
  Alpha_expansion_result result;
  std::size_t region_size = 0;
};

/// Runs `job(k)` for every region k of a step on the processes of
/// current_process_group(): region k on the process balance_jobs() gives it
/// (the same on every process: a function of the sizes and the process count),
/// the regions of a process in parallel, the largest first; then every
/// process receives every outcome (all_gather). The regions of a step read
/// only the labels before the step, so where a region is solved does not
/// change its outcome: the labels are those of one process bit for bit.
template <class Job>
std::vector<Region_outcome> solve_regions_on_processes(const std::vector<std::size_t>& sizes, const Job& job)
{
  internal::Process_group& group = internal::current_process_group();
  const int P = group.size(), me = group.rank();
  const std::vector<int> owner = internal::balance_jobs(sizes, P);
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < sizes.size(); ++k)
    if (owner[k] == me) mine.push_back(k);
  std::stable_sort(mine.begin(), mine.end(), [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  std::vector<Region_outcome> out(sizes.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mine.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) out[mine[i]] = job(mine[i]);
  });
  if (P == 1) return out;
  internal::Message_writer w;
  for (const std::size_t k : mine) {
    const Region_outcome& o = out[k];
    w.value(std::uint64_t(k)).vector(o.labels).value(std::uint64_t(o.region_size));
    w.value(std::int32_t(o.result.sweeps)).value(std::int32_t(o.result.expansions));
    w.value(std::int32_t(o.result.accepted_expansions));
  }
  const std::vector<internal::Message> all = group.all_gather(w.take());
  for (int p = 0; p < P; ++p) {
    if (p == me) continue;
    internal::Message_reader r(all[std::size_t(p)]);
    while (!r.at_end()) {
      const std::uint64_t k = r.value<std::uint64_t>();
      if (k >= out.size() || owner[k] != p)
        throw std::logic_error("tiled_solve: process " + std::to_string(p) + " sent the outcome of region " +
                               std::to_string(k) + ", which it does not solve");
      Region_outcome& o = out[k];
      o.labels = r.vector<int>();
      o.region_size = std::size_t(r.value<std::uint64_t>());
      o.result.sweeps = r.value<std::int32_t>();
      o.result.expansions = r.value<std::int32_t>();
      o.result.accepted_expansions = r.value<std::int32_t>();
    }
  }
  return out;
}

} // namespace

Tile_plan make_tile_plan(std::vector<Cell_coordinates> node_cells, int tile_size)
{
  if (tile_size < 1) throw std::invalid_argument("make_tile_plan: tile_size must be >= 1, got " + std::to_string(tile_size));
  if (node_cells.size() >= npos) throw std::invalid_argument("make_tile_plan: more than 2^32 - 2 nodes");
  Tile_plan plan;
  plan.tile_size = tile_size;
  plan.node_cells = std::move(node_cells);
  const std::size_t n = plan.node_cells.size();
  const auto block_of = [tile_size](const Cell_coordinates& c) {
    return Cell_coordinates{floor_div(c[0], tile_size), floor_div(c[1], tile_size), floor_div(c[2], tile_size)};
  };
  // The distinct blocks, in (z, y, x) order; a node's tile is its block's rank.
  std::map<Cell_coordinates, std::uint32_t, Zyx_less> blocks;
  Cell_coordinates last{0, 0, 0};
  bool have_last = false;
  for (std::size_t v = 0; v < n; ++v) {
    const Cell_coordinates b = block_of(plan.node_cells[v]);
    if (have_last && b == last) continue;  // neighbouring nodes are mostly in one tile
    blocks.emplace(b, 0);
    last = b;
    have_last = true;
  }
  plan.tiles.reserve(blocks.size());
  for (auto& [b, index] : blocks) {
    index = std::uint32_t(plan.tiles.size());
    plan.tiles.push_back(b);
  }
  plan.node_tile.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      const Cell_coordinates b = block_of(plan.node_cells[v]);
      plan.node_tile[v] = std::uint32_t(std::lower_bound(plan.tiles.begin(), plan.tiles.end(), b, Zyx_less()) -
                                        plan.tiles.begin());
    }
  });
  // Nodes of every tile, increasing (a counting sort).
  plan.tile_offsets.assign(plan.tiles.size() + 1, 0);
  for (const std::uint32_t t : plan.node_tile) ++plan.tile_offsets[t + 1];
  std::partial_sum(plan.tile_offsets.begin(), plan.tile_offsets.end(), plan.tile_offsets.begin());
  plan.tile_nodes.resize(n);
  std::vector<std::size_t> next(plan.tile_offsets.begin(), plan.tile_offsets.end() - 1);
  for (std::size_t v = 0; v < n; ++v) plan.tile_nodes[next[plan.node_tile[v]]++] = std::uint32_t(v);
  return plan;
}

namespace {

Potts_incidence incidence_of(std::size_t num_nodes, const std::vector<Edge>& edges)
{
  Potts_incidence inc;
  inc.offsets.assign(num_nodes + 1, 0);
  for (const auto& e : edges) {
    ++inc.offsets[e[0] + 1];
    if (e[1] != e[0]) ++inc.offsets[e[1] + 1];
  }
  std::partial_sum(inc.offsets.begin(), inc.offsets.end(), inc.offsets.begin());
  inc.edges.resize(inc.offsets.back());
  std::vector<std::size_t> next(inc.offsets.begin(), inc.offsets.end() - 1);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto& e = edges[k];
    inc.edges[next[e[0]]++] = std::uint32_t(k);
    if (e[1] != e[0]) inc.edges[next[e[1]]++] = std::uint32_t(k);
  }
  return inc;
}

} // namespace

Potts_incidence make_potts_incidence(const Potts_problem& problem) { return incidence_of(problem.num_nodes, problem.edges); }

std::vector<std::uint32_t> tile_region(const Tile_plan& plan, std::size_t t, int halo)
{
  if (t >= plan.num_tiles()) throw std::invalid_argument("tile_region: no tile " + std::to_string(t));
  if (halo < 0) throw std::invalid_argument("tile_region: halo must be >= 0, got " + std::to_string(halo));
  const std::int64_t N = plan.tile_size;
  const Cell_coordinates& block = plan.tiles[t];
  if (halo == 0) return {plan.tile_nodes.begin() + std::ptrdiff_t(plan.tile_offsets[t]),
                         plan.tile_nodes.begin() + std::ptrdiff_t(plan.tile_offsets[t + 1])};
  // The cells of the region, and the tiles that can hold them.
  std::array<std::int64_t, 3> lo{}, hi{};
  const std::int64_t reach = (std::int64_t(halo) + N - 1) / N;  // tiles a halo reaches on each side
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::int64_t(block[a]) * N - halo;
    hi[a] = (std::int64_t(block[a]) + 1) * N + halo;  // exclusive
  }
  // Only the blocks that exist: a halo larger than the scene costs the scene, not the halo cubed.
  std::array<std::int64_t, 3> d_lo{}, d_hi{};
  for (int a = 0; a < 3; ++a) {
    std::int64_t b_lo = block[a], b_hi = block[a];
    for (const Cell_coordinates& b : plan.tiles) {
      b_lo = std::min<std::int64_t>(b_lo, b[a]);
      b_hi = std::max<std::int64_t>(b_hi, b[a]);
    }
    d_lo[a] = std::max(-reach, b_lo - block[a]);
    d_hi[a] = std::min(reach, b_hi - block[a]);
  }
  std::vector<std::uint32_t> region;
  for (std::int64_t dz = d_lo[2]; dz <= d_hi[2]; ++dz)
    for (std::int64_t dy = d_lo[1]; dy <= d_hi[1]; ++dy)
      for (std::int64_t dx = d_lo[0]; dx <= d_hi[0]; ++dx) {
        const std::int64_t b[3] = {block[0] + dx, block[1] + dy, block[2] + dz};
        if (b[0] < INT32_MIN || b[0] > INT32_MAX || b[1] < INT32_MIN || b[1] > INT32_MAX || b[2] < INT32_MIN ||
            b[2] > INT32_MAX)
          continue;
        const Cell_coordinates key{std::int32_t(b[0]), std::int32_t(b[1]), std::int32_t(b[2])};
        const auto it = std::lower_bound(plan.tiles.begin(), plan.tiles.end(), key, Zyx_less());
        if (it == plan.tiles.end() || *it != key) continue;
        const std::size_t u = std::size_t(it - plan.tiles.begin());
        const bool whole = dx == 0 && dy == 0 && dz == 0;
        for (std::size_t k = plan.tile_offsets[u]; k < plan.tile_offsets[u + 1]; ++k) {
          const std::uint32_t v = plan.tile_nodes[k];
          const Cell_coordinates& c = plan.node_cells[v];
          if (whole || (c[0] >= lo[0] && c[0] < hi[0] && c[1] >= lo[1] && c[1] < hi[1] && c[2] >= lo[2] && c[2] < hi[2]))
            region.push_back(v);
        }
      }
  std::sort(region.begin(), region.end());
  return region;
}

namespace {

/// The region size of every tile of `tiles` (sorted (z, y, x), blocks of N
/// cells) with `halo`, from the nodes per cell.
std::vector<std::size_t> region_sizes_of_counts(const Cell_counts& counts, const std::vector<Cell_coordinates>& tiles,
                                                int tile_size, int halo)
{
  const std::size_t T = tiles.size();
  std::vector<std::size_t> sizes(T, 0);
  // A cell c is in the region of block b along an axis when
  // b N - halo <= c < (b + 1) N + halo, that is floor((c - halo) / N) <= b <= floor((c + halo) / N).
  const std::int64_t N = tile_size, H = halo;
  const auto floor_div64 = [](std::int64_t a, std::int64_t b) { return a / b - ((a % b != 0 && a < 0) ? 1 : 0); };
  std::array<std::int64_t, 3> t_lo{}, t_hi{};  // the tiles' extent, to clamp a halo larger than the scene
  for (int a = 0; a < 3; ++a) {
    t_lo[a] = std::numeric_limits<std::int64_t>::max();
    t_hi[a] = std::numeric_limits<std::int64_t>::min();
    for (const Cell_coordinates& b : tiles) {
      t_lo[a] = std::min<std::int64_t>(t_lo[a], b[a]);
      t_hi[a] = std::max<std::int64_t>(t_hi[a], b[a]);
    }
  }
  for (std::size_t k = 0; k < counts.cells.size(); ++k) {
    const Cell_coordinates& c = counts.cells[k];
    const std::size_t count = counts.nodes[k];
    std::array<std::int64_t, 3> lo{}, hi{};
    std::int64_t volume = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(t_lo[a], floor_div64(std::int64_t(c[a]) - H, N));
      hi[a] = std::min(t_hi[a], floor_div64(std::int64_t(c[a]) + H, N));
      volume *= std::max<std::int64_t>(0, hi[a] - lo[a] + 1);
    }
    if (volume == 0) continue;
    if (std::uint64_t(volume) > T) {  // a wide halo: test every tile rather than every block of the box
      for (std::size_t t = 0; t < T; ++t) {
        bool in = true;
        for (int a = 0; a < 3; ++a) in = in && tiles[t][a] >= lo[a] && tiles[t][a] <= hi[a];
        if (in) sizes[t] += count;
      }
      continue;
    }
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {  // within the tiles' extent: int32
          const Cell_coordinates key{std::int32_t(x), std::int32_t(y), std::int32_t(z)};
          const auto it = std::lower_bound(tiles.begin(), tiles.end(), key, Zyx_less());
          if (it != tiles.end() && *it == key) sizes[std::size_t(it - tiles.begin())] += count;
        }
  }
  return sizes;
}

} // namespace

Cell_counts count_nodes_per_cell(const std::vector<Cell_coordinates>& node_cells)
{
  // Runs of equal cells first (neighbouring nodes mostly share a cell), then the distinct cells.
  std::map<Cell_coordinates, std::size_t, Zyx_less> per_cell;
  Cell_coordinates last{0, 0, 0};
  std::size_t run = 0;
  for (const Cell_coordinates& c : node_cells) {
    if (run > 0 && c != last) {
      per_cell[last] += run;
      run = 0;
    }
    last = c;
    ++run;
  }
  if (run > 0) per_cell[last] += run;
  Cell_counts counts;
  counts.cells.reserve(per_cell.size());
  counts.nodes.reserve(per_cell.size());
  for (const auto& [c, n] : per_cell) {
    counts.cells.push_back(c);
    counts.nodes.push_back(n);
  }
  return counts;
}

void tile_sizes_of_counts(const Cell_counts& counts, int tile_size, int halo, std::vector<std::size_t>& core_sizes,
                          std::vector<std::size_t>& region_sizes)
{
  if (tile_size < 1)
    throw std::invalid_argument("tile_sizes_of_counts: tile_size must be >= 1, got " + std::to_string(tile_size));
  if (halo < 0) throw std::invalid_argument("tile_sizes_of_counts: halo must be >= 0, got " + std::to_string(halo));
  // The block of every cell; the distinct blocks in (z, y, x) order are the
  // tiles as make_tile_plan numbers them.
  std::vector<Cell_coordinates> blocks;
  blocks.reserve(counts.cells.size());
  for (const Cell_coordinates& c : counts.cells)
    blocks.push_back({floor_div(c[0], tile_size), floor_div(c[1], tile_size), floor_div(c[2], tile_size)});
  std::vector<Cell_coordinates> tiles = blocks;
  std::sort(tiles.begin(), tiles.end(), Zyx_less());
  tiles.erase(std::unique(tiles.begin(), tiles.end()), tiles.end());
  core_sizes.assign(tiles.size(), 0);
  for (std::size_t k = 0; k < blocks.size(); ++k)
    core_sizes[std::size_t(std::lower_bound(tiles.begin(), tiles.end(), blocks[k], Zyx_less()) - tiles.begin())] +=
      counts.nodes[k];
  region_sizes = halo == 0 ? core_sizes : region_sizes_of_counts(counts, tiles, tile_size, halo);
}

std::vector<std::size_t> tile_region_sizes(const Tile_plan& plan, int halo)
{
  if (halo < 0) throw std::invalid_argument("tile_region_sizes: halo must be >= 0, got " + std::to_string(halo));
  const std::size_t T = plan.num_tiles();
  std::vector<std::size_t> sizes(T, 0);
  if (halo == 0) {
    for (std::size_t t = 0; t < T; ++t) sizes[t] = plan.tile_core_size(t);
    return sizes;
  }
  return region_sizes_of_counts(count_nodes_per_cell(plan.node_cells), plan.tiles, plan.tile_size, halo);
}

Potts_problem restrict_potts_problem(const Potts_problem& problem, const Potts_incidence& incidence,
                                     const std::vector<std::uint32_t>& region, const std::vector<int>& labels)
{
  check_region(problem.num_nodes, region);
  if (labels.size() != problem.num_nodes) throw std::invalid_argument("restrict_potts_problem: labels do not fit the problem");
  std::vector<std::uint32_t> local(problem.num_nodes, npos);
  return restrict_with(Potts_terms(problem), incidence, region, labels, local);
}

Region_solve solve_region(const Potts_problem& problem, const Potts_incidence& incidence,
                          const std::vector<std::uint32_t>& region, const std::vector<int>& labels,
                          const Potts_solver& solver, const Alpha_expansion_options& options, Solve_stage stage)
{
  check_region(problem.num_nodes, region);
  if (labels.size() != problem.num_nodes) throw std::invalid_argument("solve_region: labels do not fit the problem");
  std::vector<std::uint32_t> local(problem.num_nodes, npos);
  return solve_with(Potts_terms(problem), incidence, region, labels, solver, options, stage, local);
}

namespace {

std::vector<Seam_strip> strips_of(std::size_t num_nodes, const std::vector<Edge>& edges,
                                  const Potts_incidence& incidence, const Tile_plan& plan, int seam_width)
{
  if (seam_width < 0) throw std::invalid_argument("seam_strips: seam_width must be >= 0, got " + std::to_string(seam_width));
  std::vector<Seam_strip> strips;
  if (seam_width == 0 || plan.num_tiles() < 2) return strips;
  // Seeds: (pair of tiles, node of one of them with a neighbour in the other).
  const std::uint64_t T = plan.num_tiles();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> seeds;
  for (const auto& e : edges) {
    const std::uint32_t ta = plan.node_tile[e[0]], tb = plan.node_tile[e[1]];
    if (ta == tb) continue;
    const std::uint64_t key = std::uint64_t(std::min(ta, tb)) * T + std::max(ta, tb);
    seeds.emplace_back(key, e[0]);
    seeds.emplace_back(key, e[1]);
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::vector<std::size_t> first;  // first seed of every pair
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (k == 0 || seeds[k].first != seeds[k - 1].first) first.push_back(k);
  first.push_back(seeds.size());
  strips.resize(first.size() - 1);
  Node_scratch scratch(num_nodes);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, strips.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<std::uint32_t>& depth = scratch.local();
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      Seam_strip& strip = strips[s];
      strip.a = std::uint32_t(seeds[first[s]].first / T);
      strip.b = std::uint32_t(seeds[first[s]].first % T);
      // Breadth-first from the seeds (depth 1) through edges inside a and b.
      std::vector<std::uint32_t>& nodes = strip.nodes;
      for (std::size_t k = first[s]; k < first[s + 1]; ++k) {
        nodes.push_back(seeds[k].second);
        depth[seeds[k].second] = 1;
      }
      for (std::size_t head = 0; head < nodes.size(); ++head) {
        const std::uint32_t v = nodes[head];
        if (depth[v] >= std::uint32_t(seam_width)) continue;
        for (std::size_t k = incidence.offsets[v]; k < incidence.offsets[v + 1]; ++k) {
          const auto& e = edges[incidence.edges[k]];
          const std::uint32_t u = e[0] == v ? e[1] : e[0];
          if (depth[u] != npos || (plan.node_tile[u] != strip.a && plan.node_tile[u] != strip.b)) continue;
          depth[u] = depth[v] + 1;
          nodes.push_back(u);
        }
      }
      for (const std::uint32_t v : nodes) depth[v] = npos;
      std::sort(nodes.begin(), nodes.end());
    }
  });
  return strips;
}

std::vector<std::vector<std::size_t>> batches_of(std::size_t num_nodes, const std::vector<Edge>& edges,
                                                 const std::vector<Seam_strip>& strips)
{
  const std::size_t S = strips.size();
  std::vector<std::vector<std::size_t>> batches;
  if (S == 0) return batches;
  // The strips of every node, CSR.
  std::vector<std::uint32_t> offsets(num_nodes + 1, 0);
  for (const Seam_strip& s : strips)
    for (const std::uint32_t v : s.nodes) ++offsets[v + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<std::uint32_t> member(offsets.back());
  {
    std::vector<std::uint32_t> next(offsets.begin(), offsets.end() - 1);
    for (std::size_t s = 0; s < S; ++s)
      for (const std::uint32_t v : strips[s].nodes) member[next[v]++] = std::uint32_t(s);
  }
  // Conflicting pairs (s < t): a shared node, or an edge between them.
  std::vector<std::uint64_t> conflicts;
  const auto add = [&](std::uint32_t s, std::uint32_t t) {
    if (s == t) return;
    conflicts.push_back(std::uint64_t(std::min(s, t)) * S + std::max(s, t));
    if (conflicts.size() > (std::size_t(1) << 22)) {
      std::sort(conflicts.begin(), conflicts.end());
      conflicts.erase(std::unique(conflicts.begin(), conflicts.end()), conflicts.end());
    }
  };
  for (std::size_t v = 0; v < num_nodes; ++v)
    for (std::uint32_t i = offsets[v]; i < offsets[v + 1]; ++i)
      for (std::uint32_t j = i + 1; j < offsets[v + 1]; ++j) add(member[i], member[j]);
  for (const auto& e : edges)
    for (std::uint32_t i = offsets[e[0]]; i < offsets[e[0] + 1]; ++i)
      for (std::uint32_t j = offsets[e[1]]; j < offsets[e[1] + 1]; ++j) add(member[i], member[j]);
  std::sort(conflicts.begin(), conflicts.end());
  conflicts.erase(std::unique(conflicts.begin(), conflicts.end()), conflicts.end());
  std::vector<std::vector<std::size_t>> neighbours(S);
  for (const std::uint64_t c : conflicts) {
    neighbours[c / S].push_back(std::size_t(c % S));
    neighbours[c % S].push_back(std::size_t(c / S));
  }
  // Greedy colouring in strip order: the smallest colour no earlier neighbour has.
  std::vector<std::size_t> colour(S, S);
  for (std::size_t s = 0; s < S; ++s) {
    std::vector<char> used(neighbours[s].size() + 1, 0);
    for (const std::size_t t : neighbours[s])
      if (colour[t] < used.size()) used[colour[t]] = 1;
    std::size_t c = 0;
    while (used[c]) ++c;
    colour[s] = c;
    if (c >= batches.size()) batches.resize(c + 1);
    batches[c].push_back(s);
  }
  return batches;
}

} // namespace

std::vector<Seam_strip> seam_strips(const Potts_problem& problem, const Potts_incidence& incidence,
                                    const Tile_plan& plan, int seam_width)
{
  return strips_of(problem.num_nodes, problem.edges, incidence, plan, seam_width);
}

std::vector<std::vector<std::size_t>> seam_batches(const Potts_problem& problem, const std::vector<Seam_strip>& strips)
{
  return batches_of(problem.num_nodes, problem.edges, strips);
}

Alpha_expansion_result tiled_solve(const Potts_problem& problem, std::vector<int>& labels, const Tile_plan& plan,
                                   const Tiling_options& tiling, const Potts_solver& solver,
                                   const Alpha_expansion_options& options, Solve_stage stage,
                                   Tiled_solve_report* report)
{
  return internal::tiled_solve(Potts_terms(problem), labels, plan, tiling, solver, options, stage, report);
}

Alpha_expansion_result internal::tiled_solve(const Potts_terms& problem, std::vector<int>& labels, const Tile_plan& plan,
                                             const Tiling_options& tiling, const Potts_solver& given_solver,
                                             const Alpha_expansion_options& options, Solve_stage stage,
                                             Tiled_solve_report* report)
{
  const auto t_start = Clock::now();
  problem.validate(labels);
  if (plan.node_tile.size() != problem.num_nodes() || plan.node_cells.size() != problem.num_nodes())
    throw std::invalid_argument("tiled_solve: the tile plan has " + std::to_string(plan.node_tile.size()) +
                                " nodes, the problem " + std::to_string(problem.num_nodes()));
  if (tiling.tile_size < 1 || tiling.halo < 0 || tiling.seam_width < 0)
    throw std::invalid_argument("tiled_solve: tile_size must be >= 1, halo and seam_width >= 0");
  const Potts_solver& solver = solver_or_default(given_solver);
  // The subproblems run concurrently: no progress callback from inside them.
  Alpha_expansion_options inner = options;
  inner.sweep_done = nullptr;

  if (labels.empty()) labels = problem.argmin_labels();
  Alpha_expansion_result total;
  Tiled_solve_report local_report;
  Tiled_solve_report& rep = report ? *report : local_report;
  rep = Tiled_solve_report();
  rep.tiled = true;
  rep.options = tiling;
  rep.tiles = plan.num_tiles();
  double energy = total.initial_energy = rep.initial_energy = problem.energy(labels);
  const auto add_result = [&total](const Alpha_expansion_result& r) {
    total.expansions += r.expansions;
    total.accepted_expansions += r.accepted_expansions;
    total.sweeps = std::max(total.sweeps, r.sweeps);
  };
  const Potts_incidence incidence = incidence_of(problem.num_nodes(), problem.edges());
  Node_scratch scratch(problem.num_nodes());
  const int num_steps_hint = 2;  // for the progress callback: tiles, then the seams

  // Keeps the step's labels `next` unless they raise the whole energy, and records the step.
  const auto finish_step = [&](Tiled_solve_step& step, std::vector<int>& next, Clock::time_point t0) {
    const double e = problem.energy(next);
    step.accepted = e <= energy;
    if (step.accepted) {
      labels.swap(next);
      energy = e;
    }
    step.energy = energy;
    step.seconds = seconds_since(t0);
    rep.steps.push_back(step);
  };

  // Step 1: the tiles, in parallel (on the processes, then each process's
  // tiles in parallel), the largest first (the order does not change the result).
  {
    const auto t0 = Clock::now();
    const std::size_t T = plan.num_tiles();
    std::vector<std::size_t> core_sizes(T);
    for (std::size_t t = 0; t < T; ++t) core_sizes[t] = plan.tile_core_size(t);
    const std::vector<Region_outcome> outcomes = solve_regions_on_processes(core_sizes, [&](std::size_t t) {
      const std::vector<std::uint32_t> region = tile_region(plan, t, tiling.halo);
      Region_solve solved = solve_with(problem, incidence, region, labels, solver, inner, stage, scratch.local());
      // Keep the core: the region's nodes of tile t, in the order of plan.tile_nodes.
      Region_outcome o;
      o.labels.reserve(plan.tile_core_size(t));
      for (std::size_t i = 0; i < region.size(); ++i)
        if (plan.node_tile[region[i]] == t) o.labels.push_back(solved.labels[i]);
      o.result = solved.result;
      o.region_size = region.size();
      return o;
    });
    std::vector<int> next(labels.size());
    std::vector<Alpha_expansion_result> results(T);
    std::vector<std::size_t> region_sizes(T);
    for (std::size_t t = 0; t < T; ++t) {
      const std::uint32_t* core = plan.tile_nodes.data() + plan.tile_offsets[t];
      if (outcomes[t].labels.size() != plan.tile_core_size(t))
        throw std::logic_error("tiled_solve: tile " + std::to_string(t) + " came back with " +
                               std::to_string(outcomes[t].labels.size()) + " core labels");
      for (std::size_t i = 0; i < outcomes[t].labels.size(); ++i) next[core[i]] = outcomes[t].labels[i];
      results[t] = outcomes[t].result;
      region_sizes[t] = outcomes[t].region_size;
    }
    Tiled_solve_step step;
    step.name = "tiles";
    step.regions = T;
    for (std::size_t t = 0; t < T; ++t) {
      add_result(results[t]);
      step.nodes += region_sizes[t];
      rep.largest_tile = std::max(rep.largest_tile, plan.tile_core_size(t));
      rep.largest_region = std::max(rep.largest_region, region_sizes[t]);
    }
    finish_step(step, next, t0);
    if (options.sweep_done) options.sweep_done(1, num_steps_hint, energy);
  }

  // Regions re-solved batch by batch with everything else fixed at the current
  // labels; the regions of a batch share no node and no edge, so they run in
  // parallel and the result is that of solving them one after the other.
  const auto run_batches = [&](const std::vector<Seam_strip>& regions,
                               const std::vector<std::vector<std::size_t>>& batches, const std::string& name) {
    std::vector<int> next;
    for (std::size_t b = 0; b < batches.size(); ++b) {
      const auto t0 = Clock::now();
      const std::vector<std::size_t>& batch = batches[b];
      next = labels;
      std::vector<std::size_t> sizes(batch.size());
      for (std::size_t k = 0; k < batch.size(); ++k) sizes[k] = regions[batch[k]].nodes.size();
      const std::vector<Region_outcome> outcomes = solve_regions_on_processes(sizes, [&](std::size_t k) {
        const Seam_strip& region = regions[batch[k]];
        Region_solve solved = solve_with(problem, incidence, region.nodes, labels, solver, inner, stage, scratch.local());
        Region_outcome o;
        o.labels = std::move(solved.labels);
        o.result = solved.result;
        o.region_size = region.nodes.size();
        return o;
      });
      std::vector<Alpha_expansion_result> results(batch.size());
      for (std::size_t k = 0; k < batch.size(); ++k) {
        const Seam_strip& region = regions[batch[k]];
        if (outcomes[k].labels.size() != region.nodes.size())
          throw std::logic_error("tiled_solve: a region of " + std::to_string(region.nodes.size()) +
                                 " nodes came back with " + std::to_string(outcomes[k].labels.size()) + " labels");
        for (std::size_t i = 0; i < region.nodes.size(); ++i) next[region.nodes[i]] = outcomes[k].labels[i];
        results[k] = outcomes[k].result;
      }
      Tiled_solve_step step;
      step.name = name + " " + std::to_string(b + 1);
      step.regions = batch.size();
      for (std::size_t k = 0; k < batch.size(); ++k) {
        add_result(results[k]);
        step.nodes += regions[batch[k]].nodes.size();
      }
      finish_step(step, next, t0);
    }
  };

  // Step 2: the seam strips, batch by batch; the strips of a batch in parallel.
  const std::vector<Seam_strip> strips = strips_of(problem.num_nodes(), problem.edges(), incidence, plan, tiling.seam_width);
  const std::vector<std::vector<std::size_t>> strip_batches = batches_of(problem.num_nodes(), problem.edges(), strips);
  rep.seam_strips = strips.size();
  rep.seam_batches = strip_batches.size();
  run_batches(strips, strip_batches, "seams");
  // Step 3: the tiles' cores again, now against their neighbours' current
  // labels instead of the start (which pinned every halo's outside, e.g. the
  // faces no view sees, to the unaries' argmin), in batches of cores that do
  // not touch; then the seams once more.
  if (plan.num_tiles() > 1) {
    std::vector<Seam_strip> cores(plan.num_tiles());
    for (std::size_t t = 0; t < cores.size(); ++t) {
      cores[t].a = cores[t].b = std::uint32_t(t);
      cores[t].nodes.assign(plan.tile_nodes.begin() + std::ptrdiff_t(plan.tile_offsets[t]),
                            plan.tile_nodes.begin() + std::ptrdiff_t(plan.tile_offsets[t + 1]));
    }
    run_batches(cores, batches_of(problem.num_nodes(), problem.edges(), cores), "cores");
    run_batches(strips, strip_batches, "seams again");
  }
  if (options.sweep_done) options.sweep_done(num_steps_hint, num_steps_hint, energy);
  total.energy = energy;
  total.seconds = seconds_since(t_start);
  return total;
}

} // namespace sml
