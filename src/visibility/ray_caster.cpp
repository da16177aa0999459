// SPDX-License-Identifier: GPL-3.0-or-later
// The exact visibility backend: the ray through each pixel centre, lens
// distortion inverted exactly by Camera::ray, against a CGAL AABB tree.
#include "visibility/backends.h"

#include <boost/iterator/counting_iterator.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sml {
namespace internal {

void build_aabb_tree(const Triangle_arrays& triangles, Aabb_tree& tree)
{
  const auto num_faces = static_cast<std::uint32_t>(triangles.num_faces());
  tree.insert(boost::counting_iterator<std::uint32_t>(0), boost::counting_iterator<std::uint32_t>(num_faces),
              Triangle_of_face_map{&triangles}, First_vertex_of_face_map{&triangles});
  tree.build();
}

void ray_cast(const Aabb_tree& tree, const Triangle_arrays& tris, const Camera& camera, const Pose& pose,
              const Visibility_options& options, Face_id_buffer& buffer)
{
  const Eigen::Vector3d eye = pose.center();
  const Eigen::Matrix3d to_world = pose.R.transpose();
  const Point_3 origin(eye.x(), eye.y(), eye.z());
  const auto skip_back_face = [&](std::uint32_t f) { return is_back_face(tris, f, eye); };
  const int width = buffer.width;

  // Each row writes its own pixels only: deterministic in any schedule.
  tbb::parallel_for(tbb::blocked_range<int>(0, buffer.height), [&](const tbb::blocked_range<int>& rows) {
    for (int r = rows.begin(); r != rows.end(); ++r) {
      for (int c = 0; c < width; ++c) {
        const Eigen::Vector3d d_cam = camera.ray(Eigen::Vector2d(c + 0.5, r + 0.5));
        // A fisheye or FOV pixel at or beyond 90 degrees from the axis: no
        // point in front of the camera projects there (nor does the rasterizer draw it).
        if (!(d_cam.z() > 0.0)) continue;
        const Eigen::Vector3d d = to_world * d_cam;
        const Kernel::Ray_3 ray(origin, Vector_3(d.x(), d.y(), d.z()));
        const auto hit = options.cull_back_faces ? tree.first_intersection(ray, skip_back_face)
                                                 : tree.first_intersection(ray);
        if (!hit) continue;
        Point_3 p;
        if (const Point_3* point = boost::get<Point_3>(&hit->first)) {
          p = *point;
        } else { // the ray lies in the face's plane: the nearer end of the overlap
          const Kernel::Segment_3& s = boost::get<Kernel::Segment_3>(hit->first);
          p = CGAL::squared_distance(origin, s.source()) <= CGAL::squared_distance(origin, s.target()) ? s.source()
                                                                                                       : s.target();
        }
        const double z = pose.to_camera(Eigen::Vector3d(p.x(), p.y(), p.z())).z();
        const std::size_t i = std::size_t(r) * width + c;
        buffer.face[i] = std::int32_t(hit->second);
        buffer.depth[i] = float(z);
      }
    }
  });
}

} // namespace internal
} // namespace sml
