// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/visibility.h>

#include "visibility/backends.h"

#include <sml/internal/object_pool.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sml {

struct Visibility_context::Aabb_tree_holder
{
  internal::Aabb_tree tree;
};

struct Visibility_context::Face_blocks_holder
{
  internal::Face_blocks blocks;
};

// The rasterizer's working memory, one per render in flight (object_pool.h).
struct Visibility_context::Scratch_pool : internal::Object_pool<internal::Raster_scratch>
{
};

namespace {

// The vertices that at least one face uses, ascending: the others (unused
// vertices of the file, however far) play no part in any view.
std::vector<std::uint32_t> used_vertices_of(const Triangle_arrays& tris)
{
  std::vector<std::uint8_t> used(tris.points.size(), 0);
  for (const auto& t : tris.triangles)
    for (const std::uint32_t v : t) used[v] = 1;
  std::vector<std::uint32_t> out;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) out.push_back(std::uint32_t(v));
  return out;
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
  for (const double p : camera.params)
    if (!std::isfinite(p)) throw std::invalid_argument("Visibility_context::render: camera parameter not finite");
  if (const std::string problem = camera_params_problem(camera.model, camera.params); !problem.empty())
    throw std::invalid_argument("Visibility_context::render: camera " + std::to_string(camera.id) + ": " + problem);
}

} // namespace

Visibility_context::Visibility_context(const Triangle_arrays& triangles)
  : m_triangles(&triangles), m_scratch(std::make_unique<Scratch_pool>())
{
  if (triangles.num_faces() > std::size_t(INT32_MAX))
    throw std::invalid_argument("Visibility_context: more faces than 32-bit face IDs can hold");
  m_used_vertices = used_vertices_of(triangles);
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

const Visibility_context::Face_blocks_holder* Visibility_context::face_blocks() const
{
  if (m_block_requests.fetch_add(1, std::memory_order_relaxed) < 8) return nullptr;
  std::call_once(m_blocks_once, [this] {
    auto holder = std::make_unique<Face_blocks_holder>();
    holder->blocks = internal::make_face_blocks(*m_triangles);
    m_blocks = std::move(holder);
    m_blocks_ready.store(m_blocks.get(), std::memory_order_release);
  });
  return m_blocks.get();
}

double Visibility_context::near_plane_of_view(const Pose& pose) const
{
  // Depth alone: the third row of R. The minimum is exact whatever the split
  // into ranges, so the near plane does not depend on the number of threads.
  const Eigen::RowVector3d axis = pose.R.row(2);
  const double tz = pose.t.z();
  const std::vector<Eigen::Vector3d>& points = m_triangles->points;
  // Once the blocks are built, only those whose box may hold a nearer vertex
  // are scanned: the same minimum (face_blocks.h).
  const Face_blocks_holder* built = m_blocks_ready.load(std::memory_order_acquire);
  const double z_min =
    built != nullptr
      ? internal::smallest_positive_depth(built->blocks, *m_triangles, axis, tz)
      : tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, m_used_vertices.size(), 1 << 14), std::numeric_limits<double>::infinity(),
          [&](const tbb::blocked_range<std::size_t>& r, double z) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
              const double d = axis.dot(points[m_used_vertices[i]]) + tz;
              if (d > 0.0 && d < z) z = d;
            }
            return z;
          },
          [](double a, double b) { return std::min(a, b); });
  if (!(z_min < std::numeric_limits<double>::infinity())) return 0.0;
  return std::max({std::ldexp(z_min, -20), std::ldexp(pose.t.norm(), -40),
                   double(std::numeric_limits<float>::min())});
}

Face_id_buffer Visibility_context::render(const Camera& camera, const Pose& pose,
                                          const Visibility_options& options) const
{
  check_camera(camera);
  Face_id_buffer buffer = internal::make_background_buffer(camera);
  if (buffer.face.empty() || m_triangles->num_faces() == 0) return buffer;
  const double near_z = near_plane_of_view(pose);
  if (!(near_z > 0.0)) return buffer; // every vertex is behind the camera: so is every face
  const internal::View_frustum frustum = internal::make_view_frustum(camera, near_z);
  if (options.backend == Visibility_backend::ray_cast) {
    internal::ray_cast(aabb_tree().tree, *m_triangles, camera, pose, options, buffer);
    if (options.record_subpixel_faces)
      internal::record_subpixel_faces(*m_triangles, camera, pose, frustum, options, {}, buffer);
    return buffer;
  }
  const Face_blocks_holder* holder = options.cull_by_blocks ? face_blocks() : nullptr;
  const internal::Face_blocks* blocks = holder != nullptr ? &holder->blocks : nullptr;
  std::unique_ptr<internal::Raster_scratch> scratch =
    m_scratch->take([] { return std::make_unique<internal::Raster_scratch>(); });
  try {
    internal::rasterize(*m_triangles, camera, pose, frustum, options, blocks, buffer, *scratch);
    if (options.record_subpixel_faces)  // only the faces looked at can be sub-pixel faces
      internal::record_subpixel_faces(*m_triangles, camera, pose, frustum, options, scratch->culled, buffer,
                                      &scratch->live);
  } catch (...) {
    m_scratch->give(std::move(scratch));
    throw;
  }
  m_scratch->give(std::move(scratch));
  return buffer;
}

} // namespace sml
