// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/priors/local_normal_prior.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_local_normal_prior_test {

namespace {

using sml::Histogram_normalization;
using sml::Local_prior_options;
using Eigen::Vector3d;

struct Faces
{
  std::vector<Vector3d> normals, centroids;
  std::vector<int> labels;

  std::size_t add(const Vector3d& n, const Vector3d& c, int label)
  {
    normals.push_back(n);
    centroids.push_back(c);
    labels.push_back(label);
    return normals.size() - 1;
  }
  void add_many(int count, const Vector3d& n, const Vector3d& c, int label)
  {
    for (int i = 0; i < count; ++i) add(n, c + Vector3d(1e-3 * i, 0, 0), label);
  }
};

float cost(const std::vector<float>& costs, std::size_t face, int label, int num_classes)
{
  return costs[face * std::size_t(num_classes) + std::size_t(label)];
}

Local_prior_options one_cell_options(Histogram_normalization norm = Histogram_normalization::per_class)
{
  Local_prior_options o;
  o.cell_size = 1000.0; // every test face in one cell
  o.normalization = norm;
  return o;
}

// Random faces in a box, labels in [-1, L), about 1% undefined normals.
Faces random_faces(std::size_t n, int num_classes, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::uniform_int_distribution<int> label(-1, num_classes - 1);
  Faces faces;
  faces.normals.resize(n);
  faces.centroids.resize(n);
  faces.labels.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    Vector3d v(gauss(rng), gauss(rng), gauss(rng));
    faces.normals[f] = uni(rng) < 0.01 ? Vector3d::Zero() : Vector3d(v.normalized());
    faces.centroids[f] = Vector3d(40.0 * uni(rng), 25.0 * uni(rng), 10.0 * uni(rng));
    faces.labels[f] = label(rng);
  }
  return faces;
}

// n weights in [0.01, 2), like face areas.
std::vector<double> random_weights(std::size_t n, unsigned seed)
{
  std::vector<double> weights(n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.01, 2.0);
  for (double& w : weights) w = uni(rng);
  return weights;
}

TEST(SphericalAngles, RangesAndBranchCut)
{
  EXPECT_DOUBLE_EQ(sml::azimuth(Vector3d(1, 0, 0)), 0.0);
  EXPECT_DOUBLE_EQ(sml::azimuth(Vector3d(0, 2, 0)), M_PI / 2);
  EXPECT_DOUBLE_EQ(sml::azimuth(Vector3d(-1, 0, 0)), -M_PI); // pi is outside [-pi, pi)
  EXPECT_DOUBLE_EQ(sml::azimuth(Vector3d(-1, -1e-300, 0)), -M_PI);
  EXPECT_DOUBLE_EQ(sml::inclination(Vector3d(0, 0, 3)), 0.0);
  EXPECT_DOUBLE_EQ(sml::inclination(Vector3d(0, 0, -1)), M_PI);
  EXPECT_DOUBLE_EQ(sml::inclination(Vector3d(0, 5, 0)), M_PI / 2);
  EXPECT_NEAR(sml::inclination(Vector3d(1, 0, 1)), M_PI / 4, 1e-15);
  EXPECT_FALSE(sml::has_normal_direction(Vector3d::Zero()));
  EXPECT_FALSE(sml::has_normal_direction(Vector3d(std::nan(""), 0, 1)));
  EXPECT_TRUE(sml::has_normal_direction(Vector3d(0, 0, 1e-30)));
}

// The bins agree with floor((az + pi) / (2 pi) * A) and floor(inc / pi * I).
TEST(LocalNormalPrior, BinsFollowTheSphericalAngles)
{
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  for (int A : {1, 2, 3, 7, 16, 360}) {
    for (int I : {1, 3, 8, 90}) {
      sml::Local_normal_histograms h;
      h.azimuth_bins = A;
      h.inclination_bins = I;
      for (int i = 0; i < 2000; ++i) {
        const Vector3d n = 3.0 * Vector3d(g(rng), g(rng), g(rng));
        const double a = (sml::azimuth(n) + M_PI) / (2 * M_PI) * A, b = sml::inclination(n) / M_PI * I;
        if (std::abs(a - std::round(a)) < 1e-9 || std::abs(b - std::round(b)) < 1e-9) continue; // on a boundary
        ASSERT_EQ(h.azimuth_bin(n), std::min(A - 1, int(a))) << A << " " << n.transpose();
        ASSERT_EQ(h.inclination_bin(n), std::min(I - 1, int(b))) << I << " " << n.transpose();
      }
      EXPECT_EQ(h.inclination_bin(Vector3d::UnitZ()), 0);
      EXPECT_EQ(h.inclination_bin(-Vector3d::UnitZ()), I - 1);
      EXPECT_EQ(h.azimuth_bin(Vector3d::UnitZ()), std::min(A - 1, A / 2)); // azimuth 0
      EXPECT_EQ(h.azimuth_bin(Vector3d(1, -1e-12, 0)), A / 2 - (A % 2 == 0 ? 1 : 0));
    }
  }
}

