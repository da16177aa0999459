// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SYNTH_PATCH_MESH_H
#define SML_SYNTH_PATCH_MESH_H

// The synthetic geometry as parametric patches (planes, height fields,
// cylinders, discs, blobs), each tessellated as a regular grid at one density
// for the whole scene so that the mesh has the requested number of faces.

#include <sml/mesh.h>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace sml {
namespace synth {
namespace internal {

/// A surface p(u, v), (u, v) in [0, 1]^2, oriented so that dp/du x dp/dv
/// points out of the object (its visible side).
struct Patch
{
  std::function<Eigen::Vector3d(double, double)> at;
  /// Approximate lengths of the u and v parameter lines (metres), for the grid aspect.
  double length_u = 1.0;
  double length_v = 1.0;
  /// u = 0 and u = 1 are the same line (cylinders, spheres): no detail taper there.
  bool periodic_u = false;
  /// All points at v = 0 (resp. v = 1) coincide: the first (last) row is a fan.
  bool pole_v0 = false;
  bool pole_v1 = false;
  int label = 0;
  /// Multiplier of the scene's surface detail amplitude.
  double detail = 1.0;
};

struct Tessellation_options
{
  std::size_t target_faces = 200000;
  /// Amplitude (metres) and wavelength of the displacement along the normal.
  double detail_amplitude = 0.015;
  double detail_wavelength = 0.35;
  std::uint64_t detail_key = 0;
};

/// The grid resolution of a patch for a target triangle edge length.
struct Grid_size
{
  int nu = 1;
  int nv = 1;
};

Grid_size grid_size(const Patch& patch, double edge);
std::size_t grid_faces(const Patch& patch, const Grid_size& grid);

/// Tessellates the patches into one mesh (patch after patch, row after row),
/// choosing one edge length for all so that the face count is as close as
/// possible to `options.target_faces`. Writes the class of every face to `labels`.
Mesh tessellate_patches(const std::vector<Patch>& patches, const Tessellation_options& options,
                        std::vector<int>& labels);

// Builders of the common primitives, all with outward orientation.

/// A parallelogram o + u a + v b; a x b is its outward side.
Patch make_quad(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int label);

/// The four sides and the top of a box standing on z = z0, rotated by `yaw`
/// around the vertical axis through `center`. No bottom (never seen).
void add_box(std::vector<Patch>& patches, const Eigen::Vector2d& center, double yaw, double half_x,
             double half_y, double z0, double z1, int label, int top_label);

/// The side of a vertical cylinder; `inward` flips it (the inside of a basin).
/// `flutes`, `flute_depth`: radial modulation r (1 + depth cos(flutes theta)).
Patch make_cylinder(const Eigen::Vector2d& center, double radius, double z0, double z1, int label,
                    bool inward = false, int flutes = 0, double flute_depth = 0.0);

/// A horizontal annulus (inner_radius = 0: a disc) at height z, facing up or down.
Patch make_disc(const Eigen::Vector2d& center, double radius, double inner_radius, double z, bool up, int label);

/// A closed blob: an ellipsoid of semi-axes `radii` around `center`, its radius
/// modulated by smooth noise of relative amplitude `bumpiness` (tree crowns, hedges).
Patch make_blob(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, double bumpiness,
                std::uint64_t key, int label);

} // namespace internal
} // namespace synth
} // namespace sml

#endif // SML_SYNTH_PATCH_MESH_H
