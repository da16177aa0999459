// SPDX-License-Identifier: GPL-3.0-or-later
// The segmentation stage: the shipped ESPNet network run through OpenCV DNN
// on a drawn street picture (shape and normalisation of the scores,
// determinism, the pool of networks), the class map's semantics on
// hand-made logits and on the network, the two JSON formats and the bad
// inputs with their messages.
#include "io/io_test_util.h"
#include "segmentation/test_pictures.h"

#include <sml/error.h>
#include <sml/io/likelihood_io.h>
#include <sml/segmentation.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <thread>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_segmentation_model_test {

namespace {

namespace fs = std::filesystem;
using sml::Likelihood_image;
using sml_test::expect_input_error;
using sml_test::read_text;
using sml_test::write_text;
using Storage = Likelihood_image::Storage;

constexpr int picture_width = 288, picture_height = 192;

/// The model is loaded once for the tests that only run it.
class Espnet : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    picture = new cv::Mat(sml_test::street_picture(picture_width, picture_height));
    sml::Segmentation_options o;
    o.storage = Storage::float32;
    model32 = new sml::Segmentation_model(sml_test::espnet_model(), sml_test::espnet_class_map(),
                                          sml_test::outdoor_classes(), o);
  }
  static void TearDownTestSuite()
  {
    delete model32;
    delete picture;
  }
  static Likelihood_image run(const sml::Segmentation_model& m, int out_width = picture_width,
                              int out_height = picture_height)
  {
    return m.segment(picture->data, picture->cols, picture->rows, picture->step, out_width, out_height);
  }
  static cv::Mat* picture;
  static sml::Segmentation_model* model32;
};
cv::Mat* Espnet::picture = nullptr;
sml::Segmentation_model* Espnet::model32 = nullptr;

/// Per pixel: all zero (no evidence) or summing to one within `tolerance`.
void expect_normalised(const Likelihood_image& im, double tolerance, std::size_t* zero_pixels = nullptr)
{
  std::size_t zeros = 0, bad = 0;
  for (int y = 0; y < im.height(); ++y)
    for (int x = 0; x < im.width(); ++x) {
      double sum = 0, lowest = 1;
      for (int c = 0; c < im.num_classes(); ++c) {
        sum += im.score(x, y, c);
        lowest = std::min(lowest, double(im.score(x, y, c)));
      }
      if (sum == 0) ++zeros;
      else if (std::abs(sum - 1) > tolerance || lowest < 0) {
        if (bad++ < 3) ADD_FAILURE() << "pixel (" << x << ", " << y << ") sums to " << sum;
      }
    }
  EXPECT_EQ(bad, 0u);
  if (zero_pixels) *zero_pixels = zeros;
}

/// Share of the pixels of rows [y0, y1) whose argmax is `c`.
double argmax_share(const Likelihood_image& im, int y0, int y1, int c)
{
  std::size_t n = 0, hits = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < im.width(); ++x, ++n) hits += im.argmax(x, y) == c;
  return double(hits) / double(n);
}

