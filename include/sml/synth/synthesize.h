// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SYNTH_SYNTHESIZE_H
#define SML_SYNTH_SYNTHESIZE_H

/// \file synthesize.h
/// Procedural scenes with ground truth, the project's yardstick: a triangle
/// mesh of a street, a fountain or a courtyard, calibrated views looking at
/// it, ground-truth labels per face and per pixel, and per-pixel class
/// likelihoods that imitate a weak classifier (doc/synthesizer.md).

#include <sml/io/likelihood_io.h>
#include <sml/scene.h>
#include <sml/visibility.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace sml {
namespace synth {

/// The scene layouts. `failure` has the geometry of `street` but a classifier
/// that almost never predicts ground (the paper's DTU15 failure case).
enum class Preset { street, fountain, courtyard, failure };

/// Parses "street", "fountain", "courtyard" or "failure"; returns false otherwise.
bool parse_preset(const std::string& name, Preset& preset);
/// The name of a preset, as parse_preset() accepts it.
const char* preset_name(Preset preset);

/// The precision of the likelihood files (.npy dtype).
enum class Likelihood_dtype { uint8, float16, float32 };

/// Parses "uint8", "float16" or "float32"; returns false otherwise.
bool parse_likelihood_dtype(const std::string& name, Likelihood_dtype& dtype);
const char* likelihood_dtype_name(Likelihood_dtype dtype);

/// Named difficulties of the classifier model beside the presets' own
/// (doc/synthesizer.md, "Harder scenes"): `base` is the preset as it is;
/// `hard` and `harder` raise only the clustered, view-shared errors (see
/// Synth_options::confusion) by a factor calibrated per preset so that the
/// argmax pixel accuracy against the ground truth falls by about 0.055 and
/// 0.15 from the preset's own (street: 0.61 -> 0.55 and 0.46).
enum class Difficulty_level { base, hard, harder };

/// Parses "base", "hard" or "harder"; returns false otherwise.
bool parse_difficulty_level(const std::string& name, Difficulty_level& level);
/// The name of a level, as parse_difficulty_level() accepts it.
const char* difficulty_level_name(Difficulty_level level);
/// The confusion factor (Synth_options::confusion) of a level on a preset:
/// 1 for `base`, the calibrated factors of doc/synthesizer.md otherwise. They
/// were measured at the default difficulty (1), seed 1, 200,000 faces and 10
/// views of 800 x 600; other sizes give accuracies within a few points.
double level_confusion(Preset preset, Difficulty_level level);

/// The class indices of every synthesized scene (classes.txt).
enum Synth_class : int { ground = 0, wall = 1, vegetation = 2, other = 3, num_synth_classes = 4 };

struct Synth_options
{
  Preset preset = Preset::street;
  /// Every random choice (layout, cameras, noise) derives from this seed by
  /// counter-based hashing: same seed, same files, whatever the thread count.
  std::uint64_t seed = 1;
  /// Scales every noise term of the classifier model; 1 is the calibrated
  /// default (argmax face accuracy roughly 65-85%), 0 leaves only the class evidence.
  double difficulty = 1.0;
  /// Scales, on top of `difficulty`, only the clustered errors that summing
  /// views does not average away: the 3D confusion field, the class-specific
  /// confusions and the per-view confusion blobs (not the per-pixel or
  /// per-facet noise, not the failure preset's terms). 1 leaves the preset as
  /// it is, bit for bit; level_confusion() gives the calibrated harder levels.
  double confusion = 1.0;
  /// Target number of mesh faces (the result is within a few percent).
  std::size_t faces = 200000;
  int views = 10;
  int width = 1600;
  int height = 1200;
  Likelihood_dtype dtype = Likelihood_dtype::uint8;
};

/// What synthesize_scene() made, and how long each step took.
struct Synth_summary
{
  std::size_t faces = 0;
  std::size_t vertices = 0;
  int views = 0;
  /// Number of faces of each class (index = class), from the ground truth.
  std::vector<std::size_t> class_faces;
  /// Faces that cover at least one pixel (or are recorded as sub-pixel) in some view.
  std::size_t faces_seen = 0;
  /// Fraction of the seen faces whose argmax label (the class of largest
  /// likelihood summed over the face's pixels in all views) is the true class.
  double argmax_face_accuracy = 0.0;
  /// Per class: fraction of the seen faces of that class that argmax labels correctly (recall).
  std::vector<double> argmax_class_recall;
  /// Pixels of the views that see a face (labelled in gt/), and the fraction
  /// of them whose likelihood argmax (smallest class on ties) is the true class.
  std::size_t labelled_pixels = 0;
  double argmax_pixel_accuracy = 0.0;
  /// Seconds of each step, in execution order ("geometry", "views", ...).
  std::vector<std::pair<std::string, double>> seconds;
};

/// A synthesized scene in memory, before the likelihoods: the mesh (face i is
/// mesh face i), the classes, the ground truth per face, the calibrated views
/// (their likelihood and gt paths are empty), and the classifier's errors that
/// live on the surface (shared by all views).
struct Synthetic_scene
{
  Mesh mesh;
  std::vector<Class_info> classes;
  std::vector<int> gt_faces;
  std::vector<View> views;
  /// Per face and class (face-major, num_synth_classes per face): the class
  /// evidence of the true class plus every noise term that does not depend on
  /// the view (3D confusion fields, per-facet noise, class-specific confusions).
  std::vector<float> face_logits;
};

/// One view of a synthetic scene: what the renderer sees, the ground-truth
/// label image (class per pixel, 255 = background) and the noisy likelihoods.
struct Synthetic_view
{
  Face_id_buffer visibility;
  std::vector<std::uint8_t> gt;
  Likelihood_image likelihood;
};

/// Builds the geometry, the ground truth, the cameras and the surface part of
/// the classifier model of a preset.
/// \param options the preset, seed, difficulty, confusion, face count, number and size of views
/// \returns the scene in memory; no file is written.
Synthetic_scene make_synthetic_scene(const Synth_options& options);

/// Renders view `view_index` of `scene` and draws its likelihoods.
/// \param scene a scene from make_synthetic_scene() with the same `options`
/// \param context a visibility context over `scene.mesh`
/// \param view_index index into `scene.views`
/// \param options the options the scene was made with (seed, difficulty, confusion, dtype)
Synthetic_view synthesize_view(const Synthetic_scene& scene, const Visibility_context& context,
                               std::size_t view_index, const Synth_options& options);

/// The argmax labeling of a synthetic scene, accumulated view by view: each
/// face takes the class of largest likelihood summed over its pixels (and its
/// sub-pixel records, weighted by their area) in all views. The sums are fixed
/// point (1/255, the resolution of uint8 files) in 64-bit atomic integers, so views
/// may be added concurrently and in any order with the same result.
class Argmax_face_accumulator
{
public:
  explicit Argmax_face_accumulator(std::size_t num_faces);

  /// Adds the likelihoods of one view. Thread-safe.
  void add(const Synthetic_view& view);

  /// The label of every face, -1 for a face no view sees.
  std::vector<int> labels() const;

private:
  std::size_t m_num_faces;
  std::vector<std::atomic<std::uint64_t>> m_sums;
  std::vector<std::atomic<std::uint8_t>> m_seen;
};

/// Writes a complete scene folder (doc/scene_format.md): mesh.ply,
/// classes.txt, sparse/cameras.txt and images.txt, likelihoods/<stem>.npy,
/// gt/<stem>.png and gt_faces.txt. The folder is created if needed; existing
/// files of the same names are replaced (each atomically).
/// \param options what to synthesize
/// \param folder the scene folder
/// \returns the counts, the argmax face accuracy of the likelihoods and the time of each step
/// \throws Output_error when a file cannot be written
Synth_summary synthesize_scene(const Synth_options& options, const std::filesystem::path& folder);

} // namespace synth
} // namespace sml

#endif // SML_SYNTH_SYNTHESIZE_H
