// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_COLMAP_BINARY_H
#define SML_IO_COLMAP_BINARY_H

/// \file colmap_binary.h
/// COLMAP binary models (cameras.bin, images.bin) and the choice between the
/// text and the binary model of a sparse folder.
///
/// The layout is COLMAP's, little endian:
/// - cameras.bin: `uint64 num_cameras`, then per camera `int32 camera_id`,
///   `int32 model_id`, `uint64 width`, `uint64 height`, `double params[]`
///   (as many as the model has);
/// - images.bin: `uint64 num_images`, then per image `int32 image_id`,
///   `double qw qx qy qz tx ty tz`, `int32 camera_id`, the NUL-terminated name,
///   `uint64 num_points2D`, and `num_points2D` times `(double x, double y, int64 point3D_id)`.
///
/// Model ids (COLMAP's): 0 SIMPLE_PINHOLE, 1 PINHOLE, 2 SIMPLE_RADIAL, 3 RADIAL,
/// 4 OPENCV, 5 OPENCV_FISHEYE, 6 FULL_OPENCV, 7 FOV, 8 SIMPLE_RADIAL_FISHEYE,
/// 9 RADIAL_FISHEYE, 10 THIN_PRISM_FISHEYE (the later ones COLMAP knows are
/// rejected with their id).

#include <sml/scene.h>

#include <filesystem>
#include <vector>

namespace sml {

/// Reads a COLMAP binary model. Views come in the order of images.bin; the 2D
/// points are skipped (sml does not use them).
/// \param cameras_bin path of cameras.bin
/// \param images_bin path of images.bin
/// \returns the views, each with its camera
/// \throws Input_error naming the file, the record (1-based) and the field that is wrong
std::vector<View> read_colmap_binary(const std::filesystem::path& cameras_bin, const std::filesystem::path& images_bin);

/// Writes cameras.bin and images.bin (atomically) for `views`, one camera per
/// distinct `view.camera.id`, no 2D points.
/// \param sparse_dir the folder, created if needed
/// \param views the views; views sharing a camera id must share the camera
/// \throws std::invalid_argument if two different cameras share an id
/// \throws Output_error if a file cannot be written
void write_colmap_binary(const std::filesystem::path& sparse_dir, const std::vector<View>& views);

/// Reads the model of a COLMAP sparse folder: cameras.txt + images.txt when
/// both exist, else cameras.bin + images.bin.
/// \param sparse_dir a folder holding one of the two models
/// \throws Input_error if neither model is complete, or for a malformed file
std::vector<View> read_colmap_model(const std::filesystem::path& sparse_dir);

} // namespace sml

#endif // SML_IO_COLMAP_BINARY_H
