// SPDX-License-Identifier: GPL-3.0-or-later
// Network_likelihood_source: a view's scores made from its photo, when the
// data term asks for them; and the .npy writer of `sml segment`.
#include <sml/segmentation.h>

#include "segmentation/read_photo.h"

#include <sml/error.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <type_traits>

namespace sml {

struct Network_likelihood_source::Shared_totals
{
  std::mutex mutex;
  Totals totals;
};

Network_likelihood_source::Network_likelihood_source(std::shared_ptr<const Segmentation_model> model,
                                                     std::filesystem::path images_dir)
  : m_model(std::move(model)), m_images(std::move(images_dir)), m_totals(std::make_shared<Shared_totals>())
{
  if (!m_model) throw std::invalid_argument("Network_likelihood_source: no model");
}

std::filesystem::path Network_likelihood_source::origin(std::size_t, const View& view) const
{
  return m_images / view.name;
}

std::optional<Likelihood_image> Network_likelihood_source::load(std::size_t index, const View& view,
                                                                int num_classes) const
{
  const std::filesystem::path path = origin(index, view);
  if (num_classes != m_model->num_classes())
    throw Input_error(path, "the segmentation model's class map has " + std::to_string(m_model->num_classes()) +
                              " classes, the scene " + std::to_string(num_classes));
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat photo = internal::read_photo_bgr(path);
  const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Camera& cam = view.camera;
  // The same test as the data term's (a uniform factor, up to the rounding of
  // an odd size to whole pixels), here so that the message names the photo.
  const double sx = double(photo.cols) / cam.width, sy = double(photo.rows) / cam.height;
  const double tol = 1.0 / std::min(photo.cols, photo.rows) + 1e-9;
  if (std::abs(sx - sy) > tol * std::max(sx, sy))
    throw Input_error(path, "image is " + std::to_string(photo.cols) + "x" + std::to_string(photo.rows) +
                              " but camera " + std::to_string(cam.id) + " is " + std::to_string(cam.width) + "x" +
                              std::to_string(cam.height) + "; expected the same size or a uniform scaling of it");
  // Scores at the photo's size, or at the camera's scaled by `scale` times the
  // photo's factor, which stays a uniform scaling of the camera.
  const double s = m_model->options().scale;
  int w = photo.cols, h = photo.rows;
  if (s != 1.0) {
    w = std::max(1, int(std::lround(cam.width * sx * s)));
    h = std::max(1, int(std::lround(cam.height * sx * s)));
  }
  Segmentation_timing timing;
  Likelihood_image scores = m_model->segment(photo.data, photo.cols, photo.rows, photo.step, w, h, &timing);
  {
    std::lock_guard<std::mutex> lock(m_totals->mutex);
    Totals& t = m_totals->totals;
    ++t.views;
    t.megapixels += double(photo.cols) * double(photo.rows) * 1e-6;
    t.read += read_seconds;
    t.network.preprocess += timing.preprocess;
    t.network.wait += timing.wait;
    t.network.forward += timing.forward;
    t.network.scores += timing.scores;
  }
  return scores;
}

Network_likelihood_source::Totals Network_likelihood_source::totals() const
{
  std::lock_guard<std::mutex> lock(m_totals->mutex);
  return m_totals->totals;
}

void write_likelihood_npy(const std::filesystem::path& path, const Likelihood_image& image)
{
  const Likelihood_image::Bytes bytes = image.bytes();
  const int H = image.height(), W = image.width(), C = image.num_classes();
  // The scores made here are held in vectors of float or uint16_t, read in
  // place; storage of another origin that is not aligned is copied first.
  auto as = [&](auto* type_tag, auto&& write) {
    using T = std::remove_pointer_t<decltype(type_tag)>;
    if (reinterpret_cast<std::uintptr_t>(bytes.data()) % alignof(T) == 0) {
      write(reinterpret_cast<const T*>(bytes.data()));
    } else {
      std::vector<T> v(bytes.size() / sizeof(T));
      std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
      write(v.data());
    }
  };
  switch (image.storage()) {
  case Likelihood_image::Storage::float32:
    as(static_cast<float*>(nullptr), [&](const float* v) { write_npy_float32(path, H, W, C, v); });
    return;
  case Likelihood_image::Storage::float16:
    as(static_cast<std::uint16_t*>(nullptr), [&](const std::uint16_t* v) { write_npy_float16(path, H, W, C, v); });
    return;
  case Likelihood_image::Storage::uint8: write_npy_uint8(path, H, W, C, bytes.data()); return;
  case Likelihood_image::Storage::hard_labels: break;
  }
  throw std::invalid_argument("write_likelihood_npy: hard labels are not scores (write a label PNG)");
}

} // namespace sml
