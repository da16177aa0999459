// SPDX-License-Identifier: GPL-3.0-or-later
// 8-bit single-channel label images (gt/ images, hard-label likelihoods).
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include <cstring>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace sml {

namespace {

/// What the file's own header says it is, for messages: OpenCV reports a
/// grey+alpha PNG as 4 channels and a palette PNG as 3, which misleads.
std::string image_layout(const std::filesystem::path& path, const cv::Mat& image)
{
  const std::string fallback = std::to_string(image.channels()) + " channel(s) of " +
                               (image.depth() == CV_8U ? "8" : image.depth() == CV_16U ? "16" : "non-8") + " bits";
  std::ifstream in(path, std::ios::binary);
  unsigned char head[26] = {};
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) return fallback;
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(head, signature, 8) != 0 || std::memcmp(head + 12, "IHDR", 4) != 0) return fallback;
  const int bits = head[24];
  const char* kind = nullptr;
  switch (head[25]) {  // the PNG colour type
  case 0: kind = "grey"; break;
  case 2: kind = "RGB"; break;
  case 3: kind = "palette (indexed colour)"; break;
  case 4: kind = "grey+alpha"; break;
  case 6: kind = "RGBA"; break;
  default: return fallback;
  }
  return std::string(bits == 8 ? "an " : "a ") + std::to_string(bits) + "-bit " + kind + " PNG";
}

} // namespace

std::vector<std::uint8_t> read_label_png(const std::filesystem::path& path, int expected_width, int expected_height,
                                         int* width, int* height)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing");
  // IMREAD_UNCHANGED: no silent conversion of colour or 16-bit images to labels.
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw Input_error(path, "cannot be decoded as an image");
  if (image.depth() != CV_8U || image.channels() != 1)
    throw Input_error(path, "expected an 8-bit single-channel label image, found " + image_layout(path, image));
  if (expected_width > 0 && expected_height > 0 && (image.cols != expected_width || image.rows != expected_height))
    throw Input_error(path, "size " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                              ", expected " + std::to_string(expected_width) + "x" + std::to_string(expected_height));
  if (width) *width = image.cols;
  if (height) *height = image.rows;
  std::vector<std::uint8_t> labels(static_cast<std::size_t>(image.cols) * image.rows);
  for (int r = 0; r < image.rows; ++r)
    std::memcpy(labels.data() + static_cast<std::size_t>(r) * image.cols, image.ptr<std::uint8_t>(r), image.cols);
  return labels;
}

void write_label_png(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& labels)
{
  if (width <= 0 || height <= 0 || labels.size() != static_cast<std::size_t>(width) * height)
    throw std::invalid_argument("write_label_png: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(width) + "x" + std::to_string(height));
  // The Mat wraps the caller's buffer (imwrite does not modify it).
  const cv::Mat image(height, width, CV_8UC1, const_cast<std::uint8_t*>(labels.data()));
  write_through_temporary(path, [&](const std::filesystem::path& tmp) { return cv::imwrite(tmp.string(), image); });
}

} // namespace sml
