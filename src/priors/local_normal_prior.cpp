// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/local_normal_prior.h>

#include <sml/error.h>

#include "priors/input_checks.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace sml {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The bins of a normal without atan2 and acos, which took three quarters of
// the histogram time (perf, 1M faces). The azimuth bin is guessed from a
// polynomial arctangent (error < 0.0015 rad, Rajan et al. 2006) and settled by
// the signs of cross products with the two boundary directions of the bin; the
// inclination bin is found by comparing n_z / |n| with the cosines of the bin
// boundaries. The bins are those of `floor((az + pi) / (2 pi) * A)` and
// `floor(inc / pi * I)` except for a direction exactly on a boundary, which
// the comparisons settle in their own (deterministic) way.
class Normal_binner
{
public:
  Normal_binner(int azimuth_bins, int inclination_bins)
    : m_azimuth_bins(azimuth_bins), m_inclination_bins(inclination_bins)
  {
    for (int k = 0; k <= azimuth_bins; ++k) {
      const double theta = -M_PI + 2.0 * M_PI * k / azimuth_bins;
      m_boundary_cos.push_back(std::cos(theta));
      m_boundary_sin.push_back(std::sin(theta));
    }
    for (int k = 1; k < inclination_bins; ++k) m_inclination_cos.push_back(std::cos(M_PI * k / inclination_bins));
  }

  int azimuth_bin(const Eigen::Vector3d& n) const
  {
    const int A = m_azimuth_bins;
    if (A < 3) { // the cross-product test needs bins narrower than pi
      const int b = static_cast<int>((azimuth(n) + M_PI) * (A / (2.0 * M_PI)));
      return std::min(std::max(b, 0), A - 1);
    }
    const double x = n.x(), y = n.y();
    if (x == 0.0 && y == 0.0) return A / 2; // azimuth 0, as atan2(0, 0)
    int k = std::min(std::max(static_cast<int>((fast_atan2(y, x) + M_PI) * (A / (2.0 * M_PI))), 0), A - 1);
    while (k > 0 && cross(k, x, y) < 0.0) --k;
    while (k < A - 1 && cross(k + 1, x, y) >= 0.0) ++k;
    return k;
  }

  int inclination_bin(const Eigen::Vector3d& n) const
  {
    const double r = std::sqrt(n.squaredNorm());
    // inc >= k pi / I  <=>  n_z <= cos(k pi / I) |n|; true for a prefix of the decreasing cosines
    return static_cast<int>(std::partition_point(m_inclination_cos.begin(), m_inclination_cos.end(),
                                                 [&](double c) { return n.z() <= c * r; }) -
                            m_inclination_cos.begin());
  }

  std::uint32_t packed_bins(const Eigen::Vector3d& n) const
  {
    if (!has_normal_direction(n)) return Local_normal_histograms::no_normal;
    return std::uint32_t(azimuth_bin(n)) | (std::uint32_t(inclination_bin(n)) << 16);
  }

private:
  static double fast_atan2(double y, double x)
  {
    const double ax = std::abs(x), ay = std::abs(y);
    const double t = std::min(ax, ay) / std::max(ax, ay);
    double a = t * (M_PI / 4.0) - t * (t - 1.0) * (0.2447 + 0.0663 * t);
    if (ay > ax) a = M_PI / 2.0 - a;
    if (x < 0.0) a = M_PI - a;
    return y < 0.0 ? -a : a;
  }
  // > 0 when (x, y) is counterclockwise from boundary k
  double cross(int k, double x, double y) const { return m_boundary_cos[k] * y - m_boundary_sin[k] * x; }

  int m_azimuth_bins, m_inclination_bins;
  std::vector<double> m_boundary_cos, m_boundary_sin; // directions at -pi + 2 pi k / A, k = 0..A
  std::vector<double> m_inclination_cos;              // cos(k pi / I), k = 1..I-1
};

void check_part_weights(const Local_prior_options& o);

