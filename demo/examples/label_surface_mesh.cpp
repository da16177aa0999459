// SPDX-License-Identifier: GPL-3.0-or-later
// Example: label a CGAL::Surface_mesh with the CGAL-style API, then relabel it
// from data costs of your own.
//
//   label_surface_mesh SCENE_FOLDER
//
// 1. sml::label_faces: the paper's method, the result in a "f:label" face
//    property map, the gravity prior chosen by a named parameter.
// 2. The building blocks: the data term (face_graph_class_evidence), a cost
//    table edited by the user (here: faces whose normal points up favour
//    class 0), and label_faces_from_costs, the MRF on those unaries.
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>

#include <cstdio>

int main(int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE_FOLDER\n", argv[0]);
    return 2;
  }
  sml::Scene scene = sml::read_scene(argv[1]);
  sml::Mesh& mesh = scene.mesh;
  auto label = mesh.add_property_map<sml::face_descriptor, int>("f:label", -1).first;
  namespace sp = sml::parameters;

  const sml::Labeling_report r1 =
    sml::label_faces(mesh, scene.views, scene.classes, label, sp::prior(sml::Prior_kind::gravity, sp::threads(2)));
  std::printf("gravity prior: energy %.6g, %zu faces unseen\n", r1.total_energy, r1.unseen_faces);

  const sml::Class_evidence evidence = sml::face_graph_class_evidence(mesh, scene.views, scene.classes);
  std::vector<float> costs = sml::data_costs(evidence);
  const std::vector<Eigen::Vector3d> normals = sml::compute_face_normals(sml::make_triangle_arrays(mesh));
  const std::size_t C = scene.classes.size();
  for (std::size_t f = 0; f < normals.size(); ++f)
    if (normals[f].z() > 0.9) costs[f * C] *= 0.5f; // the user's own knowledge
  const sml::Labeling_report r2 = sml::label_faces_from_costs(mesh, costs, scene.classes, label, sp::prior(sml::Prior_kind::none));
  std::size_t changed = 0, faces = 0;
  for (sml::face_descriptor f : mesh.faces()) {
    ++faces;
    changed += label[f] != 0;
  }
  std::printf("own unaries: energy %.6g, %zu of %zu faces not class 0\n", r2.total_energy, changed, faces);
  return 0;
}