TEST_F(Espnet, scores_have_the_requested_size_and_sum_to_one_where_not_ignored)
{
  const sml::Segmentation_model_description& d = model32->description();
  EXPECT_EQ(d.input_width, 1152);
  EXPECT_EQ(d.input_height, 768);
  EXPECT_EQ(d.output_channels, 20);
  EXPECT_TRUE(d.bgr);
  EXPECT_EQ(model32->num_classes(), 4);
  EXPECT_EQ(model32->class_map().target[10], -1);  // sky: ignored
  EXPECT_EQ(model32->class_map().target[0], 0);    // road: ground

  const Likelihood_image im = run(*model32);
  ASSERT_EQ(im.width(), picture_width);
  ASSERT_EQ(im.height(), picture_height);
  ASSERT_EQ(im.num_classes(), 4);
  ASSERT_EQ(im.storage(), Storage::float32);
  std::size_t zeros = 0;
  expect_normalised(im, 1e-5, &zeros);
  // What the network makes of the drawing is printed, not checked: a drawing
  // is far from Cityscapes' photos (it sees mostly building, some void and no
  // sky). Its void is ignored: some pixels have no evidence.
  const int sky_end = picture_height / 5, facade_end = picture_height * 11 / 20, road_begin = picture_height * 13 / 20;
  std::cout << "[ espnet  ] no evidence: " << zeros << " of " << picture_width * picture_height
            << " pixels; argmax ground/wall/vegetation/other: sky rows";
  for (int c = 0; c < 4; ++c) std::cout << " " << argmax_share(im, 0, sky_end, c);
  std::cout << "; facade";
  for (int c = 0; c < 4; ++c) std::cout << " " << argmax_share(im, sky_end, facade_end, c);
  std::cout << "; road";
  for (int c = 0; c < 4; ++c) std::cout << " " << argmax_share(im, road_begin, picture_height, c);
  std::cout << std::endl;
  EXPECT_GT(zeros, 0u);
}

TEST_F(Espnet, the_same_image_gives_the_same_bytes_from_any_copy_of_the_network_and_any_thread_count)
{
  const Likelihood_image first = run(*model32);
  const std::vector<std::uint8_t> bytes(first.bytes().begin(), first.bytes().end());
  EXPECT_TRUE(run(*model32).bytes() == bytes);  // the same network again
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    EXPECT_TRUE(run(*model32).bytes() == bytes) << "one thread";
  }
  // Two callers at once: a second network is made, and gives the same bytes.
  std::vector<std::uint8_t> a, b;
  std::thread t1([&] {
    const Likelihood_image im = run(*model32);
    a.assign(im.bytes().begin(), im.bytes().end());
  });
  std::thread t2([&] {
    const Likelihood_image im = run(*model32);
    b.assign(im.bytes().begin(), im.bytes().end());
  });
  t1.join();
  t2.join();
  EXPECT_EQ(a, bytes);
  EXPECT_EQ(b, bytes);
  EXPECT_LE(model32->networks_created(), 2);
}

TEST_F(Espnet, float16_scores_are_the_float32_ones_rounded_and_a_scale_gives_a_smaller_image)
{
  sml::Segmentation_options o;  // float16, the default
  o.scale = 0.5;
  const sml::Segmentation_model half(sml_test::espnet_model(), sml_test::espnet_class_map(),
                                     sml_test::outdoor_classes(), o);
  EXPECT_EQ(half.options().storage, Storage::float16);
  const Likelihood_image h = run(half), f = run(*model32);
  ASSERT_EQ(h.storage(), Storage::float16);
  for (int y = 0; y < h.height(); ++y)
    for (int x = 0; x < h.width(); ++x)
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(h.score(x, y, c), sml::internal::half_to_float(sml::internal::float_to_half(f.score(x, y, c))));
  expect_normalised(h, 4e-3);

  // segment_file: the photo's size times the scale.
  sml_test::Scratch_dir dir;
  cv::imwrite((dir / "street.png").string(), *picture);
  const Likelihood_image small = half.segment_file(dir / "street.png");
  EXPECT_EQ(small.width(), picture_width / 2);
  EXPECT_EQ(small.height(), picture_height / 2);
  expect_normalised(small, 4e-3);

  // Written as .npy and read back: the same bytes (the identity sml segment + sml label rely on).
  sml::write_likelihood_npy(dir / "street.npy", small);
  const Likelihood_image back = sml::read_likelihood_image(dir / "street.npy", 4);
  EXPECT_EQ(back.storage(), Storage::float16);
  EXPECT_TRUE(back.bytes() == std::vector<std::uint8_t>(small.bytes().begin(), small.bytes().end()));
}

// --- The class map's semantics ---------------------------------------------