void check_options(const Local_prior_options& o)
{
  const char* who = "local_normal_prior";
  if (!std::isfinite(o.cell_size) || o.cell_size < 0.0)
    throw Option_error("cell_size", std::string("expected a finite length >= 0 (") + who + ")");
  if (o.cell_size == 0.0 && !(std::isfinite(o.cell_fraction) && o.cell_fraction > 0.0))
    throw Option_error("cell_fraction", std::string("expected a finite fraction > 0 when cell_size is 0 (") + who + ")");
  // Bins are packed in 16 bits each (Local_normal_histograms::face_bins).
  if (o.azimuth_bins < 1 || o.azimuth_bins > 65535 || o.inclination_bins < 1 || o.inclination_bins > 65535)
    throw std::invalid_argument(std::string(who) + ": bin counts must be in [1, 65535]");
  internal::check_epsilon(who, o.epsilon);
  check_part_weights(o);
}

void check_part_weights(const Local_prior_options& o)
{
  const std::pair<const char*, double> weights[] = {{"frequency_weight", o.frequency_weight},
                                                    {"orientation_weight", o.orientation_weight}};
  for (const auto& [name, value] : weights)
    if (!(std::isfinite(value) && value >= 0.0)) {
      char text[96];
      std::snprintf(text, sizeof text, "expected a finite weight >= 0, found %g", value);
      throw Option_error(name, text);
    }
}

struct Centroid_box
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  std::size_t first_bad = std::numeric_limits<std::size_t>::max(); // first non-finite centroid
};

// Points and directions in the lattice's frame (Local_prior_options::frame):
// the identity without one.
class Frame_map
{
public:
  Frame_map(const std::optional<Scene_frame>& frame, int azimuth_bins) : m_active(frame.has_value())
  {
    if (!m_active) return;
    m_points.row(0) = frame->e1.transpose();
    m_points.row(1) = frame->e2.transpose();
    m_points.row(2) = frame->up.transpose();
    // e1 at the centre of an azimuth bin: bin A/2 is [0, 2 pi / A) for an even
    // A, so directions are turned by pi / A about up; for an odd A, azimuth 0
    // is a bin centre already.
    const double delta = azimuth_bins % 2 == 0 ? M_PI / azimuth_bins : 0.0;
    const double c = std::cos(delta), s = std::sin(delta);
    m_directions.row(0) = (c * frame->e1 - s * frame->e2).transpose();
    m_directions.row(1) = (s * frame->e1 + c * frame->e2).transpose();
    m_directions.row(2) = frame->up.transpose();
  }

  bool active() const { return m_active; }
  Eigen::Vector3d point(const Eigen::Vector3d& p) const { return m_active ? Eigen::Vector3d(m_points * p) : p; }
  Eigen::Vector3d direction(const Eigen::Vector3d& n) const
  {
    if (!m_active) return n;
    Eigen::Vector3d v = m_directions * n;
    // Components at the rounding level of the rotation are zero, so that a
    // facet exactly flat or exactly vertical keeps its bin in every frame.
    const double tiny = 1e-9 * v.cwiseAbs().maxCoeff();
    for (int k = 0; k < 3; ++k)
      if (std::abs(v[k]) < tiny) v[k] = 0.0;
    return v;
  }

private:
  bool m_active;
  Eigen::Matrix3d m_points = Eigen::Matrix3d::Identity(), m_directions = Eigen::Matrix3d::Identity();
};

// The per-axis median of the centroids in the frame (the upper median of an
// even count): deterministic, and moved by k far faces by at most k ranks.
Eigen::Vector3d median_centroid(const std::vector<Eigen::Vector3d>& centroids, const Frame_map& map)
{
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  if (centroids.empty()) return m;
  std::vector<double> values(centroids.size());
  for (int a = 0; a < 3; ++a) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, centroids.size(), 1 << 14),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t f = r.begin(); f != r.end(); ++f) values[f] = map.point(centroids[f])[a];
                      });
    const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    m[a] = *mid;
  }
  return m;
}

Centroid_box centroid_box(const std::vector<Eigen::Vector3d>& centroids, const Frame_map& map)
{
  return tbb::parallel_reduce(
    tbb::blocked_range<std::size_t>(0, centroids.size(), 1 << 14), Centroid_box(),
    [&](const tbb::blocked_range<std::size_t>& r, Centroid_box box) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const Eigen::Vector3d c = map.point(centroids[f]);
        if (!c.allFinite()) { box.first_bad = std::min(box.first_bad, f); continue; }
        box.lo = box.lo.cwiseMin(c);
        box.hi = box.hi.cwiseMax(c);
      }
      return box;
    },
    [](Centroid_box a, const Centroid_box& b) {
      a.lo = a.lo.cwiseMin(b.lo);
      a.hi = a.hi.cwiseMax(b.hi);
      a.first_bad = std::min(a.first_bad, b.first_bad);
      return a;
    });
}

