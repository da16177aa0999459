// SPDX-License-Identifier: GPL-3.0-or-later
// Colour-palette segmentation PNGs: decoding, unknown colours, shared colours,
// and the same data term as the equivalent label PNG.
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_palette_png_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;

namespace {

// Writes `labels` as an RGB PNG with the class colours; 255 gets `unknown`.
void write_palette_png(const std::filesystem::path& path, int w, int h, const std::vector<std::uint8_t>& labels,
                       const Class_palette& palette, cv::Vec3b unknown_bgr)
{
  cv::Mat image(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = labels[std::size_t(y) * w + x];
      image.at<cv::Vec3b>(y, x) = l == 255 ? unknown_bgr : cv::Vec3b(palette[l][2], palette[l][1], palette[l][0]);
    }
  ASSERT_TRUE(cv::imwrite(path.string(), image));
}

} // namespace

TEST(Palette_png, ColoursBecomeClassesAndUnknownColoursUnknown)
{
  Scratch_dir dir;
  const Class_palette palette = {{{128, 64, 128}}, {{70, 70, 70}}, {{255, 0, 0}}};
  const int w = 7, h = 3;
  std::vector<std::uint8_t> labels(w * h);
  for (int i = 0; i < w * h; ++i) labels[i] = i % 5 == 4 ? 255 : std::uint8_t(i % 3);
  write_palette_png(dir / "seg.png", w, h, labels, palette, cv::Vec3b(1, 2, 3));
  int rw = 0, rh = 0;
  EXPECT_EQ(read_palette_png(dir / "seg.png", palette, &rw, &rh), labels);
  EXPECT_EQ(rw, w);
  EXPECT_EQ(rh, h);

  Likelihood_image image = read_likelihood_image(dir / "seg.png", 3, palette);
  EXPECT_EQ(image.storage(), Likelihood_image::Storage::hard_labels);
  image.hard_confidence = 0.7f;
  EXPECT_EQ(image.argmax(4, 0), -1); // pixel 4: unknown colour
  EXPECT_EQ(image.argmax(2, 0), 2);
  EXPECT_FLOAT_EQ(image.score(2, 0, 2), 0.7f);
  EXPECT_FLOAT_EQ(image.score(2, 0, 0), 0.15f);

  // Without a palette a colour PNG is an error, as before.
  expect_input_error([&] { read_likelihood_image(dir / "seg.png", 3); }, {"seg.png", "single-channel"});
  // Two classes of one colour cannot be told apart.
  const Class_palette twins = {{{1, 1, 1}}, {{9, 9, 9}}, {{1, 1, 1}}};
  expect_input_error([&] { read_likelihood_image(dir / "seg.png", 3, twins); }, {"classes 0 and 2", "same colour"});
  // A single-channel label PNG still reads as labels when a palette is given.
  write_label_png(dir / "labels.png", w, h, labels);
  EXPECT_EQ(read_likelihood_image(dir / "labels.png", 3, palette).bytes(), labels);
}

TEST(Palette_png, SceneWithAPalettePngLabelsLikeTheLabelPng)
{
  Scratch_dir dir;
  sml_test::copy_tiny_scene(dir.path());
  Labeling_options options;
  options.data.hard_confidence = 0.8f;
  const Scene labels_scene = read_scene(dir.path());
  const Scene_labeling expected = label_scene(labels_scene, options);

  const auto png = dir / "likelihoods/sub/view1.png";
  int w = 0, h = 0;
  const std::vector<std::uint8_t> labels = read_label_png(png, 0, 0, &w, &h);
  Class_palette palette;
  for (const Class_info& c : labels_scene.classes) palette.push_back(c.rgb);
  write_palette_png(png, w, h, labels, palette, cv::Vec3b(0, 0, 0));
  const Scene palette_scene = read_scene(dir.path());
  const Scene_labeling got = label_scene(palette_scene, options);
  EXPECT_EQ(got.posteriors, expected.posteriors);
  EXPECT_EQ(got.labels, expected.labels);

  // --hard-confidence changes the evidence of the palette PNG.
  options.data.hard_confidence = 0.55f;
  EXPECT_NE(label_scene(palette_scene, options).posteriors, got.posteriors);
}

} // namespace sml_palette_png_test
