// SPDX-License-Identifier: GPL-3.0-or-later
// .npy and .png likelihoods: readers, writers, and Likelihood_image's accessors.
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_likelihood_io_test {

using namespace sml;
using sml_test::expect_input_error;
using sml_test::Scratch_dir;
using sml_test::write_text;

namespace {

// A .npy file with an arbitrary header dict and body, as NumPy would lay it out.
void write_raw_npy(const std::filesystem::path& path, const std::string& dict, const std::string& body, int major = 1)
{
  std::string header = dict;
  const std::size_t prefix = major == 1 ? 10 : 12;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY", 6) + char(major) + char(0);
  const std::size_t n = header.size();
  bytes.push_back(char(n & 0xff));
  bytes.push_back(char((n >> 8) & 0xff));
  if (major != 1) bytes += std::string(2, '\0');
  write_text(path, bytes + header + body);
}

std::string floats(const std::vector<float>& v) { return std::string(reinterpret_cast<const char*>(v.data()), 4 * v.size()); }

} // namespace

TEST(Likelihoods, CommittedNpyFloat32)
{
  const Likelihood_image image = read_likelihood_image(sml_test::tiny_scene() / "likelihoods/view0.npy", 2);
  EXPECT_EQ(image.storage(), Likelihood_image::Storage::float32);
  EXPECT_EQ(image.width(), 8);
  EXPECT_EQ(image.height(), 6);
  EXPECT_EQ(image.num_classes(), 2);
  EXPECT_FLOAT_EQ(image.score(0, 0, 1), 0.75f);
  EXPECT_FLOAT_EQ(image.score(7, 5, 0), 0.75f);
  EXPECT_EQ(image.argmax(0, 0), 1);
  EXPECT_EQ(image.argmax(0, 4), 0);
  EXPECT_EQ(image.argmax(5, 2), 0); // the lowered wall score
  float acc[2] = {1.0f, 0.0f};
  image.accumulate(5, 2, 2.0f, acc);
  EXPECT_FLOAT_EQ(acc[0], 1.0f + 2.0f * 0.25f);
  EXPECT_FLOAT_EQ(acc[1], 2.0f * 0.125f);
  expect_input_error([&] { read_likelihood_image(sml_test::tiny_scene() / "likelihoods/view0.npy", 3); },
                     {"view0.npy", "field shape", "(6, 8, 2)", "expected (H, W, 3)"});
}

TEST(Likelihoods, CommittedPngHardLabels)
{
  Likelihood_image image = read_likelihood_image(sml_test::tiny_scene() / "likelihoods/sub/view1.png", 2);
  EXPECT_EQ(image.storage(), Likelihood_image::Storage::hard_labels);
  EXPECT_EQ(image.width(), 8);
  EXPECT_EQ(image.height(), 6);
  EXPECT_EQ(image.argmax(0, 0), -1); // 255
  EXPECT_EQ(image.argmax(1, 0), 1);
  EXPECT_EQ(image.argmax(1, 5), 0);
  float acc[2] = {0, 0};
  image.accumulate(0, 0, 1.0f, acc); // unknown: nothing
  EXPECT_EQ(acc[0], 0.0f);
  image.hard_confidence = 0.8f;
  image.accumulate(1, 0, 0.5f, acc);
  EXPECT_FLOAT_EQ(acc[1], 0.4f);
  EXPECT_FLOAT_EQ(acc[0], 0.1f);
  EXPECT_FLOAT_EQ(image.score(1, 0, 0), 0.2f);
  expect_input_error([&] { read_likelihood_image(sml_test::tiny_scene() / "likelihoods/sub/view1.png", 1); },
                     {"view1.png", "pixel (x=1, y=0)", "label 1", "< 1 or 255"});
}

TEST(Likelihoods, HardLabelsWithFourClasses)
{
  Likelihood_image image = Likelihood_image::from_labels(2, 1, 4, {2, 255});
  float acc[4] = {0, 0, 0, 0};
  image.accumulate(0, 0, 1.0f, acc);
  EXPECT_FLOAT_EQ(acc[2], 0.9f);
  EXPECT_FLOAT_EQ(acc[0], 0.1f / 3);
  EXPECT_FLOAT_EQ(acc[0] + acc[1] + acc[2] + acc[3], 1.0f);
  EXPECT_THROW(Likelihood_image::from_labels(2, 1, 4, {4, 0}), std::invalid_argument);
  EXPECT_THROW(Likelihood_image::from_labels(2, 2, 4, {0, 0}), std::invalid_argument);
}

TEST(Likelihoods, NpyRoundTripsInEveryDtype)
{
  Scratch_dir dir;
  const int H = 3, W = 5, C = 4;
  std::vector<float> f32(H * W * C);
  std::vector<std::uint16_t> f16(f32.size());
  std::vector<std::uint8_t> u8(f32.size());
  for (std::size_t i = 0; i < f32.size(); ++i) {
    f32[i] = 0.01f * float((i * 37) % 101);
    f16[i] = internal::float_to_half(f32[i]);
    u8[i] = static_cast<std::uint8_t>((i * 53) % 256);
  }
  write_npy_float32(dir / "a.npy", H, W, C, f32.data());
  write_npy_float16(dir / "b.npy", H, W, C, f16.data());
  write_npy_uint8(dir / "c.npy", H, W, C, u8.data());
  const Likelihood_image a = read_likelihood_image(dir / "a.npy", C);
  const Likelihood_image b = read_likelihood_image(dir / "b.npy", C);
  const Likelihood_image c = read_likelihood_image(dir / "c.npy", C);
  EXPECT_EQ(b.storage(), Likelihood_image::Storage::float16);
  EXPECT_EQ(c.storage(), Likelihood_image::Storage::uint8);
  EXPECT_EQ(a.bytes().size(), f32.size() * 4);
  EXPECT_EQ(b.bytes().size(), f32.size() * 2);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float acc_a[C] = {}, acc_b[C] = {}, acc_c[C] = {};
      a.accumulate(x, y, 1.0f, acc_a);
      b.accumulate(x, y, 1.0f, acc_b);
      c.accumulate(x, y, 1.0f, acc_c);
      for (int k = 0; k < C; ++k) {
        const std::size_t i = (std::size_t(y) * W + x) * C + k;
        EXPECT_EQ(a.score(x, y, k), f32[i]);
        EXPECT_EQ(acc_a[k], f32[i]);
        EXPECT_NEAR(b.score(x, y, k), f32[i], 1e-3);
        EXPECT_EQ(acc_b[k], b.score(x, y, k));
        EXPECT_FLOAT_EQ(c.score(x, y, k), u8[i] / 255.0f);
        EXPECT_FLOAT_EQ(acc_c[k], u8[i] / 255.0f);
      }
    }
  // The header is NumPy's: version 1.0, 64-byte aligned data.
  const std::string bytes = sml_test::read_text(dir / "c.npy");
  EXPECT_EQ(bytes.size() % 64, (std::size_t(H) * W * C) % 64);
  EXPECT_NE(bytes.find("{'descr': '|u1', 'fortran_order': False, 'shape': (3, 5, 4), }"), std::string::npos);
}

