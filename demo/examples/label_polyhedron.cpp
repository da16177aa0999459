// SPDX-License-Identifier: GPL-3.0-or-later
// Example: label the faces of a CGAL::Polyhedron_3 with the CGAL-style API.
//
//   label_polyhedron SCENE_FOLDER
//
// The scene's mesh is copied into a Polyhedron_3 (as a user's own mesh would
// be), its faces get ids (Polyhedron_items_with_id_3, so the face index map is
// the ids), and sml::label_faces writes each label into a std::map-backed
// face property map. The weights are given as sml named parameters, chained
// with CGAL's. Prints the label histogram and the energy.
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>

#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polyhedron_items_with_id_3.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/graph_traits_Polyhedron_3.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/properties_Polyhedron_3.h>
#include <boost/property_map/property_map.hpp>

#include <cstdio>
#include <map>

using Polyhedron = CGAL::Polyhedron_3<sml::Kernel, CGAL::Polyhedron_items_with_id_3>;
using face_descriptor = boost::graph_traits<Polyhedron>::face_descriptor;

int main(int argc, char** argv)
{
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE_FOLDER\n", argv[0]);
    return 2;
  }
  const sml::Scene scene = sml::read_scene(argv[1]);
  Polyhedron poly;
  CGAL::copy_face_graph(scene.mesh, poly);
  CGAL::set_halfedgeds_items_id(poly); // face ids 0..F-1 in face order

  std::map<face_descriptor, int> labels;
  namespace sp = sml::parameters;
  const sml::Labeling_report report = sml::label_faces(
    poly, scene.views, scene.classes, boost::make_assoc_property_map(labels),
    sp::prior(sml::Prior_kind::local, sp::mu1(0.2)).face_index_map(get(CGAL::face_index, poly)));

  std::vector<std::size_t> count(scene.classes.size(), 0);
  for (face_descriptor f : faces(poly)) ++count[labels[f]];
  for (std::size_t c = 0; c < count.size(); ++c)
    std::printf("%-12s %zu faces\n", scene.classes[c].name.c_str(), count[c]);
  std::printf("energy %.6g (data %.6g, prior %.6g, smooth %.6g)\n", report.total_energy, report.data_energy,
              report.prior_energy, report.smooth_energy);
  return labels.size() == num_faces(poly) ? 0 : 1;
}
