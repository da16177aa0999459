// SPDX-License-Identifier: GPL-3.0-or-later
// Face labels to points: the nearest facet by a CGAL AABB tree, points in parallel (TBB).
#include <sml/io/point_label_transfer.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sml {

double mean_edge_length(const Mesh& mesh)
{
  double sum = 0;
  std::size_t n = 0;
  for (const auto e : mesh.edges()) {
    sum += std::sqrt(CGAL::squared_distance(mesh.point(mesh.vertex(e, 0)), mesh.point(mesh.vertex(e, 1))));
    ++n;
  }
  return n == 0 ? 0.0 : sum / double(n);
}

Point_labels transfer_face_labels_to_points(const Mesh& mesh, const std::vector<int>& face_labels,
                                            const std::vector<Eigen::Vector3d>& points, double max_distance)
{
  if (face_labels.size() != mesh.number_of_faces())
    throw std::invalid_argument("transfer_face_labels_to_points: one label per face expected");
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

  Point_labels out;
  out.labels.assign(points.size(), -1);
  out.faces.assign(points.size(), -1);
  out.distances.assign(points.size(), std::numeric_limits<double>::infinity());

  // Zero-area facets are left out of the tree: they lie on their neighbours'
  // edges, and CGAL's closest-point construction is not meant for them.
  std::vector<face_descriptor> faces;
  faces.reserve(mesh.number_of_faces());
  for (const face_descriptor f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    const Point_3& a = mesh.point(mesh.source(h));
    const Point_3& b = mesh.point(mesh.target(h));
    const Point_3& c = mesh.point(mesh.target(mesh.next(h)));
    if (!CGAL::collinear(a, b, c)) faces.push_back(f);
  }
  if (faces.empty() || points.empty()) return out;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Tree tree(faces.begin(), faces.end(), mesh);
  tree.build();
  tree.accelerate_distance_queries();  // built here, before the threads query it
  const auto t1 = Clock::now();

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const Point_3 q(points[i].x(), points[i].y(), points[i].z());
                        const auto hit = tree.closest_point_and_primitive(q);
                        const int f = int(hit.second.idx());
                        const double d = std::sqrt(CGAL::squared_distance(q, hit.first));
                        out.faces[i] = f;
                        out.distances[i] = d;
                        if (d <= max_distance) out.labels[i] = face_labels[std::size_t(f)];
                      }
                    });
  out.build_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.query_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  for (std::size_t i = 0; i < points.size(); ++i)
    if (out.distances[i] <= max_distance) ++out.within_distance;
  return out;
}

} // namespace sml