// Weights as fixed-point integers so that the histogram sums are exact, hence
// independent of the order of summation and of the thread count. 2^31 units
// for the largest weight leave room for 2^33 faces in a 64-bit counter.
std::vector<std::uint64_t> fixed_point_weights(const std::vector<double>& weights)
{
  if (weights.empty()) return {};
  const double w_max = *std::max_element(weights.begin(), weights.end());
  std::vector<std::uint64_t> q(weights.size(), 0);
  if (w_max <= 0.0) return q;
  const double scale = 2147483648.0 / w_max;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, weights.size(), 1 << 14),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t f = r.begin(); f != r.end(); ++f)
                        q[f] = static_cast<std::uint64_t>(std::llround(weights[f] * scale));
                    });
  return q;
}

} // namespace

int Local_normal_histograms::azimuth_bin(const Eigen::Vector3d& n) const
{
  return Normal_binner(azimuth_bins, inclination_bins).azimuth_bin(n);
}

int Local_normal_histograms::inclination_bin(const Eigen::Vector3d& n) const
{
  return Normal_binner(azimuth_bins, inclination_bins).inclination_bin(n);
}

std::uint64_t Local_normal_histograms::class_total(std::size_t cell, int label) const
{
  const std::uint64_t* b = block(cell, label);
  std::uint64_t total = 0;
  for (int i = 0; i < azimuth_bins; ++i) total += b[i];
  return total;
}

