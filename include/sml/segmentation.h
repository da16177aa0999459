// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SEGMENTATION_H
#define SML_SEGMENTATION_H

/// \file segmentation.h
/// Class scores made from the photos by a semantic segmentation network run
/// with OpenCV's DNN module, one view at a time inside the data term
/// (`Network_likelihood_source`), or written as likelihood files by
/// `sml segment`. Formats (doc/manual.md, "Segmentation networks"):
///
/// - the model description, a JSON file beside the network file: the network
///   file, its fixed input size, channel order and normalisation
///   `x[c] = (pixel[c] * scale - mean[c]) / std[c]`, its output (NCHW logits
///   or probabilities) and the names of its output channels
///   (models/espnet_cityscapes/model.json);
/// - the class map, a JSON file sending each network class to a class of the
///   scene (classes.txt, by name) or to "ignore"
///   (models/espnet_cityscapes/class_map_outdoor.json).
///
/// Scores of a pixel: softmax over the network's channels, summed per scene
/// class; the mass of the classes mapped to "ignore" is dropped and the rest
/// renormalised to sum 1, except where the ignored mass exceeds
/// `Segmentation_options::max_ignored`: such a pixel gets all-zero scores,
/// which the data term reads as no evidence (it adds nothing).
///
/// No OpenCV type appears here: the network lives behind a pointer.

#include <sml/io/likelihood_io.h>
#include <sml/likelihood_source.h>
#include <sml/scene.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sml {

/// The model used when none is named: ESPNetv2 (s=2.0) on Cityscapes, shipped
/// in models/espnetv2_cityscapes (MIT). The first shipped model, ESPNet
/// ("espnet_cityscapes"), is 1.7 times faster and half as accurate on the
/// annotated real scene (doc/results.md, "Real scenes").
inline constexpr const char* default_segmentation_model = "espnetv2_cityscapes";

/// The folders where models are looked for by name, in order: those of the
/// `SML_MODEL_PATH` environment variable (':'-separated), `../share/sml/models`
/// beside the running program (an installed tree, even moved), the installed
/// models of the configured prefix (`<prefix>/share/sml/models`), the source
/// tree's `models/` (for a program run from its build tree).
std::vector<std::filesystem::path> segmentation_model_folders();

/// The model description a user names: `name_or_path` when it is a file; a
/// folder holding `model.json`; else, for a bare name such as
/// "espnetv2_cityscapes" (the default model), `<folder>/<name>/model.json` in the
/// first of segmentation_model_folders() that has it.
/// \throws Input_error naming `name_or_path`, the folders looked in and the
///         models they hold
std::filesystem::path find_segmentation_model(const std::string& name_or_path);

/// The names of the models in segmentation_model_folders() (sorted, unique).
std::vector<std::string> available_segmentation_models();

/// A model description (JSON), as read and checked by
/// read_segmentation_model_description.
struct Segmentation_model_description
{
  std::filesystem::path file;      ///< the description itself
  std::string name;                ///< "name", free text (optional)
  std::string format;              ///< "format": what OpenCV DNN is told the framework is ("onnx")
  std::filesystem::path network;   ///< "file", resolved against the description's folder
  int input_width = 0, input_height = 0;  ///< "input.width", "input.height": the fixed network input
  bool bgr = true;                 ///< "input.channel_order": "BGR" (true) or "RGB"
  double scale = 1.0;              ///< "input.scale"
  std::array<double, 3> mean{{0.0, 0.0, 0.0}};  ///< "input.mean", in channel_order
  std::array<double, 3> stddev{{1.0, 1.0, 1.0}};  ///< "input.std", in channel_order, each > 0
  std::string output_name;         ///< "output.name" (optional; empty: the network's only output)
  int output_channels = 0;         ///< "output.channels"
  int output_width = 0, output_height = 0;  ///< "output.width", "output.height" (optional: 0 = not checked)
  bool logits = true;              ///< "output.scores": "logits" (softmax applied) or "probabilities"
  /// "memory.bytes_per_input_pixel" (optional, default 300): what one copy of
  /// the network allocates for its forward pass, per pixel of its input, as
  /// measured (peak RSS); the memory bound of `sml label` counts it.
  int memory_bytes_per_input_pixel = 300;
  std::vector<std::string> classes;  ///< "classes": one name per output channel, in channel order
};

/// Reads and checks a model description.
/// \throws Input_error naming the file and the field (missing, of the wrong
///         type, out of range; classes not one per output channel, duplicated)
Segmentation_model_description read_segmentation_model_description(const std::filesystem::path& path);

/// A class map (JSON), read against the network's classes and the scene's.
struct Segmentation_class_map
{
  std::filesystem::path file;
  /// For each network class (output channel), the index of the scene class
  /// its scores add to, or -1 when it is ignored.
  std::vector<int> target;
  int num_classes = 0;  ///< scene classes
};

/// Reads a class map: `{"map": {"<network class>": "<scene class>" | "ignore", ...}}`,
/// optionally `"ignore": "<word>"` (the word meaning ignore, default "ignore"),
/// `"target_classes": [...]` (the scene classes it is written for; each must
/// be a class of `classes` and every map target must be one of them) and
/// `"model"` (the description it is for, informative).
/// \throws Input_error naming `path` and the class: a network class the map
///         does not name, a name that is no network class, a target that is
///         no scene class, a scene class that no network class reaches
Segmentation_class_map read_segmentation_class_map(const std::filesystem::path& path,
                                                   const Segmentation_model_description& model,
                                                   const std::vector<Class_info>& classes);

