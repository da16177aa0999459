// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/internal/label_pictures.h>

#include <sml/atomic_file.h>
#include <sml/error.h>

#include <opencv2/imgcodecs.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace sml {
namespace internal {
namespace {

constexpr float ambient = 0.3f;

/// The Lambert factor of one face for a camera at `centre`.
float lambert_factor(const Triangle_arrays& t, std::uint32_t face, const Eigen::Vector3d& centre)
{
  const auto& v = t.triangles[face];
  const Eigen::Vector3d& a = t.points[v[0]];
  const Eigen::Vector3d& b = t.points[v[1]];
  const Eigen::Vector3d& c = t.points[v[2]];
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const Eigen::Vector3d d = (a + b + c) / 3.0 - centre;
  const double nn = n.norm(), dn = d.norm();
  if (nn == 0.0 || dn == 0.0) return ambient;  // a degenerate face: no orientation to shade by
  return ambient + (1.0f - ambient) * float(std::abs(n.dot(d)) / (nn * dn));
}

cv::Vec3b scaled(const cv::Vec3b& c, float s)
{
  return cv::Vec3b(cv::saturate_cast<std::uint8_t>(c[0] * s), cv::saturate_cast<std::uint8_t>(c[1] * s),
                   cv::saturate_cast<std::uint8_t>(c[2] * s));
}

cv::Vec3b label_colour(int label, const std::vector<cv::Vec3b>& colours)
{
  return label < 0 ? unlabeled_grey : colours[std::size_t(label)];
}

} // namespace

std::vector<cv::Vec3b> class_colours_bgr(const std::vector<std::array<std::uint8_t, 3>>& rgb)
{
  std::vector<cv::Vec3b> bgr(rgb.size());
  for (std::size_t c = 0; c < rgb.size(); ++c) bgr[c] = cv::Vec3b(rgb[c][2], rgb[c][1], rgb[c][0]);
  return bgr;
}

void draw_labeled_view(const Face_id_buffer& faces, const Triangle_arrays& triangles, const Pose& pose,
                       const std::vector<int>& labels, const std::vector<cv::Vec3b>& colours, cv::Mat& out)
{
  const Eigen::Vector3d centre = pose.center();
  const int width = faces.width;
  tbb::parallel_for(tbb::blocked_range<int>(0, faces.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      cv::Vec3b* row = out.ptr<cv::Vec3b>(y);
      const std::int32_t* f = faces.face.data() + std::size_t(y) * std::size_t(width);
      for (int x = 0; x < width; ++x)
        row[x] = f[x] < 0 ? picture_black
                          : scaled(label_colour(labels[std::size_t(f[x])], colours),
                                   lambert_factor(triangles, std::uint32_t(f[x]), centre));
    }
  });
}

void draw_view_overlay(const Likelihood_image& likelihoods, const Face_id_buffer& faces,
                       const Triangle_arrays& triangles, const Pose& pose, const std::vector<int>& labels,
                       const std::vector<cv::Vec3b>& colours, cv::Mat& panels)
{
  const int width = faces.width, height = faces.height;
  panels.create(height, 3 * width, CV_8UC3);
  cv::Mat rendered = panels(cv::Rect(width, 0, width, height));
  draw_labeled_view(faces, triangles, pose, labels, colours, rendered);
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      cv::Vec3b* row = panels.ptr<cv::Vec3b>(y);
      const std::int32_t* f = faces.face.data() + std::size_t(y) * std::size_t(width);
      for (int x = 0; x < width; ++x) {
        const int a = likelihoods.argmax(x, y);
        row[x] = a < 0 ? picture_black : colours[std::size_t(a)];
        const int p = f[x] < 0 ? -2 : labels[std::size_t(f[x])];  // -2: background
        cv::Vec3b& d = row[2 * width + x];
        if (p == -2) d = picture_black;
        else if (a < 0 || p < 0) d = void_grey;
        else if (a != p) d = wrong_red;
        else d = scaled(colours[std::size_t(p)], 1.0f / 3.0f);
      }
    }
  });
}

void write_picture_png(const std::filesystem::path& path, const cv::Mat& picture)
{
  if (!path.parent_path().empty()) create_output_folders(path.parent_path());
  write_through_temporary(path, [&](const std::filesystem::path& tmp) {
    try {
      // The pictures are flat colour regions: zlib's run-length strategy is
      // both faster and smaller than the default one (measured on a
      // 4800x1200 street picture: 0.26 s / 192 kB against 0.43 s / 252 kB at
      // level 1), and a 12 MP view makes a 36 MP picture.
      return cv::imwrite(tmp.string(), picture,
                         {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
    } catch (const cv::Exception&) {
      return false;
    }
  });
}

} // namespace internal
} // namespace sml
