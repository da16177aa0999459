// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_FACE_BLOCKS_H
#define SML_VISIBILITY_FACE_BLOCKS_H

/// \file face_blocks.h
/// Faces grouped into small spatial blocks with their bounding boxes, so that
/// a view skips, block by block, the faces that lie wholly outside its
/// frustum: the rasterizer's cost per view then follows what the view may see,
/// not the size of the mesh (a city mesh seen by thousands of photos, each of
/// a street).

#include <sml/camera.h>
#include <sml/mesh.h>

#include "visibility/view_frustum.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace sml {
namespace internal {

/// Faces in blocks of at most `block_size` faces that are near in space: the
/// faces ordered by the cell of their centroid in a grid over the centroids'
/// bounding box (cells in Morton order, the faces of a cell in ascending
/// order, so the blocks depend on the mesh alone), then cut into consecutive
/// runs.
struct Face_blocks
{
  static constexpr std::size_t block_size = 256;

  std::vector<std::uint32_t> faces;       ///< every face once, block by block
  std::vector<std::uint32_t> offsets;     ///< block b is faces[offsets[b], offsets[b + 1])
  std::vector<Eigen::AlignedBox3d> boxes; ///< of the vertices of block b's faces

  std::size_t num_blocks() const { return boxes.size(); }
};

/// The blocks of `tris` (empty for a mesh without faces).
Face_blocks make_face_blocks(const Triangle_arrays& tris);

/// The faces of the blocks that are not outside `frustum`, in ascending
/// order, into `live`; `culled` (resized to every face) flags the others with
/// 1 and the live ones with 0.
void faces_of_live_blocks(const Face_blocks& blocks, std::size_t num_faces, const Pose& pose,
                          const View_frustum& frustum, std::vector<std::uint32_t>& live,
                          std::vector<std::uint8_t>& culled);

/// The smallest positive `axis . p + tz` over the vertices of the faces of
/// `tris` (+infinity when there is none): the very value a scan of every
/// used vertex computes, each candidate with that expression, found by
/// scanning only the blocks whose box may hold a smaller one than the best
/// found so far.
double smallest_positive_depth(const Face_blocks& blocks, const Triangle_arrays& tris, const Eigen::RowVector3d& axis,
                               double tz);

} // namespace internal
} // namespace sml

#endif // SML_VISIBILITY_FACE_BLOCKS_H
