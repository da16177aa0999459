// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SYNTH_SCENE_LAYOUT_H
#define SML_SYNTH_SCENE_LAYOUT_H

// The objects of each preset as patches, the places under tree crowns (the
// classifier's shadow confusion), and where the cameras stand and look.

#include <sml/synth/synthesize.h>

#include "synth/patch_mesh.h"

#include <Eigen/Core>

#include <vector>

namespace sml {
namespace synth {
namespace internal {

struct Shade_disc
{
  Eigen::Vector2d center;
  double radius;
};

struct Camera_spot
{
  Eigen::Vector3d position;
  Eigen::Vector3d target;
  bool drone = false;
};

struct Scene_layout
{
  std::vector<Patch> patches;
  std::vector<Shade_disc> shades;
  std::vector<Camera_spot> cameras;
};

/// The layout of `options.preset`, randomised by `options.seed`, with
/// `options.views` camera spots.
Scene_layout make_scene_layout(const Synth_options& options);

} // namespace internal
} // namespace synth
} // namespace sml

#endif // SML_SYNTH_SCENE_LAYOUT_H
