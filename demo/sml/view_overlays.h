// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_VIEW_OVERLAYS_H
#define SML_DEMO_VIEW_OVERLAYS_H

// sml label --overlays: one picture per view comparing the segmentation with
// the labeling (internal/label_pictures.h draws it).

#include <sml/scene.h>
#include <sml/visibility.h>

#include <filesystem>
#include <vector>

namespace sml::cli {

/// Writes `<out_dir>/overlays/<stem>.png` (likelihood argmax | labeled mesh
/// rendered | difference, 3 x the likelihood image's width) for every view that
/// has a likelihood file, one view at a time (a picture of a 12 MP view is
/// 36 MP), each file atomically.
/// \param labels one label per face of `scene.mesh`, in [-1, C)
/// \param visibility how the mesh is rendered (the options of the data term)
/// \returns the files written, in view order
std::vector<std::filesystem::path> write_view_overlays(const Scene& scene, const std::vector<int>& labels,
                                                       const Visibility_options& visibility,
                                                       const std::filesystem::path& out_dir);

} // namespace sml::cli

#endif // SML_DEMO_VIEW_OVERLAYS_H
