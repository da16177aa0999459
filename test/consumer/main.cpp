// SPDX-License-Identifier: GPL-3.0-or-later
// Consumer of the installed package: labels a scene folder through the
// CGAL-style API and checks that every face got a class.
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>

#include <cstdio>

int main(int argc, char** argv)
{
  if (argc != 2) return 2;
  sml::Scene scene = sml::read_scene(argv[1]);
  auto label = scene.mesh.add_property_map<sml::face_descriptor, int>("f:label", -1).first;
  const sml::Labeling_report r =
    sml::label_faces(scene.mesh, scene.views, scene.classes, label, sml::parameters::threads(1));
  for (sml::face_descriptor f : scene.mesh.faces())
    if (label[f] < 0 || label[f] >= scene.num_classes()) return 1;
  std::printf("sml_consumer: %zu faces labeled, energy %.6g\n", r.faces, r.total_energy);
  return 0;
}