TEST(LocalNormalPrior, OrientationSelectsTheClass)
{
  Faces faces;
  faces.add_many(10, Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add_many(10, Vector3d::UnitX(), Vector3d(0, 1, 0), 1);
  const std::size_t up = faces.add(Vector3d::UnitZ(), Vector3d(0.5, 0.5, 0), -1);
  const std::size_t right = faces.add(Vector3d::UnitX(), Vector3d(0.5, 0.5, 0), -1);
  for (Histogram_normalization norm : {Histogram_normalization::per_class, Histogram_normalization::per_cell}) {
    const std::vector<float> c =
      sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, one_cell_options(norm));
    ASSERT_EQ(c.size(), faces.normals.size() * 2);
    EXPECT_LT(cost(c, up, 0, 2), cost(c, up, 1, 2));
    EXPECT_LT(cost(c, right, 1, 2), cost(c, right, 0, 2));
    // Both bins of the class hold all of its faces; the other class never saw the bin.
    const float cap = float(-std::log(1e-3));
    const float own = norm == Histogram_normalization::per_class ? 0.0f : float(std::log(2.0));
    EXPECT_FLOAT_EQ(cost(c, up, 0, 2), own);
    EXPECT_FLOAT_EQ(cost(c, up, 1, 2), cap);
    EXPECT_FLOAT_EQ(cost(c, right, 1, 2), own);
    EXPECT_FLOAT_EQ(cost(c, right, 0, 2), cap);
  }
}

TEST(LocalNormalPrior, PerCellCarriesTheLocalClassFrequency)
{
  Faces faces;
  faces.add_many(90, Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add_many(5, Vector3d::UnitX(), Vector3d(0, 1, 0), 1);
  faces.add_many(5, -Vector3d::UnitY(), Vector3d(0, 1, 0), 1);
  const std::size_t up = faces.add(Vector3d::UnitZ(), Vector3d(0.5, 0.5, 0), -1);
  const std::size_t right = faces.add(Vector3d::UnitX(), Vector3d(0.5, 0.5, 0), -1);
  const auto per_class = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2,
                                                 one_cell_options(Histogram_normalization::per_class));
  const auto per_cell = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2,
                                                one_cell_options(Histogram_normalization::per_cell));
  // Class 1: azimuth split in two bins (1/2 each), inclination all pi/2.
  EXPECT_FLOAT_EQ(cost(per_class, right, 1, 2), float(std::log(2.0)));
  EXPECT_FLOAT_EQ(cost(per_class, up, 0, 2), 0.0f);
  // per_cell multiplies by p(l | cell): 0.1 for the minority class, 0.9 for the majority.
  EXPECT_FLOAT_EQ(cost(per_cell, right, 1, 2), float(std::log(2.0) - std::log(0.1)));
  EXPECT_FLOAT_EQ(cost(per_cell, up, 0, 2), float(-std::log(0.9)));
  EXPECT_GT(cost(per_cell, right, 1, 2) - cost(per_class, right, 1, 2),
            cost(per_cell, up, 0, 2) - cost(per_class, up, 0, 2));
}

TEST(LocalNormalPrior, AbsentClassCostsMinusLogEpsilon)
{
  Faces faces;
  faces.add_many(10, Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add_many(10, Vector3d::UnitY(), Vector3d(0, 0, 1), 1);
  for (double eps : {1e-3, 1e-2}) {
    Local_prior_options o = one_cell_options();
    o.epsilon = eps;
    const auto c = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 3, o);
    for (std::size_t f = 0; f < faces.normals.size(); ++f) EXPECT_FLOAT_EQ(cost(c, f, 2, 3), float(-std::log(eps)));
  }
}

