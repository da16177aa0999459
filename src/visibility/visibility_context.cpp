// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/visibility.h>

#include "visibility/backends.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sml {

struct Visibility_context::Aabb_tree_holder
{
  internal::Aabb_tree tree;
};

namespace {

// Near plane: a tiny fraction of the scene's size. Nothing real is that close
// to a camera, and 1/z keeps its precision in double.
double near_plane_for(const Triangle_arrays& tris)
{
  if (tris.points.empty()) return 1e-9;
  Eigen::Vector3d lo = tris.points.front(), hi = lo;
  for (const Eigen::Vector3d& p : tris.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double diagonal = (hi - lo).norm();
  return diagonal > 0.0 ? 1e-6 * diagonal : 1e-9;
}

void check_camera(const Camera& camera)
{
  if (int(camera.params.size()) != camera_model_num_params(camera.model))
    throw std::invalid_argument(std::string("Visibility_context::render: camera model ") +
                                camera_model_name(camera.model) + " needs " +
                                std::to_string(camera_model_num_params(camera.model)) + " parameters, got " +
                                std::to_string(camera.params.size()));
  if (camera.width < 0 || camera.height < 0 || !(camera.fx() > 0.0) || !(camera.fy() > 0.0))
    throw std::invalid_argument("Visibility_context::render: camera with a negative size or a non-positive focal length");
}

} // namespace

Visibility_context::Visibility_context(const Triangle_arrays& triangles)
  : m_triangles(&triangles), m_near_plane(near_plane_for(triangles))
{
  if (triangles.num_faces() > std::size_t(INT32_MAX))
    throw std::invalid_argument("Visibility_context: more faces than 32-bit face IDs can hold");
}

Visibility_context::Visibility_context(Triangle_arrays&& triangles)
  : Visibility_context(std::make_unique<const Triangle_arrays>(std::move(triangles)))
{
}

Visibility_context::Visibility_context(const Mesh& mesh) : Visibility_context(make_triangle_arrays(mesh)) {}

Visibility_context::Visibility_context(std::unique_ptr<const Triangle_arrays> triangles)
  : Visibility_context(*triangles)
{
  m_own_triangles = std::move(triangles);
}

Visibility_context::~Visibility_context() = default;

const Visibility_context::Aabb_tree_holder& Visibility_context::aabb_tree() const
{
  std::call_once(m_tree_once, [this] {
    auto holder = std::make_unique<Aabb_tree_holder>();
    internal::build_aabb_tree(*m_triangles, holder->tree);
    m_tree = std::move(holder);
  });
  return *m_tree;
}

Face_id_buffer Visibility_context::render(const Camera& camera, const Pose& pose,
                                          const Visibility_options& options) const
{
  check_camera(camera);
  Face_id_buffer buffer = internal::make_background_buffer(camera);
  if (buffer.face.empty() || m_triangles->num_faces() == 0) return buffer;
  const internal::View_frustum frustum = internal::make_view_frustum(camera, m_near_plane);
  std::vector<std::uint8_t> culled;
  if (options.backend == Visibility_backend::ray_cast)
    internal::ray_cast(aabb_tree().tree, *m_triangles, camera, pose, options, buffer);
  else
    internal::rasterize(*m_triangles, camera, pose, frustum, options, buffer, culled);
  if (options.record_subpixel_faces)
    internal::record_subpixel_faces(*m_triangles, camera, pose, frustum, options, culled, buffer);
  return buffer;
}

} // namespace sml
