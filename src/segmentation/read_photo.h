// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SRC_SEGMENTATION_READ_PHOTO_H
#define SML_SRC_SEGMENTATION_READ_PHOTO_H

// Private to sml_segmentation (OpenCV types): reading a photo.

#include <opencv2/core.hpp>

#include <filesystem>

namespace sml::internal {

/// An 8-bit BGR image read by cv::imread, EXIF orientation ignored (COLMAP's
/// cameras describe the pixels as stored). Grey images become 3 channels,
/// 16-bit ones 8-bit.
/// \throws Input_error naming `path` when it is missing or cannot be decoded
cv::Mat read_photo_bgr(const std::filesystem::path& path);

} // namespace sml::internal

#endif // SML_SRC_SEGMENTATION_READ_PHOTO_H