/// A network of three classes a, b, c: a -> ground, b -> wall, c -> ignore.
sml::Segmentation_class_map three_class_map()
{
  sml::Segmentation_class_map m;
  m.target = {0, 1, -1};
  m.num_classes = 2;
  return m;
}

TEST(Network_scores, softmax_summed_per_target_with_the_ignored_mass_dropped_and_thresholded)
{
  // Four pixels (2x2), NCHW logits of a, b, c.
  const float ln2 = std::log(2.f), ln3 = std::log(3.f), ln6 = std::log(6.f);
  // pixel 0: a=1 b=1 c=0 parts (2:1 after exp with c at -inf: ignored 0)
  // pixel 1: exp = 1 : 2 : 3 -> a 1/6, b 2/6, ignored 3/6 = 0.5 (not above 0.5: kept)
  // pixel 2: exp = 1 : 1 : 6 -> ignored 0.75: no evidence at 0.5, kept at 0.8
  // pixel 3: exp = 3 : 1 : 0 -> a 0.75, b 0.25
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> logits = {
    ln2, 0.f, 0.f, ln3,   // a
    0.f, ln2, 0.f, 0.f,   // b
    -inf, ln3, ln6, -inf, // c
  };
  sml::Segmentation_options o;
  o.storage = Storage::float32;
  const Likelihood_image s = sml::scores_from_network_output(logits.data(), 3, 2, 2, true, three_class_map(), 2, 2, o);
  ASSERT_EQ(s.num_classes(), 2);
  EXPECT_NEAR(s.score(0, 0, 0), 2.f / 3, 1e-6);
  EXPECT_NEAR(s.score(0, 0, 1), 1.f / 3, 1e-6);
  EXPECT_NEAR(s.score(1, 0, 0), 1.f / 3, 1e-6);  // renormalised: 1/6 / (1/2)
  EXPECT_NEAR(s.score(1, 0, 1), 2.f / 3, 1e-6);
  EXPECT_EQ(s.score(0, 1, 0), 0.f);               // ignored 0.75 > 0.5: no evidence
  EXPECT_EQ(s.score(0, 1, 1), 0.f);
  EXPECT_EQ(s.argmax(0, 1), -1);
  EXPECT_NEAR(s.score(1, 1, 0), 0.75f, 1e-6);
  EXPECT_NEAR(s.score(1, 1, 1), 0.25f, 1e-6);

  o.max_ignored = 0.8f;
  const Likelihood_image t = sml::scores_from_network_output(logits.data(), 3, 2, 2, true, three_class_map(), 2, 2, o);
  EXPECT_NEAR(t.score(0, 1, 0), 0.5f, 1e-6);
  EXPECT_NEAR(t.score(0, 1, 1), 0.5f, 1e-6);
  o.max_ignored = 0.f;  // any ignored mass drops the pixel
  const Likelihood_image z = sml::scores_from_network_output(logits.data(), 3, 2, 2, true, three_class_map(), 2, 2, o);
  EXPECT_EQ(z.argmax(1, 0), -1);
  EXPECT_EQ(z.argmax(0, 0), 0);

  // Probabilities are taken as they are (no softmax), and normalised.
  const std::vector<float> probabilities = {0.5f, 0.f, 0.1f, 0.9f, 0.5f, 0.f, 0.1f, 0.1f, 0.f, 1.f, 0.8f, 0.f};
  o.max_ignored = 0.5f;
  const Likelihood_image p =
    sml::scores_from_network_output(probabilities.data(), 3, 2, 2, false, three_class_map(), 2, 2, o);
  EXPECT_NEAR(p.score(0, 0, 0), 0.5f, 1e-6);
  EXPECT_EQ(p.argmax(1, 0), -1);  // all ignored
  EXPECT_EQ(p.argmax(0, 1), -1);  // ignored 0.8
  EXPECT_NEAR(p.score(1, 1, 0), 0.9f, 1e-6);
  // Not finite values: no evidence.
  std::vector<float> nan = logits;
  nan[0] = std::numeric_limits<float>::quiet_NaN();
  const Likelihood_image q = sml::scores_from_network_output(nan.data(), 3, 2, 2, true, three_class_map(), 2, 2, o);
  EXPECT_EQ(q.argmax(0, 0), -1);
}