TEST(Likelihoods, ArgmaxTiesAndZeros)
{
  const Likelihood_image u = Likelihood_image::from_uint8(3, 1, 3, {0, 0, 0, 5, 9, 9, 7, 1, 7});
  EXPECT_EQ(u.argmax(0, 0), -1); // no evidence
  EXPECT_EQ(u.argmax(1, 0), 1);  // tie -> smaller index
  EXPECT_EQ(u.argmax(2, 0), 0);
  const Likelihood_image f = Likelihood_image::from_float32(2, 1, 2, {0.f, 0.f, 0.3f, 0.7f});
  EXPECT_EQ(f.argmax(0, 0), -1);
  EXPECT_EQ(f.argmax(1, 0), 1);
}

TEST(Likelihoods, HalfConversionIsExactForEveryValue)
{
  for (std::uint32_t h = 0; h < 65536; ++h) {
    const float f = internal::half_to_float(static_cast<std::uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_EQ(h & 0x7c00u, 0x7c00u);
      continue;
    }
    EXPECT_EQ(internal::float_to_half(f), h) << h;
  }
  EXPECT_EQ(internal::half_to_float(0x3c00), 1.0f);
  EXPECT_EQ(internal::half_to_float(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(internal::half_to_float(0x7bff), 65504.0f);
  EXPECT_EQ(internal::float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3c00); // tie to even
  EXPECT_EQ(internal::float_to_half(1e6f), 0x7c00);
}

TEST(Likelihoods, NpyHeaderVariants)
{
  Scratch_dir dir;
  const std::string body = floats({0.5f, 0.5f, 1.0f, 0.0f});
  write_raw_npy(dir / "v2.npy", "{\"descr\": \"<f4\", \"fortran_order\": False, \"shape\": (1, 2, 2)}", body, 2);
  EXPECT_FLOAT_EQ(read_likelihood_image(dir / "v2.npy", 2).score(1, 0, 0), 1.0f);
  write_raw_npy(dir / "v3.npy", "{'shape': (2, 1, 2), 'fortran_order': False, 'descr': '<f4', }", body, 3);
  EXPECT_EQ(read_likelihood_image(dir / "v3.npy", 2).height(), 2);
  write_raw_npy(dir / "u1.npy", "{'descr': '<u1', 'fortran_order': False, 'shape': (1, 1, 2), }", "\x10\x20");
  EXPECT_EQ(read_likelihood_image(dir / "u1.npy", 2).argmax(0, 0), 1);
}

TEST(Likelihoods, NpyErrorsNameTheField)
{
  Scratch_dir dir;
  const std::string body = floats({0.5f, 0.5f, 1.0f, 0.0f});
  const auto p = dir / "bad.npy";
  write_raw_npy(p, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "field descr", "'<f8'"});
  write_raw_npy(p, "{'descr': '>f4', 'fortran_order': False, 'shape': (1, 2, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "field descr", "'>f4'"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': True, 'shape': (1, 2, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "field fortran_order"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "field shape", "(2, 2)"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "16 bytes after the header, expected 24"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False 'shape': (1, 2, 2), }", body);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "npy header", "expected ',' or '}'"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 2), }",
                floats({0.5f, 0.5f, std::numeric_limits<float>::quiet_NaN(), 0.0f}));
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "pixel (x=1, y=0) class 0 is NaN"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 2), }",
                floats({0.5f, -0.25f, 1.0f, -0.0f}));
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "pixel (x=0, y=0) class 1 is negative"});
  const std::uint16_t inf16[4] = {0x3c00, 0x0000, 0x8000, 0x7c00};
  write_raw_npy(p, "{'descr': '<f2', 'fortran_order': False, 'shape': (1, 2, 2), }",
                std::string(reinterpret_cast<const char*>(inf16), 8));
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "pixel (x=1, y=0) class 1 is infinite"});
  write_text(p, "not numpy at all");
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "not a NumPy .npy file"});
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 2), }", body, 4);
  expect_input_error([&] { read_likelihood_image(p, 2); }, {"bad.npy", "version 4.0"});
  expect_input_error([&] { read_likelihood_image(dir / "none.npy", 2); }, {"none.npy", "missing"});
  expect_input_error([&] { read_likelihood_image(dir / "x.tif", 2); }, {"x.tif", "expected .npy or .png"});
}

TEST(LabelPng, RoundTripAndErrors)
{
  Scratch_dir dir;
  const std::vector<std::uint8_t> labels = {0, 1, 2, 255, 3, 3};
  write_label_png(dir / "l.png", 3, 2, labels);
  int w = 0, h = 0;
  EXPECT_EQ(read_label_png(dir / "l.png", 3, 2, &w, &h), labels);
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  EXPECT_EQ(read_label_png(dir / "l.png", 0, 0), labels);
  expect_input_error([&] { read_label_png(dir / "l.png", 4, 2); }, {"l.png", "size 3x2, expected 4x2"});
  expect_input_error([&] { read_label_png(dir / "none.png", 0, 0); }, {"none.png", "missing"});
  write_text(dir / "junk.png", "junk");
  expect_input_error([&] { read_label_png(dir / "junk.png", 0, 0); }, {"junk.png", "cannot be decoded"});
  expect_input_error([&] { read_likelihood_image(dir / "l.png", 3); }, {"l.png", "pixel (x=1, y=1)", "label 3"});
  // No temporary file is left beside the output.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 2u);
}

} // namespace sml_likelihood_io_test