namespace {

// The lattice, every face's cell and bins; the counts are left empty.
Local_normal_histograms lattice_and_bins(const std::vector<Eigen::Vector3d>& normals,
                                         const std::vector<Eigen::Vector3d>& centroids, int num_classes,
                                         const Local_prior_options& options)
{
  const char* who = "local_normal_prior";
  const std::size_t F = normals.size();
  Local_normal_histograms h;
  h.num_classes = num_classes;
  h.azimuth_bins = options.azimuth_bins;
  h.inclination_bins = options.inclination_bins;
  const int A = h.azimuth_bins;
  const int I = h.inclination_bins;

  // The lattice: cubes of edge d from the minimum corner of the centroids' box
  // (in the frame, centred on the box: see Local_prior_options::frame).
  const Frame_map map(options.frame, A);
  const Centroid_box box = centroid_box(centroids, map);
  if (box.first_bad != std::numeric_limits<std::size_t>::max())
    throw std::invalid_argument(std::string(who) + ": centroid of face " + std::to_string(box.first_bad) +
                                " is not finite");
  if (F > 0) {
    const Eigen::Vector3d extent = box.hi - box.lo;
    double d = options.cell_size > 0.0 ? options.cell_size : options.cell_fraction * extent.maxCoeff();
    if (!(d > 0.0)) d = 1.0; // all centroids at one point: a single cell of any size
    h.origin = box.lo;
    h.cell_size = d;
    // In the scene frame, a cell is centred on the per-axis median of the
    // centroids (frame coordinates): the lattice then rotates with the scene,
    // is the same for the four reference directions the modulo-90-degree
    // folding leaves (a cubic lattice is mapped onto itself by a quarter turn
    // about a cell's vertical axis), and, unlike the box's centre, does not
    // move when a few far faces widen the box (issue 16's far components).
    const Eigen::Vector3d centre = map.active() ? median_centroid(centroids, map) : Eigen::Vector3d::Zero();
    double num_grid_cells = 1.0;
    for (int a = 0; a < 3; ++a) {
      double n = std::floor(extent[a] / d) + 1.0;
      if (map.active()) {
        // Cell j covers [centre + (j - 1/2) d, centre + (j + 1/2) d).
        const double j_lo = std::floor((box.lo[a] - centre[a]) / d + 0.5);
        const double j_hi = std::floor((box.hi[a] - centre[a]) / d + 0.5);
        n = j_hi - j_lo + 1.0;
        h.origin[a] = centre[a] + (j_lo - 0.5) * d;
      }
      num_grid_cells *= n;
      h.grid_dims[a] = static_cast<std::int64_t>(std::min(n, 4.0e18));
    }
    if (num_grid_cells > 4.0e18) {
      // The smallest edge that keeps the lattice within the bound, for the message.
      const double smallest = extent.maxCoeff() / std::cbrt(4.0e18) * 1.01;
      char text[200];
      std::snprintf(text, sizeof text,
                    "%.6g is too small for the scene (extent %.6g x %.6g x %.6g: more than 4e18 lattice cells); "
                    "expected at least about %.3g",
                    options.cell_size > 0.0 ? d : options.cell_fraction,
                    extent.x(), extent.y(), extent.z(), options.cell_size > 0.0 ? smallest : smallest / extent.maxCoeff());
      throw Option_error(options.cell_size > 0.0 ? "cell_size" : "cell_fraction", text);
    }
  }
  const std::int64_t nx = h.grid_dims[0], ny = h.grid_dims[1], nz = h.grid_dims[2];
  const std::uint64_t num_grid_cells = F > 0 ? std::uint64_t(nx) * std::uint64_t(ny) * std::uint64_t(nz) : 0;

  // Per face: the lattice key of its centroid and the bins of its normal.
  // Not value-initialised: zeroing 8 bytes per face serially, before the
  // parallel loop that writes every entry anyway, was a tenth of the
  // two-thread histogram time at 1M faces (measured).
  std::unique_ptr<std::uint64_t[]> keys(new std::uint64_t[F]);
  h.face_bins.resize(F);
  const double inv_d = F > 0 ? 1.0 / h.cell_size : 0.0;
  const Normal_binner binner(A, I);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 13), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const Eigen::Vector3d q = (map.point(centroids[f]) - h.origin) * inv_d;
      const std::int64_t ix = std::min<std::int64_t>(std::max<std::int64_t>(std::int64_t(q.x()), 0), nx - 1);
      const std::int64_t iy = std::min<std::int64_t>(std::max<std::int64_t>(std::int64_t(q.y()), 0), ny - 1);
      const std::int64_t iz = std::min<std::int64_t>(std::max<std::int64_t>(std::int64_t(q.z()), 0), nz - 1);
      keys[f] = (std::uint64_t(iz) * std::uint64_t(ny) + std::uint64_t(iy)) * std::uint64_t(nx) + std::uint64_t(ix);
      h.face_bins[f] = binner.packed_bins(map.direction(normals[f]));
    }
  });

  // Only the non-empty cells get an index (in increasing key order, so the
  // numbering does not depend on the threads). A small lattice is compacted
  // through a dense table of all its cells, a large and sparse one by sorting
  // the keys: the table would cost more than the sort beyond a few entries per face.
  h.face_cell.resize(F);
  if (num_grid_cells <= 4 * std::uint64_t(F) + (1u << 16)) {
    std::vector<std::atomic<std::uint32_t>> table(num_grid_cells); // value-initialised: zeros
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) table[keys[f]].store(1, std::memory_order_relaxed);
    });
    for (std::uint64_t k = 0; k < num_grid_cells; ++k) {
      if (table[k].load(std::memory_order_relaxed) == 0) continue;
      table[k].store(std::uint32_t(h.cell_keys.size()), std::memory_order_relaxed);
      h.cell_keys.push_back(k);
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f)
        h.face_cell[f] = table[keys[f]].load(std::memory_order_relaxed);
    });
  } else {
    h.cell_keys.assign(keys.get(), keys.get() + F);
    tbb::parallel_sort(h.cell_keys.begin(), h.cell_keys.end());
    h.cell_keys.erase(std::unique(h.cell_keys.begin(), h.cell_keys.end()), h.cell_keys.end());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 12), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f)
        h.face_cell[f] = std::uint32_t(std::lower_bound(h.cell_keys.begin(), h.cell_keys.end(), keys[f]) -
                                       h.cell_keys.begin());
    });
  }
  return h;
}

void check_sizes(const char* who, std::size_t centroids, std::size_t F)
{
  if (centroids != F)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(centroids) + " centroids for " +
                                std::to_string(F) + " normals");
  if (F > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument(std::string(who) + ": more than 2^32 - 1 faces");
}

void fill_stats(const Local_normal_histograms& h, std::size_t counted_faces, Clock::time_point t0,
                Local_prior_stats* stats)
{
  if (!stats) return;
  stats->histogram_seconds = seconds_since(t0);
  stats->cell_size = h.cell_size;
  stats->grid_dims = h.grid_dims;
  stats->non_empty_cells = h.num_cells();
  stats->counted_faces = counted_faces;
  stats->histogram_bytes = h.counts.size() * sizeof(std::uint64_t) + h.cell_keys.size() * sizeof(std::uint64_t) +
                           (h.face_cell.size() + h.face_bins.size()) * sizeof(std::uint32_t);
}

} // namespace