TEST(Network_scores, resampling_is_bilinear_with_aligned_pixel_centres_and_keeps_the_sum)
{
  // One class kept everywhere with probability p(x) varying along x, the rest ignored at max_ignored = 1:
  // the scores after renormalisation are 1 where anything is kept; so test the
  // interpolation on two kept classes instead: a share s(x) = x / 3 of class 0.
  sml::Segmentation_class_map m;
  m.target = {0, 1};
  m.num_classes = 2;
  std::vector<float> prob(2 * 4);
  for (int x = 0; x < 4; ++x) {
    prob[std::size_t(x)] = float(x) / 3;
    prob[std::size_t(4 + x)] = 1 - float(x) / 3;
  }
  sml::Segmentation_options o;
  o.storage = Storage::float32;
  const Likelihood_image up = sml::scores_from_network_output(prob.data(), 2, 4, 1, false, m, 8, 2, o);
  ASSERT_EQ(up.width(), 8);
  ASSERT_EQ(up.height(), 2);
  // Output pixel d's centre maps to (d + 0.5) / 2 - 0.5 in the input, clamped (as cv::resize).
  for (int d = 0; d < 8; ++d) {
    const double f = std::clamp((d + 0.5) / 2 - 0.5, 0.0, 3.0);
    EXPECT_NEAR(up.score(d, 0, 0), f / 3, 1e-6) << d;
    EXPECT_NEAR(up.score(d, 1, 0), f / 3, 1e-6) << d;
    EXPECT_NEAR(up.score(d, 0, 0) + up.score(d, 0, 1), 1.0, 1e-6);
  }
  const Likelihood_image down = sml::scores_from_network_output(prob.data(), 2, 4, 1, false, m, 2, 1, o);
  EXPECT_NEAR(down.score(0, 0, 0), 0.5 / 3, 1e-6);  // centre 0.5: between x=0 and x=1
  EXPECT_NEAR(down.score(1, 0, 0), 2.5 / 3, 1e-6);
  EXPECT_THROW(sml::scores_from_network_output(prob.data(), 3, 4, 1, false, m, 2, 1, o), std::invalid_argument);
}

TEST_F(Espnet, a_hand_made_class_map_sends_the_network_classes_where_it_says)
{
  sml_test::Scratch_dir dir;
  // Only the building is kept, as the one scene class "facade": a pixel is 1
  // where the building's share is at least 1 - max_ignored, no evidence elsewhere.
  nlohmann::json map = {{"map", nlohmann::json::object()}};
  for (const std::string& c : model32->description().classes) map["map"][c] = c == "building" ? "facade" : "skip";
  map["ignore"] = "skip";
  write_text(dir / "building_only.json", map.dump());
  std::vector<sml::Class_info> facade(1);
  facade[0].name = "facade";
  sml::Segmentation_options o;
  o.storage = Storage::float32;
  std::vector<std::size_t> kept;
  for (float threshold : {0.5f, 0.05f}) {
    o.max_ignored = threshold;
    const sml::Segmentation_model building(sml_test::espnet_model(), dir / "building_only.json", facade, o);
    const Likelihood_image im = run(building);
    std::size_t ones = 0, zeros = 0;
    for (int y = 0; y < im.height(); ++y)
      for (int x = 0; x < im.width(); ++x) {
        const float s = im.score(x, y, 0);
        ASSERT_TRUE(s == 0.f || s == 1.f) << s;
        (s == 1.f ? ones : zeros) += 1;
      }
    std::cout << "[ espnet  ] building only, max_ignored " << threshold << ": " << ones << " pixels kept, " << zeros
              << " without evidence" << std::endl;
    EXPECT_GT(ones, 0u);
    EXPECT_GT(zeros, 0u);
    kept.push_back(ones);
  }
  EXPECT_LT(kept[1], kept[0]);  // a lower threshold keeps fewer pixels
}

