// SPDX-License-Identifier: GPL-3.0-or-later
// Segmentation_model: the network (OpenCV DNN) behind the public header, its
// pool of copies, the preprocessing of a photo and the forward pass.
#include <sml/segmentation.h>

#include "segmentation/network_scores.h"
#include "segmentation/read_photo.h"

#include <sml/error.h>

#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>

namespace sml {

namespace internal {

cv::Mat read_photo_bgr(const std::filesystem::path& path)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing (the photo of a view)");
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    throw Input_error(path, std::string("cannot be decoded as an image (") + e.what() + ")");
  }
  if (image.empty() || image.type() != CV_8UC3)
    throw Input_error(path, "cannot be decoded as an image (a format OpenCV's imread reads: JPEG, PNG, TIFF, ...)");
  return image;
}

} // namespace internal

namespace {

/// The first line of an OpenCV error, without its source-location prefix.
std::string short_message(const cv::Exception& e)
{
  std::string s = e.err.empty() ? std::string(e.what()) : e.err;
  const std::size_t nl = s.find('\n');
  if (nl != std::string::npos) s.resize(nl);
  return s;
}

std::vector<uchar> read_bytes(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path, "cannot be opened");
  return std::vector<uchar>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

} // namespace

/// A copy of the network with the buffers it fills, reused from view to view
/// (fresh memory costs page faults, which dominate on some machines).
struct Network_worker
{
  cv::dnn::Net net;
  cv::Mat blob;               ///< the network's input
  std::vector<float> masses;  ///< the scene classes' masses at the network's resolution
};

struct Segmentation_model::Impl
{
  Segmentation_model_description description;
  Segmentation_class_map class_map;
  Segmentation_options options;
  std::vector<uchar> network_bytes;
  std::string output;           // the output layer's name
  int output_width = 0, output_height = 0;

  // The pool: cv::dnn::Net is not safe to call from two threads at once, and
  // the data term calls its source from several TBB threads. A copy of the
  // network (with its buffers) is made when a caller finds none idle, up to
  // max_networks; 0 = no bound, so one per concurrent caller and never a
  // blocked TBB worker (a worker blocked on the lock is a core that neither
  // the forward pass, which OpenCV parallelises through TBB too, nor the data
  // term can use). Measured on the 2-vCPU machine (`sml segment`, fountain-P11,
  // 11 photos of 3072x2048, float16, shared machine at load average 3):
  // --threads 1: 15.3 and 18.3 s; --threads 2 with a copy per thread: 19.6
  // and 18.2 s, peak 1.0 GB; --threads 2 with one copy behind the lock: 19.5
  // and 19.6 s, peak 0.56 GB; CPU seconds the same within 15 %. So on two
  // shared cores neither wins on time (the second thread found no free core;
  // doc/performance.md, "Segmentation"); one copy per thread stays the
  // default for machines with free cores, --networks 1 saves about 450 MB per
  // extra thread.
  std::mutex mutex;
  std::condition_variable returned;
  std::vector<std::unique_ptr<Network_worker>> idle;
  int created = 0;

  cv::dnn::Net make_network() const
  {
    try {
      // OpenCV 4.6's readNet(framework, buffer) does not know "onnx".
      cv::dnn::Net net = description.format == "onnx" ? cv::dnn::readNetFromONNX(network_bytes)
                                                      : cv::dnn::readNet(description.format, network_bytes);
      if (net.empty()) throw cv::Exception(0, "empty network", "", "", 0);
      net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
      return net;
    } catch (const cv::Exception& e) {
      throw Input_error(description.network, "cannot be read as a '" + description.format +
                                                 "' network by OpenCV DNN (" + short_message(e) + ")");
    }
  }

  std::unique_ptr<Network_worker> acquire()
  {
    std::unique_lock<std::mutex> lock(mutex);
    const int limit = options.max_networks > 0 ? options.max_networks : std::numeric_limits<int>::max();
    returned.wait(lock, [&] { return !idle.empty() || created < limit; });
    if (!idle.empty()) {
      std::unique_ptr<Network_worker> worker = std::move(idle.back());
      idle.pop_back();
      return worker;
    }
    ++created;
    lock.unlock();
    try {
      auto worker = std::make_unique<Network_worker>();
      worker->net = make_network();
      return worker;
    } catch (...) {
      lock.lock();
      --created;
      returned.notify_one();
      throw;
    }
  }

  void release(std::unique_ptr<Network_worker> worker)
  {
    {
      std::lock_guard<std::mutex> lock(mutex);
      idle.push_back(std::move(worker));
    }
    returned.notify_one();
  }
};

