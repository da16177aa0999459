// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_SEGMENTATION_TEST_PICTURES_H
#define SML_TEST_SEGMENTATION_TEST_PICTURES_H

// Pictures for the segmentation tests, drawn with OpenCV: a street-like
// scene (sky, a facade with windows, a sidewalk, a road with lane marks), and
// the paths of the shipped ESPNet model.

#include <sml/scene.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <vector>

namespace sml_test {

inline std::filesystem::path espnet_dir() { return std::filesystem::path(SML_SOURCE_DIR) / "models" / "espnet_cityscapes"; }
inline std::filesystem::path espnet_model() { return espnet_dir() / "model.json"; }
inline std::filesystem::path espnet_class_map() { return espnet_dir() / "class_map_outdoor.json"; }

/// sml's default outdoor classes, as the synthesizer writes them.
inline std::vector<sml::Class_info> outdoor_classes()
{
  std::vector<sml::Class_info> c(4);
  const char* names[] = {"ground", "wall", "vegetation", "other"};
  for (int i = 0; i < 4; ++i) {
    c[std::size_t(i)].index = i;
    c[std::size_t(i)].name = names[i];
    c[std::size_t(i)].rgb = {{std::uint8_t(40 * i), std::uint8_t(200 - 40 * i), 90}};
  }
  return c;
}

/// A street: sky (top fifth), a brown facade with a grid of dark windows, a
/// light sidewalk, a dark road with white dashes; `shift` moves the windows.
inline cv::Mat street_picture(int width, int height, int shift = 0)
{
  cv::Mat m(height, width, CV_8UC3);
  const int sky = height / 5, facade = height * 11 / 20, sidewalk = height * 13 / 20;
  m.rowRange(0, sky).setTo(cv::Scalar(235, 206, 135));            // BGR: light blue
  m.rowRange(sky, facade).setTo(cv::Scalar(70, 90, 140));          // brown
  const int step = std::max(8, width / 12);
  for (int x = step / 3 + shift % step; x + step / 2 < width; x += step)
    for (int y = sky + step / 3; y + step / 2 < facade; y += step)
      cv::rectangle(m, cv::Rect(x, y, step / 2, step / 2), cv::Scalar(50, 45, 40), cv::FILLED);
  m.rowRange(facade, sidewalk).setTo(cv::Scalar(160, 165, 170));   // light grey
  m.rowRange(sidewalk, height).setTo(cv::Scalar(75, 75, 78));      // asphalt
  const int lane = (sidewalk + height) / 2, dash = std::max(4, width / 10);
  for (int x = 0; x < width; x += 2 * dash)
    cv::rectangle(m, cv::Rect(x, lane, dash, std::max(1, height / 80)), cv::Scalar(230, 230, 230), cv::FILLED);
  return m;
}

} // namespace sml_test

#endif // SML_TEST_SEGMENTATION_TEST_PICTURES_H
