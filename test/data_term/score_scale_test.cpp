// SPDX-License-Identifier: GPL-3.0-or-later
// The data term over the whole float32 range (issue 16, item 4): scores near
// 1e37-1e38 used to overflow the per-view float sums to infinity (147-816
// labels changed). Multiplying every score by a power of two between 2^-100
// (7.9e-31) and 2^126 (8.5e37) must leave the posteriors, costs and labels bit
// for bit the same; any other factor between 1e-30 and 1e38 changes the stored
// scores by float32 rounding only, and the results by no more. Scores come
// from memory and from .npy files.
#include "io/io_test_util.h"

#include <sml/data_term.h>
#include <sml/io/likelihood_io.h>
#include <sml/likelihood_source.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_score_scale_test {

namespace {

struct Views_with_scores
{
  sml::synth::Synthetic_scene scene;
  std::unique_ptr<sml::Visibility_context> context;
  /// float32 scores per view, (H, W, C), each at least 2^-20 (so that every
  /// factor down to 2^-100 leaves them normal floats) and at most 1.
  std::vector<std::vector<float>> scores;
  std::vector<int> width, height;
};

const Views_with_scores& street()
{
  static const Views_with_scores s = [] {
    Views_with_scores s;
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.faces = 6000;
    o.views = 3;
    o.width = 160;
    o.height = 120;
    o.dtype = sml::synth::Likelihood_dtype::float32;
    s.scene = sml::synth::make_synthetic_scene(o);
    s.context = std::make_unique<sml::Visibility_context>(s.scene.mesh);
    for (std::size_t v = 0; v < s.scene.views.size(); ++v) {
      const sml::synth::Synthetic_view view = sml::synth::synthesize_view(s.scene, *s.context, v, o);
      const sml::Likelihood_image& image = view.likelihood;
      const int C = image.num_classes();
      std::vector<float> values(std::size_t(image.width()) * image.height() * C);
      for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
          for (int c = 0; c < C; ++c)
            values[(std::size_t(y) * image.width() + x) * C + c] =
              std::min(1.0f, std::max(std::ldexp(1.0f, -20), image.score(x, y, c)));
      s.scores.push_back(std::move(values));
      s.width.push_back(image.width());
      s.height.push_back(image.height());
    }
    return s;
  }();
  return s;
}

struct Result
{
  std::vector<float> posteriors, costs;
  std::vector<int> labels;
};

/// The data term of `views` (indices into the scene's) with every score of
/// view v multiplied by factor[v] (in float, as a file would hold it).
Result run(const std::vector<std::size_t>& views, const std::vector<double>& factor)
{
  const Views_with_scores& s = street();
  std::vector<sml::View> chosen;
  std::vector<sml::Likelihood_image> images;
  const int C = int(s.scene.classes.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::size_t v = views[i];
    chosen.push_back(s.scene.views[v]);
    std::vector<float> scaled = s.scores[v];
    for (float& x : scaled) {
      x = float(double(x) * factor[i]);
      EXPECT_TRUE(std::isfinite(x) && x > 0.0f) << "factor " << factor[i];
    }
    images.push_back(sml::Likelihood_image::from_float32(s.width[v], s.height[v], C, std::move(scaled)));
  }
  sml::Data_term_options options;
  options.likelihoods = std::make_shared<sml::Memory_likelihood_source>(std::move(images));
  const sml::Class_evidence ev = sml::accumulate_class_evidence(chosen, C, *s.context, options);
  Result r;
  r.posteriors = sml::class_posteriors(ev);
  r.costs = sml::data_costs(ev);
  r.labels = sml::argmax_labels(ev, {});
  return r;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b)
{
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::size_t differing(const std::vector<int>& a, const std::vector<int>& b)
{
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

const std::vector<std::size_t> all_views = {0, 1, 2};

TEST(Score_scale, every_view_scaled_by_a_power_of_two_gives_the_same_bits)
{
  const Result base = run(all_views, {1, 1, 1});
  ASSERT_FALSE(base.labels.empty());
  for (const int k : {-100, -90, -64, -40, -20, -7, -1, 1, 3, 20, 40, 64, 90, 110, 120, 125, 126}) {
    const double s = std::ldexp(1.0, k);
    const Result r = run(all_views, {s, s, s});
    EXPECT_TRUE(same_bits(base.posteriors, r.posteriors)) << "2^" << k;
    EXPECT_TRUE(same_bits(base.costs, r.costs)) << "2^" << k;
    EXPECT_EQ(differing(base.labels, r.labels), 0u) << "2^" << k;
  }
}

TEST(Score_scale, one_view_scaled_alone_gives_the_same_bits)
{
  // Alone, a view's scale cancels in the per-facet normalisation. (Beside
  // other views it does not, nor should it: the scores need not sum to one,
  // and a view whose scores are s times larger weighs s times more.)
  for (const std::size_t v : all_views) {
    const Result base = run({v}, {1});
    for (const int k : {-100, -50, -3, 5, 60, 126}) {
      const Result r = run({v}, {std::ldexp(1.0, k)});
      EXPECT_TRUE(same_bits(base.posteriors, r.posteriors)) << "view " << v << ", 2^" << k;
      EXPECT_EQ(differing(base.labels, r.labels), 0u) << "view " << v << ", 2^" << k;
    }
  }
}

TEST(Score_scale, views_scaled_by_different_powers_of_two_in_the_same_ratio_give_the_same_bits)
{
  // Only the ratio between the views' scales matters: (1, 2, 4) and
  // (2^100, 2^101, 2^102) weigh the views alike.
  const Result a = run(all_views, {1, 2, 4});
  for (const int k : {-100, -30, 30, 100, 124}) {
    const Result b = run(all_views, {std::ldexp(1.0, k), std::ldexp(1.0, k + 1), std::ldexp(1.0, k + 2)});
    EXPECT_TRUE(same_bits(a.posteriors, b.posteriors)) << "2^" << k;
    EXPECT_EQ(differing(a.labels, b.labels), 0u) << "2^" << k;
  }
}

TEST(Score_scale, any_factor_from_1e_30_to_1e38_changes_results_by_float_rounding_only)
{
  const Result base = run(all_views, {1, 1, 1});
  for (const double s : {1e-30, 3.3e-27, 1e-20, 7.77e-13, 1e-5, 0.3, 3.0, 1e5, 1e20, 4.4e30, 1e37, 3e37, 1e38, 3.3e38}) {
    const Result r = run(all_views, {s, s, s});
    ASSERT_EQ(r.posteriors.size(), base.posteriors.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < r.posteriors.size(); ++i) {
      ASSERT_TRUE(std::isfinite(r.posteriors[i])) << "factor " << s << ", entry " << i;
      worst = std::max(worst, std::abs(double(r.posteriors[i]) - double(base.posteriors[i])));
    }
    // Scores rounded to float32 (relative 6e-8 each): posteriors move by about as much.
    EXPECT_LT(worst, 1e-6) << "factor " << s;
    EXPECT_EQ(differing(base.labels, r.labels), 0u) << "factor " << s;
  }
}

TEST(Score_scale, npy_files_with_huge_and_tiny_scores)
{
  // The same through the files a scene holds: float32 .npy files of scores
  // times 1e38, 2^126 and 1e-30 read back and label as the unscaled ones.
  const Views_with_scores& s = street();
  const int C = int(s.scene.classes.size());
  sml_test::Scratch_dir dir;
  auto run_files = [&](double factor) {
    std::vector<sml::View> views = s.scene.views;
    for (std::size_t v = 0; v < views.size(); ++v) {
      std::vector<float> scaled = s.scores[v];
      for (float& x : scaled) x = float(double(x) * factor);
      const std::filesystem::path path = dir / ("view_" + std::to_string(v) + ".npy");
      sml::write_npy_float32(path, s.height[v], s.width[v], C, scaled.data());
      views[v].likelihood_path = path;
    }
    const sml::Class_evidence ev = sml::accumulate_class_evidence(views, C, *s.context);
    return sml::argmax_labels(ev, {});
  };
  const std::vector<int> base = run_files(1.0);
  EXPECT_EQ(differing(base, run_files(std::ldexp(1.0, 126))), 0u);
  EXPECT_EQ(differing(base, run_files(1e38)), 0u);
  EXPECT_EQ(differing(base, run_files(1e-30)), 0u);
}

} // namespace

} // namespace sml_score_scale_test