// --- The formats and the bad inputs ----------------------------------------

/// model.json with `edit` applied, beside a copy of the network (or another file).
fs::path edited_description(const fs::path& dir, const std::function<void(nlohmann::json&)>& edit)
{
  nlohmann::json d = nlohmann::json::parse(read_text(sml_test::espnet_model()));
  edit(d);
  if (d.contains("file") && d["file"] == "espnet_p2_q8.onnx" && !fs::exists(dir / "espnet_p2_q8.onnx"))
    fs::copy_file(sml_test::espnet_dir() / "espnet_p2_q8.onnx", dir / "espnet_p2_q8.onnx");
  write_text(dir / "model.json", d.dump(2));
  return dir / "model.json";
}

TEST(Segmentation_inputs, a_model_file_that_is_not_a_network_is_refused_naming_it)
{
  sml_test::Scratch_dir dir;
  write_text(dir / "not_a_network.onnx", "this is a text file, not an ONNX protobuf\n");
  const fs::path d = edited_description(dir.path(), [](nlohmann::json& j) { j["file"] = "not_a_network.onnx"; });
  expect_input_error([&] { sml::Segmentation_model(d, sml_test::espnet_class_map(), sml_test::outdoor_classes()); },
                     {(dir / "not_a_network.onnx").string(), "cannot be read as a 'onnx' network by OpenCV DNN"});
  const fs::path missing = edited_description(dir.path(), [](nlohmann::json& j) { j["file"] = "nowhere.onnx"; });
  expect_input_error(
    [&] { sml::Segmentation_model(missing, sml_test::espnet_class_map(), sml_test::outdoor_classes()); },
    {(dir / "nowhere.onnx").string(), "missing (the network file named by field file of"});
}

TEST(Segmentation_inputs, a_description_whose_channels_are_not_the_networks_is_refused)
{
  sml_test::Scratch_dir dir;
  const fs::path d = edited_description(dir.path(), [](nlohmann::json& j) {
    j["output"]["channels"] = 19;
    j["classes"].erase(19);  // void
  });
  nlohmann::json map = nlohmann::json::parse(read_text(sml_test::espnet_class_map()));
  map["map"].erase("void");
  write_text(dir / "map19.json", map.dump());
  expect_input_error([&] { sml::Segmentation_model(d, dir / "map19.json", sml_test::outdoor_classes()); },
                     {(dir / "model.json").string(),
                      "field output.channels: 19, but the network's output 'scores' has 20 channels"});

  const fs::path e = edited_description(dir.path(), [](nlohmann::json& j) { j["classes"].erase(3); });
  expect_input_error([&] { sml::read_segmentation_model_description(e); },
                     {"field classes: 19 names, expected one per output channel (output.channels = 20)"});
  const fs::path s = edited_description(dir.path(), [](nlohmann::json& j) { j["output"]["width"] = 576; });
  expect_input_error([&] { sml::Segmentation_model(s, sml_test::espnet_class_map(), sml_test::outdoor_classes()); },
                     {"fields output.width, output.height: 576x768, but the network's output is 1152x768"});
}

