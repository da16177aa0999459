// SPDX-License-Identifier: GPL-3.0-or-later
#include "visibility/face_blocks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace sml {
namespace internal {

namespace {

/// The 10 low bits of `v` spread to every third bit.
std::uint64_t spread_bits(std::uint64_t v)
{
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x30000ff;
  v = (v | (v << 8)) & 0x300f00f;
  v = (v | (v << 4)) & 0x30c30c3;
  v = (v | (v << 2)) & 0x9249249;
  return v;
}

} // namespace

Face_blocks make_face_blocks(const Triangle_arrays& tris)
{
  Face_blocks blocks;
  const std::size_t F = tris.num_faces();
  if (F == 0) return blocks;
  const auto centroid = [&](std::size_t f) {
    const auto& t = tris.triangles[f];
    return Eigen::Vector3d((tris.points[t[0]] + tris.points[t[1]] + tris.points[t[2]]) / 3.0);
  };
  // Minimum and maximum are exact, so the extent is the same whatever the split.
  const Eigen::AlignedBox3d extent = tbb::parallel_reduce(
    tbb::blocked_range<std::size_t>(0, F, 1 << 14), Eigen::AlignedBox3d(),
    [&](const tbb::blocked_range<std::size_t>& r, Eigen::AlignedBox3d box) {
      for (std::size_t f = r.begin(); f != r.end(); ++f)
        if (const Eigen::Vector3d c = centroid(f); c.allFinite()) box.extend(c);
      return box;
    },
    [](Eigen::AlignedBox3d a, const Eigen::AlignedBox3d& b) { return a.extend(b); });
  const Eigen::Vector3d lo = extent.isEmpty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(extent.min());
  const Eigen::Vector3d size = extent.isEmpty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(extent.sizes());

  // The cell of each face's centroid in a grid of 2^b cells per axis over
  // the centroids' box (b up to 7: 2^21 cells), as a Morton code; b gives
  // about 64 faces per cell were the faces to fill the grid (a surface fills
  // a small part of it, so its cells hold more); then the faces by cell,
  // each cell's in ascending order (a counting sort: stable, linear, the same
  // whatever the threads). Blocks then lie in one cell or in cells next to
  // each other in Morton order.
  int b = 1;
  while (b < 7 && (std::size_t(1) << (3 * b)) * Face_blocks::block_size / 4 < F) ++b;
  const double cells = double(1 << b);
  Eigen::Vector3d to_grid;
  for (int a = 0; a < 3; ++a) to_grid[a] = size[a] > 0.0 ? cells / size[a] : 0.0;
  // (Arrays without value-initialisation: every entry is written.)
  const std::unique_ptr<std::uint32_t[]> key(new std::uint32_t[F]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, F, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      std::uint64_t code = 0;
      if (const Eigen::Vector3d c = centroid(f); c.allFinite())
        for (int a = 0; a < 3; ++a)
          code |= spread_bits(std::uint64_t(std::clamp((c[a] - lo[a]) * to_grid[a], 0.0, cells - 1.0))) << a;
      key[f] = std::uint32_t(code);
    }
  });
  std::vector<std::uint32_t> start(std::size_t(1) << (3 * b), 0);
  for (std::size_t f = 0; f < F; ++f) ++start[key[f]];
  std::uint32_t sum = 0;
  for (std::uint32_t& n : start) {
    const std::uint32_t count = n;
    n = sum;
    sum += count;
  }
  blocks.faces.resize(F);
  for (std::size_t f = 0; f < F; ++f) blocks.faces[start[key[f]]++] = std::uint32_t(f);

  const std::size_t B = (F + Face_blocks::block_size - 1) / Face_blocks::block_size;
  blocks.offsets.resize(B + 1);
  blocks.boxes.resize(B);
  for (std::size_t k = 0; k <= B; ++k) blocks.offsets[k] = std::uint32_t(std::min(F, k * Face_blocks::block_size));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, B, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      Eigen::AlignedBox3d box;
      for (std::size_t i = blocks.offsets[k]; i != blocks.offsets[k + 1]; ++i)
        for (const std::uint32_t v : tris.triangles[blocks.faces[i]]) box.extend(tris.points[v]);
      blocks.boxes[k] = box;
    }
  });
  return blocks;
}

