// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_COLMAP_CAMERAS_H
#define SML_IO_COLMAP_CAMERAS_H

// What the COLMAP text and binary writers share: the output folder, and the
// distinct cameras of the views.

#include <sml/scene.h>

#include <filesystem>
#include <map>
#include <vector>

namespace sml {
namespace internal {

/// Creates `sparse_dir` (and its parents).
/// \throws Output_error when it cannot be created.
void make_sparse_dir(const std::filesystem::path& sparse_dir);

/// The cameras of `views` by id, each once, in id order.
/// \throws std::invalid_argument (naming `who`) when two different cameras share an id.
std::map<int, const Camera*> distinct_cameras(const std::vector<View>& views, const char* who);

/// The norm of the quaternion (qw, qx, qy, qz) = q[0..3], without overflow or
/// underflow for any finite q (1e300 * (1, 0, 0, 0) is a rotation like any
/// other): the components are scaled by the largest first.
double quaternion_norm(const double* q);

} // namespace internal
} // namespace sml

#endif // SML_IO_COLMAP_CAMERAS_H
