// SPDX-License-Identifier: GPL-3.0-or-later
// The CGAL property-map API on Surface_mesh and Polyhedron_3: same labels as
// the pipeline, named parameters honoured, own unaries, thread independence.
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>

#include "io/io_test_util.h"

#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polyhedron_items_with_id_3.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/graph_traits_Polyhedron_3.h>
#include <boost/property_map/property_map.hpp>

#include <gtest/gtest.h>

#include <map>

using namespace sml;
namespace sp = sml::parameters;

namespace {

using Polyhedron = CGAL::Polyhedron_3<Kernel>;
using Poly_face = boost::graph_traits<Polyhedron>::face_descriptor;

Polyhedron to_polyhedron(const Mesh& mesh)
{
  Polyhedron p;
  CGAL::copy_face_graph(mesh, p);
  return p;
}

} // namespace

TEST(Face_graph_labeling, SurfaceMeshGivesThePipelineLabels)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  const Scene_labeling expected = label_scene(scene);
  Mesh mesh = scene.mesh;
  auto map = mesh.add_property_map<face_descriptor, int>("f:label", -1).first;
  const Labeling_report r = sml::label_faces(mesh, scene.views, scene.classes, map, sp::default_values());
  for (face_descriptor f : mesh.faces()) EXPECT_EQ(map[f], expected.labels[f.idx()]);
  EXPECT_NEAR(r.total_energy, expected.report.total_energy, 1e-6 * std::abs(expected.report.total_energy));
  EXPECT_EQ(r.unseen_faces, expected.report.unseen_faces);
}

TEST(Face_graph_labeling, PolyhedronGivesTheSameLabelsAsSurfaceMesh)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  const Scene_labeling expected = label_scene(scene);
  const Polyhedron poly = to_polyhedron(scene.mesh);
  ASSERT_EQ(num_faces(poly), scene.mesh.number_of_faces());
  std::map<Poly_face, int> storage;
  const Labeling_report r =
    sml::label_faces(poly, scene.views, scene.classes, boost::make_assoc_property_map(storage), sp::threads(1));
  ASSERT_EQ(storage.size(), num_faces(poly));
  std::size_t i = 0; // copy_face_graph keeps the face order, and so does the default face index map
  for (Poly_face f : faces(poly)) EXPECT_EQ(storage[f], expected.labels[i++]);
  EXPECT_NEAR(r.total_energy, expected.report.total_energy, 1e-6 * std::abs(expected.report.total_energy));
}

TEST(Face_graph_labeling, NamedParametersReachTheOptions)
{
  Labeling_options base;
  base.local.azimuth_bins = 5;
  base.mu2 = 0.7;
  const auto np = sp::mu1(0.3, sp::mu3(2.5, sp::prior(Prior_kind::gravity, sp::cell_size(4.0, sp::labeling_options(base)))));
  const Labeling_options o = sml::internal::labeling_options_from(np.face_index_map(0)); // CGAL's chain after ours
  EXPECT_EQ(o.mu1, 0.3);
  EXPECT_EQ(o.mu2, 0.7); // from labeling_options
  EXPECT_EQ(o.mu3, 2.5);
  EXPECT_EQ(o.prior, Prior_kind::gravity);
  EXPECT_EQ(o.local.cell_size, 4.0);
  EXPECT_EQ(o.local.azimuth_bins, 5);
  EXPECT_EQ(sml::internal::labeling_options_from(sp::inclination_bins(3)).local.inclination_bins, 3);
  const Labeling_options d = sml::internal::labeling_options_from(sp::default_values());
  EXPECT_FALSE(d.mu1.has_value());
  EXPECT_EQ(d.prior, Prior_kind::local);

  const Scene scene = read_scene(sml_test::tiny_scene());
  Mesh mesh = scene.mesh;
  auto map = mesh.add_property_map<face_descriptor, int>("f:label", -1).first;
  const Labeling_report r = sml::label_faces(mesh, scene.views, scene.classes, map,
                                             sp::mu1(0.3, sp::prior(Prior_kind::none)));
  EXPECT_EQ(r.weights.mu1, 0.3);
  EXPECT_EQ(r.weights.mu3, 1.0);
  EXPECT_EQ(r.prior_energy, 0.0);
}

TEST(Face_graph_labeling, OwnUnariesAndOwnFaceIndexAndNormalMaps)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  const std::size_t F = scene.mesh.number_of_faces(), C = scene.classes.size();
  Polyhedron poly = to_polyhedron(scene.mesh);
  // A face index map of our own, in reverse order: costs are indexed through it.
  std::map<Poly_face, std::size_t> index;
  std::size_t i = 0;
  for (Poly_face f : faces(poly)) index[f] = F - 1 - i++;
  std::vector<float> costs(F * C, 5.0f);
  for (std::size_t f = 0; f < F; ++f) costs[f * C + (f < F / 2 ? 0 : 1)] = 0.0f;
  std::map<Poly_face, int> labels;
  const Labeling_report r = sml::label_faces_from_costs(
    poly, costs, scene.classes, boost::make_assoc_property_map(labels),
    sp::prior(Prior_kind::none, sp::mu2(0.0, sp::mu3(0.0))).face_index_map(boost::make_assoc_property_map(index)));
  for (Poly_face f : faces(poly)) EXPECT_EQ(labels[f], index[f] < F / 2 ? 0 : 1);
  EXPECT_EQ(r.total_energy, 0.0);

  // face_normal_map replaces the computed normals.
  std::map<Poly_face, Vector_3> normals;
  for (Poly_face f : faces(poly)) normals[f] = Vector_3(0, 0, index[f] % 2 ? 1 : -1);
  const auto np = CGAL::parameters::face_index_map(boost::make_assoc_property_map(index))
                    .face_normal_map(boost::make_assoc_property_map(normals));
  const Face_geometry g = face_graph_geometry(poly, face_graph_triangle_arrays(poly, np), np);
  for (std::size_t f = 0; f < F; ++f) EXPECT_EQ(g.normals[f], Eigen::Vector3d(0, 0, f % 2 ? 1 : -1));
  EXPECT_EQ(g.adjacency.size(), compute_face_geometry(scene.mesh, make_triangle_arrays(scene.mesh)).adjacency.size());
}

TEST(Face_graph_labeling, ThreadCountDoesNotChangeTheResult)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  Mesh a = scene.mesh, b = scene.mesh;
  auto la = a.add_property_map<face_descriptor, int>("f:label", -1).first;
  auto lb = b.add_property_map<face_descriptor, int>("f:label", -1).first;
  const auto ra = sml::label_faces(a, scene.views, scene.classes, la, sp::threads(1));
  const auto rb = sml::label_faces(b, scene.views, scene.classes, lb, sp::threads(2));
  for (face_descriptor f : a.faces()) EXPECT_EQ(la[f], lb[f]);
  EXPECT_EQ(ra.total_energy, rb.total_energy);
  const Class_evidence e1 = face_graph_class_evidence(a, scene.views, scene.classes);
  EXPECT_EQ(e1.num_faces(), a.number_of_faces());
}