TEST(Segmentation_inputs, malformed_descriptions_name_the_field)
{
  sml_test::Scratch_dir dir;
  struct Case
  {
    std::function<void(nlohmann::json&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
    {[](nlohmann::json& j) { j.erase("file"); }, "field file: missing"},
    {[](nlohmann::json& j) { j["input"]["width"] = -3; }, "field input.width: expected a positive integer, found -3"},
    {[](nlohmann::json& j) { j["input"].erase("height"); }, "field input.height: missing"},
    {[](nlohmann::json& j) { j["input"]["std"] = {1, 0, 1}; }, "field input.std: expected an array of 3 positive numbers"},
    {[](nlohmann::json& j) { j["input"]["mean"] = {1, 2}; }, "field input.mean: expected an array of 3 numbers"},
    {[](nlohmann::json& j) { j["input"]["channel_order"] = "BRG"; }, "field input.channel_order: 'BRG', expected 'BGR' or 'RGB'"},
    {[](nlohmann::json& j) { j["output"]["scores"] = "softmax"; }, "field output.scores: 'softmax', expected 'logits' or 'probabilities'"},
    {[](nlohmann::json& j) { j["classes"][4] = "road"; }, "field classes: duplicate class name 'road'"},
  };
  for (const Case& c : cases) {
    const fs::path d = edited_description(dir.path(), c.edit);
    expect_input_error([&] { sml::read_segmentation_model_description(d); }, {d.string(), c.message});
  }
  write_text(dir / "broken.json", "{\"file\": ");
  expect_input_error([&] { sml::read_segmentation_model_description(dir / "broken.json"); },
                     {"broken.json: not valid JSON"});
}

TEST(Segmentation_inputs, class_maps_naming_unknown_or_missing_classes_are_refused_naming_the_class)
{
  sml_test::Scratch_dir dir;
  const sml::Segmentation_model_description d = sml::read_segmentation_model_description(sml_test::espnet_model());
  const nlohmann::json outdoor = nlohmann::json::parse(read_text(sml_test::espnet_class_map()));
  struct Case
  {
    std::function<void(nlohmann::json&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
    {[](nlohmann::json& j) { j["map"]["lorry"] = "other"; },
     "field map: network class 'lorry' is not a class of the network (model.json classes: 'road', "},
    {[](nlohmann::json& j) { j["map"]["car"] = "vehicle"; },
     "field map.car: target 'vehicle' is not a class of the scene (classes.txt) nor 'ignore'"},
    {[](nlohmann::json& j) { j["map"].erase("pole"); j["map"].erase("bus"); },
     "field map: network classes 'pole', 'bus' not mapped; every class of model.json needs a scene class or 'ignore'"},
    {[](nlohmann::json& j) { j["map"]["vegetation"] = "ignore"; },
     "field map: scene class 'vegetation' of classes.txt is the target of no network class"},
    {[](nlohmann::json& j) { j["target_classes"].push_back("roof"); },
     "field target_classes: class 'roof' is not a class of the scene (classes.txt)"},
    {[](nlohmann::json& j) { j["target_classes"] = {"ground", "wall", "vegetation"}; },
     "field map.pole: target 'other' is not listed in target_classes"},
    {[](nlohmann::json& j) { j["map"]["sky"] = 3; }, "field map.sky: expected a scene class name or 'ignore', found 3"},
    {[](nlohmann::json& j) { j.erase("map"); }, "field map: missing"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = outdoor;
    c.edit(j);
    write_text(dir / "map.json", j.dump(2));
    expect_input_error([&] { sml::read_segmentation_class_map(dir / "map.json", d, sml_test::outdoor_classes()); },
                       {(dir / "map.json").string(), c.message});
  }
}

TEST(Segmentation_inputs, the_default_class_map_is_the_one_beside_the_model_for_the_scenes_classes)
{
  const sml::Segmentation_model_description d = sml::read_segmentation_model_description(sml_test::espnet_model());
  std::vector<sml::Class_info> classes = sml_test::outdoor_classes();
  std::swap(classes[0].name, classes[3].name);  // the order does not matter, names do
  EXPECT_EQ(sml::default_segmentation_class_map(d, classes), sml_test::espnet_class_map());
  classes[2].name = "tree";
  expect_input_error([&] { sml::default_segmentation_class_map(d, classes); },
                     {"model.json: no class map given, and none in", "'tree'", "give one (--class-map)"});
}

TEST_F(Espnet, photos_that_cannot_be_read_or_do_not_fit_their_camera_are_refused_naming_the_photo)
{
  sml_test::Scratch_dir dir;
  auto model = std::make_shared<sml::Segmentation_model>(sml_test::espnet_model(), fs::path(),
                                                         sml_test::outdoor_classes());
  const sml::Network_likelihood_source source(model, dir.path());
  sml::View view;
  view.name = "sub/street.jpg";
  view.camera.id = 7;
  view.camera.width = picture_width;
  view.camera.height = picture_height;
  EXPECT_EQ(source.origin(0, view), dir / "sub/street.jpg");
  expect_input_error([&] { source.load(0, view, 4); }, {(dir / "sub/street.jpg").string(), "missing (the photo of a view)"});
  write_text(dir / "sub/street.jpg", "\xff\xd8\xff garbage, not a JPEG body");
  expect_input_error([&] { source.load(0, view, 4); }, {(dir / "sub/street.jpg").string(), "cannot be decoded as an image"});
  cv::imwrite((dir / "sub/street.jpg").string(), sml_test::street_picture(100, 120));
  expect_input_error([&] { source.load(0, view, 4); },
                     {(dir / "sub/street.jpg").string(),
                      "image is 100x120 but camera 7 is 288x192; expected the same size or a uniform scaling of it"});
  expect_input_error([&] { source.load(0, view, 5); }, {"the segmentation model's class map has 4 classes, the scene 5"});
  // A uniform scaling is accepted; the scores have the photo's size.
  cv::imwrite((dir / "sub/street.jpg").string(), sml_test::street_picture(picture_width / 2, picture_height / 2));
  const std::optional<Likelihood_image> im = source.load(0, view, 4);
  ASSERT_TRUE(im.has_value());
  EXPECT_EQ(im->width(), picture_width / 2);
  EXPECT_EQ(im->height(), picture_height / 2);
}

} // namespace

TEST(Segmentation_inputs, a_model_is_found_by_its_name_first_in_SML_MODEL_PATH_then_where_it_is_shipped)
{
  // From the build tree, the shipped model is found in the source tree's models/.
  EXPECT_EQ(fs::canonical(sml::find_segmentation_model("espnet_cityscapes")), fs::canonical(sml_test::espnet_model()));
  const std::vector<std::string> names = sml::available_segmentation_models();
  EXPECT_NE(std::find(names.begin(), names.end(), "espnet_cityscapes"), names.end());
  // A file or a folder holding model.json are taken as they are.
  EXPECT_EQ(sml::find_segmentation_model(sml_test::espnet_model().string()), sml_test::espnet_model());
  EXPECT_EQ(sml::find_segmentation_model(sml_test::espnet_dir().string()), sml_test::espnet_dir() / "model.json");

  sml_test::Scratch_dir dir;
  fs::create_directories(dir / "a" / "espnet_cityscapes");
  fs::create_directories(dir / "b" / "mine");
  write_text(dir / "a" / "espnet_cityscapes" / "model.json", "{}");
  write_text(dir / "b" / "mine" / "model.json", "{}");
  ::setenv("SML_MODEL_PATH", ((dir / "a").string() + ":" + (dir / "b").string()).c_str(), 1);
  EXPECT_EQ(sml::find_segmentation_model("espnet_cityscapes"), dir / "a" / "espnet_cityscapes" / "model.json");
  EXPECT_EQ(sml::find_segmentation_model("mine"), dir / "b" / "mine" / "model.json");
  expect_input_error([] { sml::find_segmentation_model("espnet_cityscape"); },
                     {"espnet_cityscape", "no such file, and no model of that name in", (dir / "b").string(),
                      "espnet_cityscapes, espnetv2_cityscapes, mine", "SML_MODEL_PATH"});
  ::unsetenv("SML_MODEL_PATH");
  // A path that is not there is a missing file, not a name.
  expect_input_error([&] { sml::find_segmentation_model((dir / "none.json").string()); },
                     {"none.json", "missing (the segmentation model description)"});
}

} // namespace sml_segmentation_model_test
