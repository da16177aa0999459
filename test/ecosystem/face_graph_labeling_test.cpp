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

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_face_graph_labeling_test {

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

// Every option of Labeling_options has its named parameter (issue 11): each
// given parameter lands in its field, the others keep labeling_options' values.
TEST(Face_graph_labeling, EveryNamedParameterSetsItsOption)
{
  Labeling_options base;
  base.coarse_smoothness = 3.0;
  int sweeps_seen = 0;
  std::vector<std::string> stages;
  const auto np =
    sp::method(Labeling_method::argmax,
    sp::prior(Prior("gravity"),
    sp::mu1(0.7, sp::mu2(0.8, sp::mu3(0.9,
    sp::data_epsilon(1e-3f, sp::cell_size(2.5, sp::cell_fraction(0.3, sp::azimuth_bins(9, sp::inclination_bins(5,
    sp::histogram_normalization(Histogram_normalization::per_class, sp::local_epsilon(1e-2,
    sp::robust_confidence_exponent(1.5, sp::robust_require_agreement(true, sp::robust_pseudo_count(7.0,
    sp::robust_multiscale(true, sp::global_max_angular_deviation(0.9, sp::global_min_angular_deviation(0.05,
    sp::global_epsilon(1e-4, sp::up(Eigen::Vector3d(0, 1, 0), sp::histograms_from(Histogram_source::ground_truth,
    sp::max_sweeps(3, sp::relative_tolerance(1e-3, sp::capacity_precision(Capacity_precision::single_precision,
    sp::sweep_done([&](int, int, double) { ++sweeps_seen; },
    sp::solver_backend(Cgal_alpha_expansion_tag(),
    sp::visibility_backend(Visibility_backend::ray_cast, sp::cull_back_faces(true, sp::record_subpixel_faces(false,
    sp::subpixel_depth_tolerance(2e-3, sp::hard_confidence(0.7f, sp::class_palette(Class_palette{{{1, 2, 3}}},
    sp::likelihood_source(std::make_shared<File_likelihood_source>(),
    sp::data_progress([](std::size_t, std::size_t) {},
    sp::stage_done([&](const char* s) { stages.push_back(s); },
    sp::labeling_options(base))))))))))))))))))))))))))))))))))));
  const Labeling_options o = internal::labeling_options_from(np);
  EXPECT_EQ(o.method, Labeling_method::argmax);
  EXPECT_EQ(o.prior.name(), "gravity");
  EXPECT_EQ(*o.mu1, 0.7);
  EXPECT_EQ(*o.mu2, 0.8);
  EXPECT_EQ(*o.mu3, 0.9);
  EXPECT_EQ(o.coarse_smoothness, 3.0);  // from labeling_options
  EXPECT_EQ(o.data_epsilon, 1e-3f);
  EXPECT_EQ(o.local.cell_size, 2.5);
  EXPECT_EQ(o.local.cell_fraction, 0.3);
  EXPECT_EQ(o.local.azimuth_bins, 9);
  EXPECT_EQ(o.local.inclination_bins, 5);
  EXPECT_EQ(o.local.normalization, Histogram_normalization::per_class);
  EXPECT_EQ(o.local.epsilon, 1e-2);
  EXPECT_EQ(o.robust.confidence_exponent, 1.5);
  EXPECT_TRUE(o.robust.require_agreement);
  EXPECT_EQ(o.robust.pseudo_count, 7.0);
  EXPECT_TRUE(o.robust.multiscale);  // not the default (off)
  EXPECT_EQ(o.global.max_angular_deviation, 0.9);
  EXPECT_EQ(o.global.min_angular_deviation, 0.05);
  EXPECT_EQ(o.global.epsilon, 1e-4);
  EXPECT_EQ(o.up, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(o.histograms_from, Histogram_source::ground_truth);
  EXPECT_EQ(o.solver.max_sweeps, 3);
  EXPECT_EQ(o.solver.relative_tolerance, 1e-3);
  EXPECT_EQ(o.solver.capacity_precision, Capacity_precision::single_precision);
  ASSERT_TRUE(o.solver.sweep_done);
  o.solver.sweep_done(1, 3, 0.0);
  EXPECT_EQ(sweeps_seen, 1);
  EXPECT_EQ(o.solver_backend.name, "cgal");
  EXPECT_EQ(o.data.visibility.backend, Visibility_backend::ray_cast);
  EXPECT_TRUE(o.data.visibility.cull_back_faces);
  EXPECT_FALSE(o.data.visibility.record_subpixel_faces);
  EXPECT_EQ(o.data.visibility.subpixel_depth_tolerance, 2e-3);
  EXPECT_EQ(o.data.hard_confidence, 0.7f);
  EXPECT_EQ(o.data.palette.size(), 1u);
  EXPECT_TRUE(o.data.likelihoods);
  EXPECT_TRUE(o.data.progress);
  ASSERT_TRUE(o.stage_done);
  o.stage_done("x");
  EXPECT_EQ(stages, std::vector<std::string>{"x"});
}

// The FaceListGraph entry returns the posteriors and takes ground truth, as label_scene does.
TEST(Face_graph_labeling, PosteriorsOutAndGroundTruthIn)
{
  const Scene scene = read_scene(sml_test::tiny_scene());
  Mesh mesh = scene.mesh;
  auto map = mesh.add_property_map<face_descriptor, int>("f:label", -1).first;
  std::vector<float> posteriors;
  std::vector<std::string> stages;
  sml::label_faces(mesh, scene.views, scene.classes, map,
                   sp::face_posteriors(&posteriors, sp::stage_done([&](const char* s) { stages.push_back(s); })));
  EXPECT_EQ(posteriors, label_scene(scene).posteriors);
  EXPECT_EQ(stages, (std::vector<std::string>{"visibility+data", "graph", "coarse solve", "prior", "fine solve"}));
  ASSERT_FALSE(scene.gt_faces.empty());
  Labeling_options oracle;
  oracle.histograms_from = Histogram_source::ground_truth;
  const Scene_labeling expected = label_scene(scene, oracle);
  sml::label_faces(mesh, scene.views, scene.classes, map,
                   sp::ground_truth_labels(scene.gt_faces, sp::histograms_from(Histogram_source::ground_truth)));
  for (face_descriptor f : mesh.faces()) EXPECT_EQ(map[f], expected.labels[f.idx()]);
  EXPECT_THROW(sml::label_faces(mesh, scene.views, scene.classes, map, sp::histograms_from(Histogram_source::ground_truth)),
               std::invalid_argument);
}

} // namespace sml_face_graph_labeling_test
