// SPDX-License-Identifier: GPL-3.0-or-later
// The entry points of label_faces.h, on the one pipeline (run_labeling.cpp).
#include <sml/label_faces.h>

#include <sml/internal/run_labeling.h>
#include <sml/mrf/mesh_potts_graph.h>

#include <stdexcept>

namespace sml {

Face_geometry compute_face_geometry(const Triangle_arrays& triangles,
                                    std::vector<std::array<std::uint32_t, 2>> adjacency,
                                    const std::vector<Eigen::Vector3d>* normals)
{
  Face_geometry g;
  g.normals = normals ? *normals : compute_face_normals(triangles);
  if (g.normals.size() != triangles.num_faces())
    throw std::invalid_argument("face geometry: " + std::to_string(g.normals.size()) + " face normals for " +
                                std::to_string(triangles.num_faces()) + " faces");
  g.centroids = compute_face_centroids(triangles);
  g.areas = compute_face_areas(triangles);
  g.adjacency = std::move(adjacency);
  return g;
}

Face_geometry compute_face_geometry(const Mesh& mesh, const Triangle_arrays& triangles)
{
  return compute_face_geometry(triangles, mesh_face_adjacency(mesh));
}

std::vector<int> label_from_data_costs(const Face_geometry& geometry, const std::vector<float>& data_costs,
                                       const std::vector<Class_info>& classes, const Labeling_options& options,
                                       Labeling_report& report, const std::vector<int>& gt_faces,
                                       const std::vector<int>& fixed_labels)
{
  internal::Labeling_input in;
  in.geometry = &geometry;
  in.data_costs = &data_costs;
  in.classes = &classes;
  in.ground_truth = &gt_faces;
  in.fixed_labels = &fixed_labels;
  Scene_labeling result = internal::run_labeling(in, options);
  // What the caller's own data term put into the report stays.
  result.report.views = std::move(report.views);
  result.report.unseen_faces = report.unseen_faces;
  result.report.data_seconds = report.data_seconds;
  result.report.graph_seconds = report.graph_seconds;
  report = std::move(result.report);
  return std::move(result.labels);
}

Scene_labeling label_views(const Mesh& mesh, const std::vector<View>& views, const std::vector<Class_info>& classes,
                           const Labeling_options& options, const std::vector<int>& gt_faces,
                           const std::vector<int>& fixed_labels)
{
  const Triangle_arrays triangles = make_triangle_arrays(mesh);
  internal::Labeling_input in;
  in.triangles = &triangles;
  in.adjacency = [&mesh] { return mesh_face_adjacency(mesh); };
  in.views = &views;
  in.classes = &classes;
  in.ground_truth = &gt_faces;
  in.fixed_labels = &fixed_labels;
  return internal::run_labeling(in, options);
}

} // namespace sml