/// The class map used when none is given: the one JSON file in the
/// description's folder whose "model" is the description's file name and
/// whose "target_classes" are the names of `classes` (in any order).
/// \throws Input_error naming the description when there is none, or more than one
std::filesystem::path default_segmentation_class_map(const Segmentation_model_description& model,
                                                     const std::vector<Class_info>& classes);

/// Where the seconds of one segment() call went.
struct Segmentation_timing
{
  double preprocess = 0;  ///< resizing to the network's input, normalising
  double wait = 0;        ///< waiting for a copy of the network (max_networks)
  double forward = 0;     ///< the network's forward pass (OpenCV DNN)
  double scores = 0;      ///< softmax, class map, resampling, storage
};

struct Segmentation_options
{
  /// A pixel whose ignored share (the softmax mass of the network classes
  /// mapped to "ignore") exceeds this gets all-zero scores: no evidence.
  /// 1: never (only a pixel with no kept mass at all).
  float max_ignored = 0.5f;
  /// Size of the scores: the photo's size times this factor (rounded), so a
  /// uniform scaling of the camera; 1 = the photo's size.
  double scale = 1.0;
  /// float16 (half the memory, for the same labels: see doc/manual.md) or float32.
  Likelihood_image::Storage storage = Likelihood_image::Storage::float16;
  /// Copies of the network that run at once (each keeps its own buffers);
  /// 0 = one per concurrent caller, that is at most one per TBB thread.
  int max_networks = 0;
};

/// A segmentation network with its class map onto a scene's classes.
/// segment() may be called from several threads at once: a cv::dnn::Net
/// cannot, so the model keeps a pool of networks, created when needed
/// (see `Segmentation_options::max_networks`).
class Segmentation_model
{
public:
  /// Reads the description, the network beside it (cv::dnn::readNet) and the
  /// class map (`class_map` empty: default_segmentation_class_map), and checks
  /// the network's output against the description (channels, size).
  /// \param classes the scene's classes (classes.txt)
  /// \throws Input_error naming the file that is wrong
  Segmentation_model(const std::filesystem::path& description, const std::filesystem::path& class_map,
                     const std::vector<Class_info>& classes, const Segmentation_options& options = {});
  ~Segmentation_model();
  Segmentation_model(const Segmentation_model&) = delete;
  Segmentation_model& operator=(const Segmentation_model&) = delete;

  const Segmentation_model_description& description() const;
  const Segmentation_class_map& class_map() const;
  const Segmentation_options& options() const;
  int num_classes() const { return class_map().num_classes; }

  /// The scores of an 8-bit 3-channel image in BGR order (rows of `stride`
  /// bytes), resampled bilinearly to `out_width x out_height`.
  /// \param timing when not null, receives where the time went
  Likelihood_image segment(const std::uint8_t* bgr, int width, int height, std::size_t stride, int out_width,
                           int out_height, Segmentation_timing* timing = nullptr) const;

  /// Reads `image` (any format OpenCV reads; EXIF orientation ignored, as
  /// COLMAP does) and segments it at its size times `options().scale`.
  /// \throws Input_error naming the image when it is missing or cannot be decoded
  Likelihood_image segment_file(const std::filesystem::path& image) const;

  /// Networks created so far (the pool's size).
  int networks_created() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// The scene classes' scores from a network's raw output `values` (NCHW,
/// one image: `channels x height x width`), as Segmentation_model::segment
/// makes them: softmax (when `logits`) or the values as probabilities,
/// summed per target of `map`, ignored mass thresholded, renormalised,
/// resampled bilinearly (pixel centres aligned, as cv::resize) to
/// `out_width x out_height`, stored as `options.storage`.
/// \throws std::invalid_argument when the sizes do not fit
Likelihood_image scores_from_network_output(const float* values, int channels, int width, int height, bool logits,
                                            const Segmentation_class_map& map, int out_width, int out_height,
                                            const Segmentation_options& options);

/// Scores of each view made from its photo `images_dir / view.name`.
class Network_likelihood_source : public Likelihood_source
{
public:
  Network_likelihood_source(std::shared_ptr<const Segmentation_model> model, std::filesystem::path images_dir);

  /// Reads the photo, checks its size against the camera (the same, or a
  /// uniform scaling of it), runs the network.
  /// \throws Input_error naming the photo: missing, undecodable, of the wrong
  ///         size; or when `num_classes` is not the model's
  std::optional<Likelihood_image> load(std::size_t index, const View& view, int num_classes) const override;
  /// `images_dir / view.name`.
  std::filesystem::path origin(std::size_t index, const View& view) const override;

  const Segmentation_model& model() const { return *m_model; }

  /// Seconds summed over the views loaded so far (so, with several threads,
  /// more than the wall time they took), and the photos' size.
  struct Totals
  {
    std::size_t views = 0;
    double megapixels = 0;  ///< of the photos read
    double read = 0;        ///< reading and decoding the photos
    Segmentation_timing network;  ///< Segmentation_model::segment's split
  };
  Totals totals() const;

private:
  std::shared_ptr<const Segmentation_model> m_model;
  std::filesystem::path m_images;
  struct Shared_totals;
  std::shared_ptr<Shared_totals> m_totals;
};

/// Writes float32, float16 or uint8 scores as a (H, W, C) .npy file
/// (atomically), byte for byte the image's storage, so that reading it back
/// gives the same image.
/// \throws std::invalid_argument for hard-label storage
void write_likelihood_npy(const std::filesystem::path& path, const Likelihood_image& image);

} // namespace sml

#endif // SML_SEGMENTATION_H
