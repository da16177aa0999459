// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_H
#define SML_VISIBILITY_H

/// \file visibility.h
/// Which facet each pixel of a view sees: face-ID and depth buffers with exact
/// per-pixel occlusion, by rasterization (default) or by ray casting through a
/// CGAL AABB tree.

#include <sml/camera.h>
#include <sml/mesh.h>

#include <Eigen/Geometry>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace sml {

/// A facet that covers no pixel centre of the view but whose centroid is
/// visible there (not occluded): it is still recorded, with its projected area.
struct Subpixel_face
{
  std::uint32_t face;
  std::int32_t x, y;       ///< the pixel that contains the projected centroid
  float area;              ///< projected area, in pixels (< 1 typically)
};

/// Per-pixel face IDs (-1 = background) and camera-space depths (z along the
/// optical axis; +inf for background), row-major, `width * height`.
struct Face_id_buffer
{
  int width = 0;
  int height = 0;
  std::vector<std::int32_t> face;
  std::vector<float> depth;
  std::vector<Subpixel_face> subpixel_faces;

  std::int32_t at(int x, int y) const { return face[std::size_t(y) * width + x]; }
};

enum class Visibility_backend { rasterize, ray_cast };

struct Visibility_options
{
  Visibility_backend backend = Visibility_backend::rasterize;
  /// Drop facets whose front side faces away from the camera. Off by default:
  /// reconstructed meshes are not always consistently oriented.
  bool cull_back_faces = false;
  /// Record facets smaller than a pixel whose centroid is visible.
  bool record_subpixel_faces = true;
  /// Relative depth tolerance of the sub-pixel centroid test.
  double subpixel_depth_tolerance = 1e-3;
  /// Rasterizer: skip, without looking at them one by one, the faces of
  /// blocks of nearby faces (256) whose bounding box is wholly outside one
  /// side of the view's frustum, so that the cost of a view follows what it
  /// may see rather than the mesh's size. The context builds the blocks once,
  /// at its 9th render that asks for them (building costs about what 10 to
  /// 30 views save, so the first 8 look at every face). The buffers are the
  /// same bit for bit either way (tested), so it is not part of a visibility
  /// cache entry's key; false looks at every face (for tests and measurements).
  bool cull_by_blocks = true;
};

/// Whether a view may see anything of an axis-aligned box (world
/// coordinates): false only when the box is certainly invisible, that is when
/// its eight corners lie behind the camera (depth < 0) or all outside one
/// side of the view's frustum (beyond the rounding of camera coordinates),
/// the undistorted image grown by a margin of max(2, max(width, height) / 8)
/// pixels. Visibility_context::render clips
/// against the same kind of frustum with a margin of 2 pixels of the
/// resolution it renders at, so for a likelihood image of at least 16 pixels
/// on its longer side (any uniform scaling of the camera down to that) no
/// face inside a box this calls invisible can cover a pixel or be recorded as
/// a sub-pixel face. Used by the tile jobs (doc/scale_out.md) to skip views
/// that see none of a tile; fisheye and FOV cameras whose image reaches 90
/// degrees are bounded by their depth only.
bool box_may_be_visible(const Camera& camera, const Pose& pose, const Eigen::AlignedBox3d& box);

/// Precomputed geometry for visibility queries on one mesh, shared by all
/// views and threads (read-only after construction): the flat triangle arrays
/// and, built on first use of the ray-casting backend, a CGAL AABB tree over
/// them (one primitive per face index; no halfedge mesh is needed).
class Visibility_context
{
public:
  /// Over flat arrays, which must outlive the context (they are not copied).
  /// \throws std::invalid_argument for more faces than 32-bit face IDs hold
  explicit Visibility_context(const Triangle_arrays& triangles);
  /// Over flat arrays that the context keeps.
  explicit Visibility_context(Triangle_arrays&& triangles);
  /// Over a mesh: its flat arrays are made and kept by the context.
  explicit Visibility_context(const Mesh& mesh);
  ~Visibility_context();
  Visibility_context(const Visibility_context&) = delete;
  Visibility_context& operator=(const Visibility_context&) = delete;

  const Triangle_arrays& triangles() const { return *m_triangles; }

  /// Renders the face-ID buffer of the view (`camera` gives the resolution;
  /// scale it with Camera::scaled_to for a lower-resolution likelihood image).
  /// Pixel (c, r) is sampled at its centre (c + 0.5, r + 0.5); a centre on an
  /// edge shared by two faces belongs to exactly one (top-left rule); equally
  /// near faces resolve to the lower index. Each view clips geometry closer
  /// than its near plane, 2^-20 (about 1e-6) times the depth of the nearest
  /// vertex in front of the camera that a face uses (see near_plane_of_view):
  /// vertices no face uses and geometry far from the view do not change what
  /// a view sees. The rasterizer projects
  /// vertices with lens distortion and joins them with straight edges (an
  /// approximation under distortion); the ray caster is exact. The result does
  /// not depend on the number of threads. Thread-safe.
  /// \param camera intrinsics and resolution of the buffer
  /// \param pose world-to-camera transform of the view
  /// \param options backend, back-face culling, sub-pixel faces
  /// \returns the face-ID and depth buffers and the sub-pixel faces, in face order
  /// \throws std::invalid_argument if the camera's parameter count does not match its model
  Face_id_buffer render(const Camera& camera, const Pose& pose,
                        const Visibility_options& options = Visibility_options()) const;

  /// The camera-space depth below which `render` clips geometry for a view of
  /// pose `pose`: max(2^-20 z_min, 2^-40 |t|, FLT_MIN), where z_min is the
  /// smallest positive depth of a vertex used by a face (a face's depths are
  /// convex combinations of its vertices', so nothing in front of the camera is
  /// nearer than z_min but the parts of faces that reach behind it); the
  /// second term keeps it above the rounding of camera coordinates (about
  /// 1e-16 |t|), the third keeps 1/z finite in float. 0 when no used vertex is
  /// in front of the camera (the view sees nothing).
  double near_plane_of_view(const Pose& pose) const;

private:
  explicit Visibility_context(std::unique_ptr<const Triangle_arrays> triangles);
  struct Aabb_tree_holder;
  const Aabb_tree_holder& aabb_tree() const;
  struct Face_blocks_holder;
  /// The blocks from the 9th call on (built then, once), null before.
  const Face_blocks_holder* face_blocks() const;

  std::unique_ptr<const Triangle_arrays> m_own_triangles; ///< when made from a mesh
  const Triangle_arrays* m_triangles;
  std::vector<std::uint32_t> m_used_vertices; ///< vertices of at least one face, ascending
  mutable std::unique_ptr<Aabb_tree_holder> m_tree;
  mutable std::once_flag m_tree_once;
  mutable std::unique_ptr<Face_blocks_holder> m_blocks; ///< built at the 9th render asking for them
  mutable std::once_flag m_blocks_once;
  mutable std::atomic<std::uint64_t> m_block_requests{0};
  mutable std::atomic<const Face_blocks_holder*> m_blocks_ready{nullptr}; ///< set once they are built
  struct Scratch_pool;  ///< the rasterizer's working memory, kept from view to view
  std::unique_ptr<Scratch_pool> m_scratch;
};

} // namespace sml

#endif // SML_VISIBILITY_H