Segmentation_model::Segmentation_model(const std::filesystem::path& description, const std::filesystem::path& class_map,
                                       const std::vector<Class_info>& classes, const Segmentation_options& options)
  : m_impl(std::make_unique<Impl>())
{
  Impl& m = *m_impl;
  if (!(options.max_ignored >= 0.f && options.max_ignored <= 1.f))
    throw std::invalid_argument("Segmentation_options::max_ignored must be in [0, 1]");
  if (!(options.scale > 0.0 && options.scale <= 16.0))
    throw std::invalid_argument("Segmentation_options::scale must be in (0, 16]");
  if (options.storage == Likelihood_image::Storage::hard_labels)
    throw std::invalid_argument("Segmentation_options::storage: scores cannot be hard labels");
  m.options = options;
  m.description = read_segmentation_model_description(description);
  const std::filesystem::path map_file =
    class_map.empty() ? default_segmentation_class_map(m.description, classes) : class_map;
  m.class_map = read_segmentation_class_map(map_file, m.description, classes);

  const Segmentation_model_description& d = m.description;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(d.network, ec))
    throw Input_error(d.network, "missing (the network file named by field file of " + d.file.string() + ")");
  m.network_bytes = read_bytes(d.network);
  auto worker = std::make_unique<Network_worker>();
  worker->net = m.make_network();
  cv::dnn::Net* net = &worker->net;

  // The output's shape for the description's input, without running the network.
  std::vector<std::string> outputs;
  cv::dnn::MatShape shape;
  try {
    outputs = net->getUnconnectedOutLayersNames();
    if (d.output_name.empty()) {
      if (outputs.size() != 1)
        throw Input_error(d.file, "field output.name: missing, and the network has " + std::to_string(outputs.size()) +
                                    " outputs; name the one that gives the scores");
      m.output = outputs.front();
    } else {
      if (std::find(outputs.begin(), outputs.end(), d.output_name) == outputs.end()) {
        std::string list;
        for (const std::string& o : outputs) list += (list.empty() ? "'" : ", '") + o + "'";
        throw Input_error(d.file, "field output.name: the network has no output '" + d.output_name +
                                    "' (its outputs: " + list + ")");
      }
      m.output = d.output_name;
    }
    std::vector<int> ids;
    std::vector<std::vector<cv::dnn::MatShape>> in_shapes, out_shapes;
    net->getLayersShapes(cv::dnn::MatShape{1, 3, d.input_height, d.input_width}, ids, in_shapes, out_shapes);
    const int id = net->getLayerId(m.output);
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == id && !out_shapes[i].empty()) shape = out_shapes[i].front();
  } catch (const cv::Exception& e) {
    throw Input_error(d.network, "OpenCV DNN cannot run this network on a 1x3x" + std::to_string(d.input_height) + "x" +
                                   std::to_string(d.input_width) + " input (the size of " + d.file.filename().string() +
                                   "): " + short_message(e));
  }
  auto shape_text = [&] {
    std::string s;
    for (int v : shape) s += (s.empty() ? "" : "x") + std::to_string(v);
    return s;
  };
  if (shape.size() != 4 || shape[0] != 1)
    throw Input_error(d.file, "field output.layout: NCHW, but the network's output '" + m.output + "' has shape " +
                                shape_text());
  if (shape[1] != d.output_channels)
    throw Input_error(d.file, "field output.channels: " + std::to_string(d.output_channels) +
                                ", but the network's output '" + m.output + "' has " + std::to_string(shape[1]) +
                                " channels (shape " + shape_text() + ")");
  if ((d.output_height > 0 && shape[2] != d.output_height) || (d.output_width > 0 && shape[3] != d.output_width))
    throw Input_error(d.file, "fields output.width, output.height: " + std::to_string(d.output_width) + "x" +
                                std::to_string(d.output_height) + ", but the network's output is " +
                                std::to_string(shape[3]) + "x" + std::to_string(shape[2]));
  m.output_height = shape[2];
  m.output_width = shape[3];
  m.created = 1;
  m.idle.push_back(std::move(worker));
}

Segmentation_model::~Segmentation_model() = default;

const Segmentation_model_description& Segmentation_model::description() const { return m_impl->description; }
const Segmentation_class_map& Segmentation_model::class_map() const { return m_impl->class_map; }
const Segmentation_options& Segmentation_model::options() const { return m_impl->options; }

int Segmentation_model::networks_created() const
{
  std::lock_guard<std::mutex> lock(m_impl->mutex);
  return m_impl->created;
}