void faces_of_live_blocks(const Face_blocks& blocks, std::size_t num_faces, const Pose& pose,
                          const View_frustum& frustum, std::vector<std::uint32_t>& live,
                          std::vector<std::uint8_t>& culled)
{
  culled.assign(num_faces, 1);
  // Each face is in one block: the blocks write distinct bytes.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.num_blocks(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t b = r.begin(); b != r.end(); ++b) {
                        if (box_outside_frustum(blocks.boxes[b], pose, frustum)) continue;
                        for (std::uint32_t i = blocks.offsets[b]; i != blocks.offsets[b + 1]; ++i)
                          culled[blocks.faces[i]] = 0;
                      }
                    });

  // The live faces in ascending order: counted, then written, per fixed chunk.
  constexpr std::size_t chunk = std::size_t(1) << 16;
  const std::size_t num_chunks = (num_faces + chunk - 1) / chunk;
  std::vector<std::size_t> start(num_chunks + 1, 0);
  tbb::parallel_for(std::size_t(0), num_chunks, [&](std::size_t k) {
    const std::size_t end = std::min(num_faces, (k + 1) * chunk);
    std::size_t n = 0;
    for (std::size_t f = k * chunk; f < end; ++f) n += culled[f] == 0;
    start[k + 1] = n;
  });
  for (std::size_t k = 0; k < num_chunks; ++k) start[k + 1] += start[k];
  live.resize(start[num_chunks]);
  tbb::parallel_for(std::size_t(0), num_chunks, [&](std::size_t k) {
    const std::size_t end = std::min(num_faces, (k + 1) * chunk);
    std::uint32_t* out = live.data() + start[k];
    for (std::size_t f = k * chunk; f < end; ++f)
      if (culled[f] == 0) *out++ = std::uint32_t(f);
  });
}

double smallest_positive_depth(const Face_blocks& blocks, const Triangle_arrays& tris, const Eigen::RowVector3d& axis,
                               double tz)
{
  const std::size_t B = blocks.num_blocks();
  constexpr double none = std::numeric_limits<double>::infinity();
  // Bounds of the depth over each box: linear, so at corners; widened by
  // 1e-10 of the magnitudes involved, far beyond the rounding of a vertex's
  // depth (a few units of 2^-53 of them), so no vertex is outside them.
  std::vector<double> low(B), high(B);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, B, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const Eigen::AlignedBox3d& box = blocks.boxes[k];
      double lo = tz, hi = tz, scale = std::abs(tz);
      for (int a = 0; a < 3; ++a) {
        const double p = axis[a] * box.min()[a], q = axis[a] * box.max()[a];
        lo += std::min(p, q);
        hi += std::max(p, q);
        scale += std::max(std::abs(p), std::abs(q));
      }
      const double tolerance = 1e-10 * scale;
      const bool finite = std::isfinite(lo) && std::isfinite(hi) && std::isfinite(tolerance);
      low[k] = finite ? lo - tolerance : -none;  // a box that cannot be bounded is always scanned
      high[k] = finite ? hi + tolerance : none;
    }
  });
  const auto scan = [&](std::size_t k, double z) {  // each vertex of each face (the same minimum)
    for (std::uint32_t i = blocks.offsets[k]; i != blocks.offsets[k + 1]; ++i)
      for (const std::uint32_t v : tris.triangles[blocks.faces[i]]) {
        const double d = axis.dot(tris.points[v]) + tz;
        if (d > 0.0 && d < z) z = d;
      }
    return z;
  };
  // First the blocks that reach the camera's plane, and the one whose box is
  // nearest in front; then every block whose box may hold a smaller depth.
  // The minimum is exact, so neither the order nor the threads change it.
  std::size_t nearest = B;
  for (std::size_t k = 0; k < B; ++k)
    if (low[k] > 0.0 && (nearest == B || low[k] < low[nearest])) nearest = k;
  const auto reduce = [&](auto&& wanted, double start) {
    return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, B, 64), start,
      [&](const tbb::blocked_range<std::size_t>& r, double z) {
        for (std::size_t k = r.begin(); k != r.end(); ++k)
          if (wanted(k, z)) z = scan(k, z);
        return z;
      },
      [](double a, double b) { return std::min(a, b); });
  };
  double best = nearest < B ? scan(nearest, none) : none;
  best = std::min(best, reduce([&](std::size_t k, double) { return low[k] <= 0.0 && high[k] > 0.0; }, none));
  const double first = best;
  const auto may_be_nearer = [&](std::size_t k, double z) {
    return low[k] > 0.0 && k != nearest && low[k] < std::min(z, first);
  };
  return std::min(best, reduce(may_be_nearer, best));
}

} // namespace internal
} // namespace sml