TEST(LocalNormalPrior, CellsDoNotInfluenceEachOther)
{
  // Cell A (near the origin): class 0 up, class 1 along +x. Cell B (10 m away): the reverse.
  Faces faces;
  faces.add_many(10, Vector3d::UnitZ(), Vector3d(0.1, 0.1, 0.1), 0);
  faces.add_many(10, Vector3d::UnitX(), Vector3d(0.2, 0.1, 0.1), 1);
  const std::size_t a_up = faces.add(Vector3d::UnitZ(), Vector3d(0.5, 0.5, 0.5), -1);
  faces.add_many(10, Vector3d::UnitX(), Vector3d(10.1, 0.1, 0.1), 0);
  faces.add_many(10, Vector3d::UnitZ(), Vector3d(10.2, 0.1, 0.1), 1);
  const std::size_t b_up = faces.add(Vector3d::UnitZ(), Vector3d(10.5, 0.5, 0.5), -1);
  Local_prior_options o;
  o.cell_size = 2.0;
  sml::Local_prior_stats stats;
  const auto c = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o, &stats);
  EXPECT_EQ(stats.non_empty_cells, 2u);
  EXPECT_LT(cost(c, a_up, 0, 2), cost(c, a_up, 1, 2));
  EXPECT_LT(cost(c, b_up, 1, 2), cost(c, b_up, 0, 2));

  // Relabelling everything in cell B leaves the costs of cell A unchanged, bit for bit.
  Faces changed = faces;
  for (std::size_t f = a_up + 1; f < changed.labels.size(); ++f) changed.labels[f] = changed.labels[f] < 0 ? -1 : 0;
  const auto c2 = sml::local_normal_prior(changed.normals, changed.centroids, changed.labels, 2, o);
  EXPECT_EQ(0, std::memcmp(c.data(), c2.data(), (a_up + 1) * 2 * sizeof(float)));
  EXPECT_NE(0, std::memcmp(c.data(), c2.data(), c.size() * sizeof(float)));
}

TEST(LocalNormalPrior, CellFractionEqualsAbsoluteCellSize)
{
  const Faces faces = random_faces(20000, 4, 7);
  Local_prior_options by_fraction;
  by_fraction.cell_fraction = 0.2;
  sml::Local_prior_stats s1, s2;
  const auto c1 = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 4, by_fraction, &s1);
  Eigen::Vector3d lo = faces.centroids[0], hi = faces.centroids[0];
  for (const Vector3d& p : faces.centroids) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  Local_prior_options absolute;
  absolute.cell_size = 0.2 * (hi - lo).maxCoeff();
  const auto c2 = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 4, absolute, &s2);
  EXPECT_EQ(s1.cell_size, s2.cell_size);
  EXPECT_EQ(s1.grid_dims, s2.grid_dims);
  // A box of nearly 40 x 25 x 10 and cells of nearly 8: x is on a cell boundary.
  EXPECT_TRUE(s1.grid_dims[0] == 5 || s1.grid_dims[0] == 6);
  EXPECT_EQ(s1.grid_dims[1], 4);
  EXPECT_EQ(s1.grid_dims[2], 2);
  ASSERT_EQ(c1.size(), c2.size());
  EXPECT_EQ(0, std::memcmp(c1.data(), c2.data(), c1.size() * sizeof(float)));
}

TEST(LocalNormalPrior, UndefinedNormalsAreExcludedAndCostNothing)
{
  Faces faces;
  faces.add_many(10, Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add_many(4, Vector3d::UnitX(), Vector3d(0, 1, 0), 1);
  const auto without = sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 2,
                                                          one_cell_options());
  const std::size_t zero = faces.add(Vector3d::Zero(), Vector3d(0, 0, 0), 1);
  const std::size_t nan = faces.add(Vector3d(std::nan(""), 0, 0), Vector3d(0, 0, 0), 0);
  sml::Local_prior_stats stats;
  const auto with = sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 2,
                                                       one_cell_options(), {}, &stats);
  EXPECT_EQ(without.counts, with.counts);
  EXPECT_EQ(stats.counted_faces, 14u);
  const auto c = sml::local_normal_costs(with, one_cell_options());
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(cost(c, zero, l, 2), 0.0f);
    EXPECT_EQ(cost(c, nan, l, 2), 0.0f);
  }
}

