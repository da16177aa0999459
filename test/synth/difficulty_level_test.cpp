// SPDX-License-Identifier: GPL-3.0-or-later
// The synthesizer's harder yardsticks (issue 13, doc/synthesizer.md "Harder scenes"):
// Synth_options::confusion scales only the clustered, view-shared errors, its default leaves
// every file of a preset bit for bit what it was, and the calibrated levels lower the argmax
// pixel accuracy in order.
#include <sml/synth/synthesize.h>

#include "synth/synth_test_util.h"

#include <gtest/gtest.h>

#include <iostream>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_difficulty_level_test {

namespace fs = std::filesystem;
using namespace sml::synth;

namespace {

fs::path scratch(const std::string& name) { return sml_test::synth_scratch(name); }
using sml_test::folder_contents;

Synth_options small(Preset preset)
{
  Synth_options o;
  o.preset = preset;
  o.faces = 5000;
  o.views = 2;
  o.width = 160;
  o.height = 120;
  return o;
}

// FNV-1a over a string: a fingerprint of a file's bytes.
std::uint64_t fnv1a(const std::string& s)
{
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

} // namespace

TEST(Synth_level, DefaultConfusionIsThePresetBitForBit)
{
  // confusion 1 (the default) and --level base write the same files as options that never
  // mention it; the likelihoods of street seed 1 are the ones of the committed synthesizer,
  // fingerprinted before the option existed (a change of the classifier model fails here).
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard, Preset::failure}) {
    const Synth_options plain = small(p);
    Synth_options one = small(p);
    one.confusion = level_confusion(p, Difficulty_level::base);
    EXPECT_EQ(one.confusion, 1.0);
    const fs::path a = scratch(std::string("plain_") + preset_name(p)), b = scratch(std::string("one_") + preset_name(p));
    synthesize_scene(plain, a);
    synthesize_scene(one, b);
    EXPECT_TRUE(folder_contents(a) == folder_contents(b)) << preset_name(p);
  }
  const auto files = folder_contents(fs::path(SML_BINARY_DIR) / "test_synth_tmp" / "plain_street");
  std::uint64_t h = 0;
  for (const auto& kv : files)
    if (kv.first.rfind("likelihoods/", 0) == 0) h ^= fnv1a(kv.second) + 0x9E3779B97F4A7C15ull * kv.first.size();
  EXPECT_EQ(h, 5212529491751582269ull) << "street seed 1 likelihoods changed: fingerprint " << h;
}

TEST(Synth_level, ConfusionScalesOnlyTheClusteredTerms)
{
  // Confusion 0 removes the 3D field, the class-specific confusions and the blobs but keeps the
  // per-pixel and per-facet noise: better than the preset, still far from perfect (difficulty 0).
  Synth_options o = small(Preset::fountain);
  o.faces = 8000;
  o.views = 3;
  o.width = 320;
  o.height = 240;
  const Synth_summary base = synthesize_scene(o, scratch("c1"));
  o.confusion = 0.0;
  const Synth_summary none = synthesize_scene(o, scratch("c0"));
  o.confusion = 1.0;
  o.difficulty = 0.0;
  const Synth_summary perfect = synthesize_scene(o, scratch("d0"));
  EXPECT_GT(none.argmax_pixel_accuracy, base.argmax_pixel_accuracy + 0.03);
  EXPECT_LT(none.argmax_pixel_accuracy, perfect.argmax_pixel_accuracy - 0.1);
  EXPECT_GT(perfect.argmax_pixel_accuracy, 0.99);
  EXPECT_GT(base.labelled_pixels, std::size_t(3 * 320 * 240 / 4));
  EXPECT_EQ(base.labelled_pixels, none.labelled_pixels); // same geometry and cameras
}

TEST(Synth_level, HarderLevelsLowerThePixelAccuracy)
{
  for (Preset p : {Preset::street, Preset::courtyard, Preset::failure}) {
    Synth_options o = small(p);
    o.faces = 8000;
    o.views = 3;
    o.width = 320;
    o.height = 240;
    double acc[3], face[3];
    const Difficulty_level levels[3] = {Difficulty_level::base, Difficulty_level::hard, Difficulty_level::harder};
    for (int k = 0; k < 3; ++k) {
      o.confusion = level_confusion(p, levels[k]);
      const Synth_summary s = synthesize_scene(o, scratch("level"));
      acc[k] = s.argmax_pixel_accuracy;
      face[k] = s.argmax_face_accuracy;
    }
    std::cout << preset_name(p) << ": pixel accuracy " << acc[0] << " " << acc[1] << " " << acc[2]
              << ", face accuracy " << face[0] << " " << face[1] << " " << face[2] << '\n';
    EXPECT_GT(acc[0], acc[1] + 0.02) << preset_name(p);
    EXPECT_GT(acc[1], acc[2] + 0.03) << preset_name(p);
    EXPECT_GT(face[0], face[1]) << preset_name(p);
    EXPECT_GT(face[1], face[2]) << preset_name(p);
    if (p != Preset::failure) {
      // The calibration's drops (0.055 and 0.15 on seed 1 at 200k faces), loosely: this scene is smaller.
      EXPECT_NEAR(acc[0] - acc[1], 0.055, 0.03) << preset_name(p);
      EXPECT_NEAR(acc[0] - acc[2], 0.15, 0.05) << preset_name(p);
    }
  }
}

TEST(Synth_level, LevelsParseAndBadConfusionsThrow)
{
  Difficulty_level l = Difficulty_level::base;
  for (const char* name : {"base", "hard", "harder"}) {
    ASSERT_TRUE(parse_difficulty_level(name, l)) << name;
    EXPECT_STREQ(difficulty_level_name(l), name);
  }
  EXPECT_FALSE(parse_difficulty_level("Hard", l));
  EXPECT_FALSE(parse_difficulty_level("", l));
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard, Preset::failure}) {
    EXPECT_EQ(level_confusion(p, Difficulty_level::base), 1.0);
    EXPECT_GT(level_confusion(p, Difficulty_level::hard), 1.0) << preset_name(p);
    EXPECT_GT(level_confusion(p, Difficulty_level::harder), level_confusion(p, Difficulty_level::hard));
  }
  Synth_options o = small(Preset::street);
  for (double bad : {-0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.confusion = bad;
    EXPECT_THROW(make_synthetic_scene(o), std::invalid_argument) << bad;
  }
}

} // namespace sml_difficulty_level_test
