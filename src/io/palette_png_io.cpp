// SPDX-License-Identifier: GPL-3.0-or-later
// Colour-palette segmentation PNGs (a colour per class, from classes.txt) as hard labels.
#include <sml/error.h>
#include <sml/io/likelihood_io.h>

#include <algorithm>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace sml {

namespace {

std::uint32_t pack(std::uint8_t r, std::uint8_t g, std::uint8_t b) { return (std::uint32_t(r) << 16) | (std::uint32_t(g) << 8) | b; }

std::string colour_name(std::uint32_t c)
{
  return "(" + std::to_string(c >> 16) + ", " + std::to_string((c >> 8) & 0xff) + ", " + std::to_string(c & 0xff) + ")";
}

} // namespace

std::vector<std::uint8_t> read_palette_png(const std::filesystem::path& path, const Class_palette& palette, int* width,
                                           int* height)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing");
  if (palette.empty() || palette.size() > 255) throw std::invalid_argument("read_palette_png: 1..255 class colours expected");
  // Sorted (colour, class) pairs: a binary search per colour change. Segmenter
  // output has long runs of one colour, so the last hit is kept and most
  // pixels cost one comparison (measured: a hash map per pixel was slower).
  std::vector<std::pair<std::uint32_t, std::uint8_t>> lookup;
  for (std::size_t c = 0; c < palette.size(); ++c)
    lookup.emplace_back(pack(palette[c][0], palette[c][1], palette[c][2]), std::uint8_t(c));
  std::sort(lookup.begin(), lookup.end());
  for (std::size_t i = 1; i < lookup.size(); ++i)
    if (lookup[i].first == lookup[i - 1].first)
      throw Input_error(path, "classes " + std::to_string(lookup[i - 1].second) + " and " +
                                std::to_string(lookup[i].second) + " have the same colour " +
                                colour_name(lookup[i].first) + " in classes.txt: a palette PNG cannot tell them apart");

  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw Input_error(path, "cannot be decoded as an image");
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 4))
    throw Input_error(path, "expected an 8-bit RGB palette image, found " + std::to_string(image.channels()) +
                              " channel(s) of " + (image.depth() == CV_8U ? "8" : "more than 8") + " bits");
  if (width) *width = image.cols;
  if (height) *height = image.rows;
  const int step = image.channels();
  std::vector<std::uint8_t> labels(std::size_t(image.cols) * std::size_t(image.rows));
  std::uint32_t last_colour = 0xffffffffu;
  std::uint8_t last_label = 255;
  for (int r = 0; r < image.rows; ++r) {
    const std::uint8_t* px = image.ptr<std::uint8_t>(r);
    std::uint8_t* out = labels.data() + std::size_t(r) * image.cols;
    for (int x = 0; x < image.cols; ++x, px += step) {
      const std::uint32_t colour = pack(px[2], px[1], px[0]); // OpenCV decodes to BGR(A)
      if (colour != last_colour) {
        const auto it = std::lower_bound(lookup.begin(), lookup.end(), std::make_pair(colour, std::uint8_t(0)));
        last_label = it != lookup.end() && it->first == colour ? it->second : 255;
        last_colour = colour;
      }
      out[x] = last_label;
    }
  }
  return labels;
}

Likelihood_image read_likelihood_image(const std::filesystem::path& path, int num_classes, const Class_palette& palette)
{
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" || palette.empty()) return read_likelihood_image(path, num_classes);
  if (static_cast<int>(palette.size()) != num_classes)
    throw std::invalid_argument("read_likelihood_image: " + std::to_string(palette.size()) + " colours for " +
                                std::to_string(num_classes) + " classes");
  // The IHDR colour type (byte 25 of a PNG) tells a palette image from a label
  // image without decoding it twice: 2 RGB, 3 indexed colour, 6 RGBA.
  std::ifstream in(path, std::ios::binary);
  char header[26] = {};
  if (!in.read(header, sizeof header) || std::string(header + 1, 3) != "PNG")
    return read_likelihood_image(path, num_classes); // reports the missing or broken file
  const int colour_type = static_cast<unsigned char>(header[25]);
  if (colour_type != 2 && colour_type != 3 && colour_type != 6) return read_likelihood_image(path, num_classes);
  int width = 0, height = 0;
  std::vector<std::uint8_t> labels = read_palette_png(path, palette, &width, &height);
  return Likelihood_image::from_bytes(width, height, num_classes, Likelihood_image::Storage::hard_labels,
                                      std::move(labels));
}

} // namespace sml