TEST(LocalNormalPrior, AreaWeightsWeighTheCounts)
{
  Faces faces;
  faces.add(Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add(Vector3d::UnitX(), Vector3d(1, 0, 0), 0); // same azimuth bin as +z, other inclination bin
  const std::size_t query = faces.add(Vector3d::UnitZ(), Vector3d(0.5, 0, 0), -1);
  const auto unweighted = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 1, one_cell_options());
  const auto weighted = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 1, one_cell_options(),
                                                nullptr, {3.0, 1.0, 1.0});
  EXPECT_FLOAT_EQ(cost(unweighted, query, 0, 1), float(std::log(2.0)));
  EXPECT_FLOAT_EQ(cost(weighted, query, 0, 1), float(-std::log(0.75)));
}

// The counts against a plain sequential re-count, for a coarse lattice (dense
// cell table, thread-private counts) and a fine one (sorted keys, atomic counts).
TEST(LocalNormalPrior, HistogramsMatchASequentialRecount)
{
  const Faces faces = random_faces(30000, 3, 11);
  for (double d : {6.0, 0.1}) {
    Local_prior_options o;
    o.cell_size = d;
    o.azimuth_bins = 12;
    o.inclination_bins = 6;
    const auto h = sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 3, o);
    Eigen::Vector3d lo = faces.centroids[0];
    for (const Vector3d& p : faces.centroids) lo = lo.cwiseMin(p);
    std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, std::vector<std::uint64_t>> expected;
    for (std::size_t f = 0; f < faces.normals.size(); ++f) {
      const Vector3d q = (faces.centroids[f] - lo) / d;
      auto& block = expected[{std::int64_t(q.z()), std::int64_t(q.y()), std::int64_t(q.x())}];
      block.resize(3 * 18, 0);
      if (faces.labels[f] < 0 || !sml::has_normal_direction(faces.normals[f])) continue;
      const double az = sml::azimuth(faces.normals[f]), inc = sml::inclination(faces.normals[f]);
      const int ab = std::min(11, int((az + M_PI) / (2 * M_PI) * 12));
      const int ib = std::min(5, int(inc / M_PI * 6));
      block[faces.labels[f] * 18 + ab] += 1;
      block[faces.labels[f] * 18 + 12 + ib] += 1;
    }
    ASSERT_EQ(h.num_cells(), expected.size()) << "cell size " << d;
    std::size_t c = 0;
    for (const auto& [ijk, block] : expected) { // map order = increasing key (z, y, x)
      const auto [iz, iy, ix] = ijk;
      EXPECT_EQ(h.cell_keys[c], std::uint64_t((iz * h.grid_dims[1] + iy) * h.grid_dims[0] + ix));
      for (int i = 0; i < 3 * 18; ++i) ASSERT_EQ(h.counts[c * 54 + i], block[i]) << "cell " << c << " bin " << i;
      ++c;
    }
  }
}

TEST(LocalNormalPrior, SameBytesWhateverTheThreadCount)
{
  const Faces faces = random_faces(200000, 4, 3);
  const std::vector<double> areas = random_weights(faces.normals.size(), 5);
  for (double d : {0.0, 1.0}) { // default fraction (private counts), and 1 m cells (atomic counts)
    Local_prior_options o;
    o.cell_size = d;
    o.normalization = Histogram_normalization::per_cell;
    std::vector<float> reference;
    sml::Local_normal_histograms reference_h;
    for (int threads : {1, 2, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      const auto h = sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 4, o, areas);
      const auto c = sml::local_normal_costs(h, o);
      if (reference.empty()) {
        reference = c;
        reference_h = h;
        continue;
      }
      EXPECT_EQ(h.counts, reference_h.counts);
      EXPECT_EQ(h.cell_keys, reference_h.cell_keys);
      ASSERT_EQ(c.size(), reference.size());
      EXPECT_EQ(0, std::memcmp(c.data(), reference.data(), c.size() * sizeof(float))) << "cell size " << d;
    }
  }
}

