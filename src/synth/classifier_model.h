// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SYNTH_CLASSIFIER_MODEL_H
#define SML_SYNTH_CLASSIFIER_MODEL_H

// The model of a weak per-pixel classifier (doc/synthesizer.md): logits =
// evidence of the true class + noise, softmax with a temperature. The noise
// that lives on the surface (shared by all views) is computed once per face;
// the noise of each image is drawn per pixel.

#include <sml/synth/synthesize.h>

#include "synth/scene_layout.h"

#include <cstdint>
#include <vector>

namespace sml {
namespace synth {
namespace internal {

/// Every amplitude of the model, in logit units at difficulty 1 (the noise
/// terms are multiplied by the difficulty; the evidence is not). The
/// clustered terms (b), (c) and the 3D field of (d) are also multiplied by
/// Synth_options::confusion.
struct Classifier_model
{
  double evidence = 2.5;             ///< added to the logit of the true class
  double temperature = 1.0;          ///< softmax(logits / temperature)
  // (a) independent per pixel, per class
  double pixel_sigma = 1.5;
  // (b) confusion blobs in image space, per view and class: two octaves of value noise
  double blob_sigma = 0.8;
  double blob_wavelength = 0.25;     ///< of the first octave, as a fraction of the image width
  // (d) shared by all views: a smooth 3D field per class, and independent per-facet noise
  double field_sigma = 0.7;
  double field_wavelength = 4.0;     ///< metres
  double facet_sigma = 1.2;
  // (c) class-specific confusions, each modulated by a smooth 3D mask in [0, 1]
  double other_vertical_as_wall = 2.0;  ///< vertical faces of "other" (fountain, car doors) read as wall
  double shaded_ground_as_vegetation = 2.2; ///< ground under tree crowns read as vegetation
  double roof_as_ground = 1.8;          ///< upward faces of "other" (car roofs) read as ground
  double wall_base_as_other = 1.2;      ///< the lowest 1.5 m of walls (shop fronts, doors) read as other
  double mask_wavelength = 3.0;         ///< metres
  // failure preset (not scaled by the difficulty: it defines the case)
  double failure_ground_evidence = 0.1; ///< fraction of the evidence left to ground
  double failure_ground_bias = -1.0;    ///< added to the ground logit of every face
  double failure_ground_as_other = 1.6;
  double failure_ground_as_wall = 0.9;
};

/// The per-face logits shared by all views (face-major, num_synth_classes each).
std::vector<float> compute_face_logits(const Mesh& mesh, const std::vector<int>& labels,
                                       const std::vector<Shade_disc>& shades, const Synth_options& options,
                                       const Classifier_model& model);

/// The likelihoods of one view: softmax of the face logits plus the image
/// noise, for every pixel (background pixels get the image noise only).
Likelihood_image draw_view_likelihoods(const Face_id_buffer& visibility, const std::vector<float>& face_logits,
                                       std::size_t view_index, const Synth_options& options,
                                       const Classifier_model& model);

} // namespace internal
} // namespace synth
} // namespace sml

#endif // SML_SYNTH_CLASSIFIER_MODEL_H