Likelihood_image Segmentation_model::segment(const std::uint8_t* bgr, int width, int height, std::size_t stride,
                                             int out_width, int out_height, Segmentation_timing* timing) const
{
  using clock = std::chrono::steady_clock;
  auto seconds_since = [](clock::time_point& t) {
    const clock::time_point now = clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
  };
  clock::time_point t = clock::now();
  Segmentation_timing spent;
  Impl& m = *m_impl;
  const Segmentation_model_description& d = m.description;
  if (!bgr || width <= 0 || height <= 0 || stride < std::size_t(width) * 3 || out_width <= 0 || out_height <= 0)
    throw std::invalid_argument("Segmentation_model::segment: empty image or output, or a stride too small");
  // One copy of the network and its buffers for the whole call: with one
  // copy per caller (the default) nobody waits; with max_networks, a call
  // waits for a free copy.
  struct Lease
  {
    Impl& m;
    std::unique_ptr<Network_worker> w;
    ~Lease() { m.release(std::move(w)); }
  } lease{m, m.acquire()};
  Network_worker& w = *lease.w;
  spent.wait = seconds_since(t);

  // Isolated: while this thread waits inside a parallel loop (its own, or
  // OpenCV's), TBB must not hand it another view's load from the data term,
  // which would ask for a second copy of the network, or wait forever for
  // this one with max_networks = 1.
  Likelihood_image scores = tbb::this_task_arena::isolate([&]() -> Likelihood_image {
    // The whole image to the network's one input size (an OpenCV Net that ran
    // at one size gives wrong scores at another: models/espnet_cityscapes/README.md),
    // bilinearly in float as cv::resize does, then x = (pixel * scale - mean) / std
    // per channel into NCHW (blobFromImage has one scale for all channels).
    // Straight from the 8-bit pixels: no float copy of the photo.
    const int W = d.input_width, H = d.input_height;
    const std::size_t plane = std::size_t(W) * std::size_t(H);
    const int blob_size[] = {1, 3, H, W};
    w.blob.create(4, blob_size, CV_32F);
    float* dst = w.blob.ptr<float>();
    float a[3], b[3];  // x = pixel * a + b, per input channel (channel_order)
    for (int c = 0; c < 3; ++c) {
      a[c] = float(d.scale / d.stddev[std::size_t(c)]);
      b[c] = float(-d.mean[std::size_t(c)] / d.stddev[std::size_t(c)]);
    }
    const internal::Bilinear_taps tx = internal::bilinear_taps(width, W), ty = internal::bilinear_taps(height, H);
    tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y != rows.end(); ++y) {
        const std::uint8_t* r0 = bgr + std::size_t(ty.i0[std::size_t(y)]) * stride;
        const std::uint8_t* r1 = bgr + std::size_t(ty.i1[std::size_t(y)]) * stride;
        const float wy = ty.w1[std::size_t(y)];
        for (int x = 0; x < W; ++x) {
          const std::size_t p0 = std::size_t(tx.i0[std::size_t(x)]) * 3, p1 = std::size_t(tx.i1[std::size_t(x)]) * 3;
          const float wx = tx.w1[std::size_t(x)];
          for (int c = 0; c < 3; ++c) {
            const int from = d.bgr ? c : 2 - c;  // the image is BGR
            const float top = float(r0[p0 + from]) + wx * (float(r0[p1 + from]) - float(r0[p0 + from]));
            const float bottom = float(r1[p0 + from]) + wx * (float(r1[p1 + from]) - float(r1[p0 + from]));
            dst[std::size_t(c) * plane + std::size_t(y) * W + x] = (top + wy * (bottom - top)) * a[c] + b[c];
          }
        }
      }
    });
    spent.preprocess = seconds_since(t);

    // forward() returns the network's own buffer, read in place while the
    // copy is ours.
    cv::Mat values;
    try {
      w.net.setInput(w.blob);
      values = w.net.forward(m.output);
    } catch (const cv::Exception& e) {
      throw Input_error(d.network, "OpenCV DNN failed on this network: " + short_message(e));
    }
    spent.forward = seconds_since(t);
    if (values.dims != 4 || values.size[0] != 1 || values.size[1] != d.output_channels || values.type() != CV_32F)
      throw Input_error(d.file, "the network's output is not 1 x " + std::to_string(d.output_channels) +
                                  " x H x W float32 (fields output.channels, output.layout)");
    return internal::scores_from_network_output(values.ptr<float>(), values.size[1], values.size[3], values.size[2],
                                                d.logits, m.class_map, out_width, out_height, m.options, w.masses);
  });
  spent.scores = seconds_since(t);
  if (timing) *timing = spent;
  return scores;
}

Likelihood_image Segmentation_model::segment_file(const std::filesystem::path& image) const
{
  const cv::Mat photo = internal::read_photo_bgr(image);
  const double s = m_impl->options.scale;
  const int w = std::max(1, int(std::lround(photo.cols * s))), h = std::max(1, int(std::lround(photo.rows * s)));
  return segment(photo.data, photo.cols, photo.rows, photo.step, w, h);
}

} // namespace sml
