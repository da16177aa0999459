// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_LABEL_PICTURES_H
#define SML_INTERNAL_LABEL_PICTURES_H

// Internal (sml_evaluation, and the sml program): the pictures of labelings.
// One colour convention for every picture the project draws (the evaluator's
// panels, `sml render`, `sml label --overlays`): class colours of classes.txt,
// background black, a face labeled -1 grey; and their atomic PNG writer. Not
// installed (CMakeLists.txt): no installed header holds an OpenCV type.

#include <sml/camera.h>
#include <sml/io/likelihood_io.h>
#include <sml/mesh.h>
#include <sml/visibility.h>

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace sml {
namespace internal {

// Colours of the pictures, BGR (OpenCV's order).
inline const cv::Vec3b picture_black(0, 0, 0);
inline const cv::Vec3b unlabeled_grey(128, 128, 128); ///< a face labeled -1
inline const cv::Vec3b void_grey(96, 96, 96);         ///< a pixel with no class to compare with
inline const cv::Vec3b correct_green(0, 200, 0);
inline const cv::Vec3b wrong_red(0, 0, 230);

/// The class colours (RGB, classes.txt order) in OpenCV's BGR order.
std::vector<cv::Vec3b> class_colours_bgr(const std::vector<std::array<std::uint8_t, 3>>& rgb);

/// Draws the labeled mesh as seen in `faces` into `out` (`faces.width` x
/// `faces.height`, CV_8UC3, may be a region of a larger picture): each pixel
/// the colour of its face's class, scaled by a Lambert factor
/// `0.3 + 0.7 |n . d|` (n the face normal, d the direction from the camera
/// centre to the face centroid; absolute value because reconstructed meshes are
/// not consistently oriented) so that shapes read; background black.
/// Flat shading computed per pixel from the triangle, so no per-face array of
/// the whole mesh is allocated for one picture.
/// \param labels one label per face, in [-1, C)
/// \param colours class colours, BGR (class_colours_bgr)
void draw_labeled_view(const Face_id_buffer& faces, const Triangle_arrays& triangles, const Pose& pose,
                       const std::vector<int>& labels, const std::vector<cv::Vec3b>& colours, cv::Mat& out);

/// The overlay of one view, `3 * width` x `height`, BGR: the colour of the
/// likelihood argmax (black where unknown) | the labeled mesh rendered
/// (draw_labeled_view) | the difference: red where both give a class and they
/// disagree, the class colour at a third of its brightness where they agree,
/// grey where the mesh is seen but the likelihoods are unknown, black elsewhere.
/// \param faces rendered at the likelihood image's resolution
void draw_view_overlay(const Likelihood_image& likelihoods, const Face_id_buffer& faces,
                       const Triangle_arrays& triangles, const Pose& pose, const std::vector<int>& labels,
                       const std::vector<cv::Vec3b>& colours, cv::Mat& panels);

/// Writes `picture` as a PNG through a temporary file renamed into place,
/// creating the parent folder.
/// \throws Output_error if the folder or the file cannot be written
void write_picture_png(const std::filesystem::path& path, const cv::Mat& picture);

} // namespace internal
} // namespace sml

#endif // SML_INTERNAL_LABEL_PICTURES_H