Local_normal_histograms build_local_normal_histograms(const std::vector<Eigen::Vector3d>& normals,
                                                      const std::vector<Eigen::Vector3d>& centroids,
                                                      const std::vector<int>& labels, int num_classes,
                                                      const Local_prior_options& options,
                                                      const std::vector<double>& face_weights,
                                                      Local_prior_stats* stats)
{
  const Clock::time_point t0 = Clock::now();
  const char* who = "local_normal_prior";
  const std::size_t F = normals.size();
  check_sizes(who, centroids.size(), F);
  internal::check_labels(who, labels, F, num_classes);
  internal::check_face_weights(who, face_weights, F);
  check_options(options);
  Local_normal_histograms h = lattice_and_bins(normals, centroids, num_classes, options);
  const int A = h.azimuth_bins;
  const std::size_t L = std::size_t(num_classes);
  const std::size_t B = std::size_t(h.bins_per_class());

  // The counts. Integer sums are exact, so any split of the faces among the
  // threads gives the same bytes. Few counters: one private copy per thread,
  // summed at the end (no sharing in the hot loop). Many counters (small
  // cells): private copies would multiply the memory, while collisions are
  // rare, so relaxed atomic increments on one shared array.
  const std::size_t num_counters = h.num_cells() * L * B;
  h.counts.reserve(num_counters + 1);  // + 1: room for the face count summed with them (below)
  const std::vector<std::uint64_t> q = fixed_point_weights(face_weights);
  // This process's faces (all of them unless options.counting says otherwise).
  const std::size_t first = std::min(options.counting.faces_begin, F);
  const std::size_t last = std::max(first, std::min(options.counting.faces_end, F));
  const auto for_each_counted_face = [&](auto&& add) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(first, last, 1 << 13),
                      [&](const tbb::blocked_range<std::size_t>& r) { add(r); });
  };
  const std::size_t threads = std::size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  if (num_counters * threads <= std::max<std::size_t>(2 * F, 1u << 16)) {
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>> local(
      [&] { return std::vector<std::uint64_t>(num_counters, 0); });
    for_each_counted_face([&](const tbb::blocked_range<std::size_t>& r) {
      std::vector<std::uint64_t>& c = local.local();
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const std::uint32_t bins = h.face_bins[f];
        if (labels[f] < 0 || bins == Local_normal_histograms::no_normal) continue;
        const std::uint64_t w = q.empty() ? 1 : q[f];
        std::uint64_t* b = c.data() + (std::size_t(h.face_cell[f]) * L + std::size_t(labels[f])) * B;
        b[bins & 0xFFFFu] += w;
        b[A + (bins >> 16)] += w;
      }
    });
    h.counts.assign(num_counters, 0);
    for (const std::vector<std::uint64_t>& c : local)
      for (std::size_t i = 0; i < num_counters; ++i) h.counts[i] += c[i];
  } else {
    std::vector<std::atomic<std::uint64_t>> shared(num_counters); // value-initialised: zeros
    for_each_counted_face([&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const std::uint32_t bins = h.face_bins[f];
        if (labels[f] < 0 || bins == Local_normal_histograms::no_normal) continue;
        const std::uint64_t w = q.empty() ? 1 : q[f];
        std::atomic<std::uint64_t>* b = shared.data() + (std::size_t(h.face_cell[f]) * L + std::size_t(labels[f])) * B;
        b[bins & 0xFFFFu].fetch_add(w, std::memory_order_relaxed);
        b[A + (bins >> 16)].fetch_add(w, std::memory_order_relaxed);
      }
    });
    h.counts.resize(num_counters);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_counters, 1 << 14),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          h.counts[i] = shared[i].load(std::memory_order_relaxed);
                      });
  }

  std::size_t counted = 0;
  if (stats || options.counting.sum_over_processes)
    counted = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(first, last, 1 << 14), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
        for (std::size_t f = r.begin(); f != r.end(); ++f)
          n += labels[f] >= 0 && h.face_bins[f] != Local_normal_histograms::no_normal ? 1 : 0;
        return n;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
  if (options.counting.sum_over_processes) {
    // One collective for the counts and the number of faces counted.
    h.counts.push_back(counted);
    options.counting.sum_over_processes(h.counts);
    if (h.counts.size() != num_counters + 1)
      throw std::logic_error("local_normal_prior: the sum over processes changed the number of counts");
    counted = std::size_t(h.counts.back());
    h.counts.pop_back();
  }
  if (stats) fill_stats(h, counted, t0, stats);
  return h;
}

