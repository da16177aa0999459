// SPDX-License-Identifier: GPL-3.0-or-later
// accumulate_class_evidence: per-face sums of the likelihoods over the
// visible pixels (occlusion, exact sums, lower-resolution likelihoods, bad
// sizes, hard-label PNGs) and their independence of the thread count.
#include "data_term/layered_quads.h"
#include "io/io_test_util.h"

#include <sml/data_term.h>
#include <sml/error.h>
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_accumulate_class_evidence_test {

namespace {

using namespace sml_test;
constexpr int C = quads_num_classes;

class Layered_quads : public ::testing::Test
{
protected:
  sml::Class_evidence accumulate(const std::filesystem::path& likelihoods,
                                 const sml::Data_term_options& options = sml::Data_term_options())
  {
    const sml::Visibility_context context(m_mesh);
    return sml::accumulate_class_evidence({layered_quads_view(likelihoods)}, C, context, options);
  }

  Scratch_dir m_dir;
  sml::Mesh m_mesh = layered_quads_mesh();
};

TEST_F(Layered_quads, visible_faces_get_exactly_their_pixels_and_occluded_faces_nothing)
{
  const auto path = m_dir / "view0.npy";
  const std::vector<float> image = quads_likelihood_image();
  sml::write_npy_float32(path, quads_image_size, quads_image_size, C, image.data());
  const sml::Class_evidence ev = accumulate(path);

  ASSERT_EQ(ev.num_faces(), 7u);
  ASSERT_EQ(ev.num_classes, C);
  std::vector<double> expected(7 * C, 0.0);
  std::vector<float> area(7, 0.f);
  for (int v = 0; v < quads_image_size; ++v)
    for (int u = 0; u < quads_image_size; ++u) {
      const int f = quads_face_at(u, v, 1.0);
      if (f < 0) continue;
      area[f] += 1.f;
      for (int c = 0; c < C; ++c) expected[f * C + c] += quads_likelihood(u, v, c);
    }
  for (int f = 0; f < 7; ++f) {
    EXPECT_EQ(ev.seen_area[f], area[f]) << "face " << f;
    for (int c = 0; c < C; ++c) EXPECT_EQ(ev.mass[f * C + c], expected[f * C + c]) << "face " << f << " class " << c;
  }
  for (int f : {0, 1, 4, 5}) EXPECT_EQ(ev.seen_area[f], 16.f) << "face " << f;
  for (int f : {2, 3, 6}) {
    EXPECT_FALSE(ev.seen(f)) << "face " << f;
    for (int c = 0; c < C; ++c) EXPECT_EQ(ev.mass[f * C + c], 0.0) << "face " << f;
  }
  EXPECT_EQ(ev.num_unseen(), 3u);
  ASSERT_EQ(ev.views.size(), 1u);
  EXPECT_TRUE(ev.views[0].used);
  EXPECT_EQ(ev.views[0].width, quads_image_size);
  EXPECT_EQ(ev.views[0].covered_pixels, 64u);
  EXPECT_EQ(ev.views[0].visible_faces, 4u);
}

TEST_F(Layered_quads, half_resolution_likelihoods_use_scaled_intrinsics)
{
  const std::vector<float> full = quads_likelihood_image();
  const auto full_path = m_dir / "full.npy", half_path = m_dir / "half.npy";
  sml::write_npy_float32(full_path, quads_image_size, quads_image_size, C, full.data());
  // Box filter 2x2: exact for these dyadic values.
  const int H = quads_image_size / 2;
  std::vector<float> half(H * H * C, 0.f);
  for (int v = 0; v < quads_image_size; ++v)
    for (int u = 0; u < quads_image_size; ++u)
      for (int c = 0; c < C; ++c)
        half[((v / 2) * H + u / 2) * C + c] += 0.25f * full[(v * quads_image_size + u) * C + c];
  sml::write_npy_float32(half_path, H, H, C, half.data());

  const sml::Class_evidence a = accumulate(full_path), b = accumulate(half_path);
  EXPECT_EQ(b.views[0].width, H);
  EXPECT_EQ(b.views[0].height, H);
  EXPECT_EQ(b.views[0].covered_pixels, 16u);
  for (int f = 0; f < 7; ++f) {
    EXPECT_EQ(b.seen_area[f], a.seen_area[f] / 4) << "face " << f;
    double expected[C] = {0, 0, 0};
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < H; ++u)
        if (quads_face_at(u, v, 0.5) == f)
          for (int c = 0; c < C; ++c) expected[c] += half[(v * H + u) * C + c];
    for (int c = 0; c < C; ++c) EXPECT_EQ(b.mass[f * C + c], expected[c]) << "face " << f << " class " << c;
  }
  // Over each quad the low-resolution pixels cover the same area: a quarter of the mass.
  for (int first : {0, 4})
    for (int c = 0; c < C; ++c)
      EXPECT_EQ(b.mass[first * C + c] + b.mass[(first + 1) * C + c],
                (a.mass[first * C + c] + a.mass[(first + 1) * C + c]) / 4)
        << "quad of face " << first << " class " << c;
  EXPECT_EQ(sml::argmax_labels(a, layered_quads_adjacency()), sml::argmax_labels(b, layered_quads_adjacency()));
}

TEST_F(Layered_quads, a_likelihood_of_non_uniform_scale_is_an_input_error_naming_the_file)
{
  const auto path = m_dir / "squashed_view.npy";
  const std::vector<float> data(quads_image_size * (quads_image_size / 2) * C, 0.25f);
  sml::write_npy_float32(path, quads_image_size / 2, quads_image_size, C, data.data());
  expect_input_error([&] { accumulate(path); }, {"squashed_view.npy", "uniform"});
}

TEST_F(Layered_quads, hard_label_png_gives_hard_confidence_and_unknown_pixels_nothing)
{
  std::vector<std::uint8_t> labels(quads_image_size * quads_image_size);
  for (int v = 0; v < quads_image_size; ++v)
    for (int u = 0; u < quads_image_size; ++u) {
      const int f = quads_face_at(u, v, 1.0);
      labels[v * quads_image_size + u] = f == 1 ? 255 : (f == 0 && v == 4) ? 2 : std::uint8_t(favoured_class(u));
    }
  const auto path = m_dir / "view0.png";
  sml::write_label_png(path, quads_image_size, quads_image_size, labels);
  sml::Data_term_options options;
  options.hard_confidence = 0.75f;  // the others get 0.125 each: exact sums
  const sml::Class_evidence ev = accumulate(path, options);

  for (int f = 0; f < 7; ++f) {
    double expected[C] = {0, 0, 0};
    for (int v = 0; v < quads_image_size; ++v)
      for (int u = 0; u < quads_image_size; ++u) {
        const int l = labels[v * quads_image_size + u];
        if (quads_face_at(u, v, 1.0) != f || l == 255) continue;
        for (int c = 0; c < C; ++c) expected[c] += c == l ? 0.75 : 0.125;
      }
    for (int c = 0; c < C; ++c) EXPECT_EQ(ev.mass[f * C + c], expected[c]) << "face " << f << " class " << c;
  }
  // Face 1 is seen, but only through unknown pixels: no evidence, uniform
  // posterior, and argmax takes its label from its neighbour face 0.
  EXPECT_TRUE(ev.seen(1));
  EXPECT_EQ(ev.mass[1 * C + 0] + ev.mass[1 * C + 1] + ev.mass[1 * C + 2], 0.0);
  const std::vector<float> p = sml::class_posteriors(ev);
  for (int c = 0; c < C; ++c) EXPECT_FLOAT_EQ(p[1 * C + c], 1.f / C);
  EXPECT_EQ(ev.mass[0 * C + 2], 4 * 0.75 + 12 * 0.125);  // the class-2 row of face 0
  const std::vector<int> argmax = sml::argmax_labels(ev, layered_quads_adjacency());
  EXPECT_EQ(argmax[0], 0);
  EXPECT_EQ(argmax[1], argmax[0]);

  // Full confidence: the other classes get nothing, their cost is the floor.
  options.hard_confidence = 1.f;
  const sml::Class_evidence hard = accumulate(path, options);
  const float epsilon = 1e-3f;
  const std::vector<float> cost = sml::data_costs(hard, epsilon);
  EXPECT_FLOAT_EQ(cost[4 * C + 2], -std::log(epsilon));
  EXPECT_FLOAT_EQ(cost[5 * C + 2], -std::log(epsilon));
}

TEST(Accumulate_class_evidence, same_bytes_with_one_and_two_threads)
{
  Scratch_dir dir;
  sml::synth::Synth_options o;
  o.preset = sml::synth::Preset::fountain;
  o.faces = 20000;
  o.views = 6;
  o.width = 200;
  o.height = 150;
  o.dtype = sml::synth::Likelihood_dtype::float16;
  sml::synth::synthesize_scene(o, dir.path());
  const sml::Scene scene = sml::read_scene(dir.path());
  const sml::Visibility_context context(scene.mesh);

  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return sml::accumulate_class_evidence(scene, context);
  };
  const sml::Class_evidence one = run(1), two = run(2);
  ASSERT_EQ(one.mass.size(), two.mass.size());
  ASSERT_EQ(one.seen_area.size(), two.seen_area.size());
  EXPECT_EQ(std::memcmp(one.mass.data(), two.mass.data(), one.mass.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(one.seen_area.data(), two.seen_area.data(), one.seen_area.size() * sizeof(float)), 0);
  // Not a trivial agreement: most faces the views see have evidence.
  EXPECT_GT(one.num_faces() - one.num_unseen(), one.num_faces() / 10);
  ASSERT_EQ(one.views.size(), 6u);
  for (const sml::View_coverage& v : one.views) EXPECT_GT(v.covered_pixels, 0u) << v.name;
}

} // namespace

} // namespace sml_accumulate_class_evidence_test