// Several processes (doc/scale_out.md): each counts a range of the faces,
// the counts are summed over the processes; the same histograms as one
// process's, counted faces included. The "processes" are run one after the
// other: each first counts its part alone (a sum that leaves its counts),
// then the sum is the element-wise sum of the parts.
TEST(LocalNormalPrior, FaceRangesSummedOverProcessesGiveTheSameHistograms)
{
  const Faces faces = random_faces(100000, 4, 11);
  const std::vector<double> areas = random_weights(faces.normals.size(), 7);
  const std::size_t F = faces.normals.size();
  for (double d : {0.0, 1.0}) {  // private counts, atomic counts
    Local_prior_options o;
    o.cell_size = d;
    sml::Local_prior_stats alone_stats;
    const auto alone =
      sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 4, o, areas, &alone_stats);
    // Ranges of three processes, one of them empty, and a last one past F.
    const std::vector<std::size_t> bounds{0, 12345, 12345, 70001, F + 5};
    std::vector<std::vector<std::uint64_t>> parts;
    for (std::size_t p = 0; p + 1 < bounds.size(); ++p) {
      Local_prior_options part = o;
      part.counting.faces_begin = bounds[p];
      part.counting.faces_end = bounds[p + 1];
      part.counting.sum_over_processes = [&](std::vector<std::uint64_t>& values) { parts.push_back(values); };
      sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 4, part, areas);
    }
    ASSERT_EQ(parts.size(), 4u);
    EXPECT_EQ(parts[1].back(), 0u);  // the empty range counted nothing
    for (std::size_t p = 0; p < parts.size(); ++p) {
      Local_prior_options part = o;
      part.counting.faces_begin = bounds[p];
      part.counting.faces_end = bounds[p + 1];
      part.counting.sum_over_processes = [&](std::vector<std::uint64_t>& values) {
        ASSERT_EQ(values, parts[p]);
        for (std::size_t i = 0; i < values.size(); ++i) {
          values[i] = 0;
          for (const auto& q : parts) values[i] += q[i];
        }
      };
      sml::Local_prior_stats stats;
      const auto summed =
        sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 4, part, areas, &stats);
      EXPECT_EQ(summed.counts, alone.counts) << "cell size " << d << ", process " << p;
      EXPECT_EQ(summed.cell_keys, alone.cell_keys);
      EXPECT_EQ(stats.counted_faces, alone_stats.counted_faces);
      EXPECT_NE(parts[p], parts[0 == p ? 2 : 0]);  // the parts differ: the sum did the work
    }
    // A sum that changes the number of values is refused.
    Local_prior_options broken = o;
    broken.counting.sum_over_processes = [](std::vector<std::uint64_t>& values) { values.pop_back(); };
    EXPECT_THROW(sml::build_local_normal_histograms(faces.normals, faces.centroids, faces.labels, 4, broken, areas),
                 std::logic_error);
  }
}

TEST(LocalNormalPrior, SparseStorageForFineLattices)
{
  Faces faces;
  faces.add(Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add(Vector3d::UnitZ(), Vector3d(1000, 1000, 1000), 0);
  faces.add(Vector3d::UnitX(), Vector3d(500, 0, 1000), 1);
  Local_prior_options o;
  o.cell_size = 1e-3; // 1e6 cells along each axis: 1e18 in the lattice
  sml::Local_prior_stats stats;
  const auto c = sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o, &stats);
  EXPECT_EQ(stats.grid_dims[0], 1000001);
  EXPECT_EQ(stats.non_empty_cells, 3u);
  EXPECT_LT(stats.histogram_bytes, 4096u);
  EXPECT_FLOAT_EQ(cost(c, 0, 0, 2), 0.0f);
  EXPECT_FLOAT_EQ(cost(c, 0, 1, 2), float(-std::log(1e-3)));
  o.cell_size = 1e-15;
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o), std::invalid_argument);
}

TEST(LocalNormalPrior, RejectsBadInput)
{
  Faces faces;
  faces.add(Vector3d::UnitZ(), Vector3d(0, 0, 0), 0);
  faces.add(Vector3d::UnitZ(), Vector3d(1, 0, 0), 2);
  const Local_prior_options o;
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o), std::invalid_argument);
  faces.labels[1] = 1;
  EXPECT_NO_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o));
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 0, o), std::invalid_argument);
  EXPECT_THROW(sml::local_normal_prior(faces.normals, {Vector3d::Zero()}, faces.labels, 2, o), std::invalid_argument);
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o, nullptr, {1.0}),
               std::invalid_argument);
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o, nullptr, {1.0, -1.0}),
               std::invalid_argument);
  Local_prior_options bad = o;
  bad.azimuth_bins = 0;
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, bad), std::invalid_argument);
  bad = o;
  bad.epsilon = 0.0;
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, bad), std::invalid_argument);
  faces.centroids[1].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sml::local_normal_prior(faces.normals, faces.centroids, faces.labels, 2, o), std::invalid_argument);
  EXPECT_TRUE(sml::local_normal_prior({}, {}, {}, 2, o).empty());
}

} // namespace

} // namespace sml_local_normal_prior_test