std::vector<float> local_normal_costs(const Local_normal_histograms& h, const Local_prior_options& options)
{
  internal::check_epsilon("local_normal_costs", options.epsilon);
  const std::size_t F = h.face_cell.size();
  const std::size_t L = std::size_t(h.num_classes);
  const std::size_t A = std::size_t(h.azimuth_bins);
  if (h.face_bins.size() != F || h.counts.size() != h.num_cells() * L * std::size_t(h.bins_per_class()))
    throw std::invalid_argument("local_normal_costs: inconsistent histograms");
  const bool per_cell = options.normalization == Histogram_normalization::per_cell;
  check_part_weights(options);
  // The weights of the two parts (1 and 1: the paper's joint p(n, l | cell);
  // multiplying by 1.0 is exact, so the defaults give the same bits).
  const double wf = options.frequency_weight, wo = options.orientation_weight;
  const float cap = static_cast<float>(-std::log(options.epsilon));

  // -log of every histogram value, the denominators folded in, so that a
  // face costs two look-ups and an addition per class instead of a log:
  //   per_class: -log p = -log(c_az / n_kl) - log(c_inc / n_kl)
  //   per_cell:  -log p = -log(c_az / n_kl) - log(c_inc / n_kl) - log(n_kl / n_k)
  // Empty bins and absent classes are +inf, clamped to -log(eps) below; only
  // non-empty bins need a log, at most two per counted face.
  const std::size_t B = std::size_t(h.bins_per_class());
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> table(h.counts.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, h.num_cells(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      double cell_total = 0.0;
      for (std::size_t l = 0; l < L; ++l) cell_total += double(h.class_total(c, int(l)));
      for (std::size_t l = 0; l < L; ++l) {
        const std::uint64_t* counts = h.block(c, int(l));
        float* out = table.data() + (c * L + l) * B;
        const double n = double(h.class_total(c, int(l)));
        const double log_n = n > 0.0 ? std::log(n) : 0.0;
        const double class_term = per_cell && n > 0.0 ? wf * (std::log(cell_total) - log_n) : 0.0;
        for (std::size_t i = 0; i < B; ++i)
          // An empty bin of a present class: the floor, unless the orientation
          // part is off (weight 0), when only the frequency part is left.
          out[i] = counts[i] == 0 ? (wo > 0.0 || n == 0.0 ? inf : static_cast<float>(i < A ? class_term : 0.0))
                                  : static_cast<float>(wo * (log_n - std::log(double(counts[i]))) + (i < A ? class_term : 0.0));
      }
    }
  });

  std::vector<float> costs(F * L);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 12), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      float* out = costs.data() + f * L;
      const std::uint32_t bins = h.face_bins[f];
      if (bins == Local_normal_histograms::no_normal) {
        std::fill(out, out + L, 0.0f);
        continue;
      }
      const float* t = table.data() + std::size_t(h.face_cell[f]) * L * B;
      const std::size_t az = bins & 0xFFFFu, inc = A + (bins >> 16);
      for (std::size_t l = 0; l < L; ++l, t += B) out[l] = std::min(cap, t[az] + t[inc]);
    }
  });
  return costs;
}

std::vector<float> local_normal_prior(const std::vector<Eigen::Vector3d>& normals,
                                      const std::vector<Eigen::Vector3d>& centroids,
                                      const std::vector<int>& labels, int num_classes,
                                      const Local_prior_options& options, Local_prior_stats* stats,
                                      const std::vector<double>& face_weights)
{
  const Local_normal_histograms h =
    build_local_normal_histograms(normals, centroids, labels, num_classes, options, face_weights, stats);
  const Clock::time_point t0 = Clock::now();
  std::vector<float> costs = local_normal_costs(h, options);
  if (stats) stats->cost_seconds = seconds_since(t0);
  return costs;
}

} // namespace sml
