// SPDX-License-Identifier: GPL-3.0-or-later
// Vertices that no face uses, and components far from the views, must not
// change what a view sees of the rest (issue 16, item 2). The near plane used
// to be 1e-6 times the bounding-box diagonal of every vertex: one unused vertex
// at 1e7 put it at 10 units, clipping everything nearer than that (thousands of
// labels changed; at 3e7 the views saw nothing). It now comes from each view's
// nearest used vertex in front of the camera.
#include <sml/visibility.h>

#include "visibility/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_far_vertices_test {

namespace {

using sml::Face_id_buffer;
using sml::Pose;
using sml::Visibility_backend;
using sml::Visibility_context;
using sml::Visibility_options;
using sml_test::add_grid;
using sml_test::look_at;

struct Scene
{
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> triangles;
};

// A street corner: a bumpy ground, two walls, a box; the views stand close to
// the geometry (0.3 to 2 units) so that a near plane of even one unit clips.
Scene make_street()
{
  Scene s;
  add_grid(s.points, s.triangles, 60, 60, [](double u, double v) {
    const double x = -15 + 30 * u, y = -15 + 30 * v;
    return Eigen::Vector3d(x, y, 0.2 * std::sin(0.7 * x) * std::cos(0.5 * y));
  });
  add_grid(s.points, s.triangles, 40, 12, [](double u, double v) { // wall along x at y = 4
    return Eigen::Vector3d(-15 + 30 * u, 4.0 + 0.1 * std::sin(9 * u), 6 * v);
  });
  add_grid(s.points, s.triangles, 12, 12, [](double u, double v) { // wall along y at x = 6
    return Eigen::Vector3d(6.0, -15 + 19 * u, 5 * v);
  });
  const Eigen::Vector3d o(-3, -2, 0), e(1.5, 1.0, 2.0); // a box's four sides and top
  for (int side = 0; side < 5; ++side)
    add_grid(s.points, s.triangles, 6, 6, [&](double u, double v) {
      switch (side) {
      case 0: return Eigen::Vector3d(o.x() + e.x() * u, o.y(), o.z() + e.z() * v);
      case 1: return Eigen::Vector3d(o.x() + e.x() * u, o.y() + e.y(), o.z() + e.z() * v);
      case 2: return Eigen::Vector3d(o.x(), o.y() + e.y() * u, o.z() + e.z() * v);
      case 3: return Eigen::Vector3d(o.x() + e.x(), o.y() + e.y() * u, o.z() + e.z() * v);
      default: return Eigen::Vector3d(o.x() + e.x() * u, o.y() + e.y() * v, o.z() + e.z());
      }
    });
  return s;
}

struct View
{
  sml::Camera camera;
  Pose pose;
};

std::vector<View> make_views()
{
  std::vector<View> v;
  v.push_back({sml_test::make_pinhole(160, 120, 140, 80, 60), look_at({0, -8, 1.6}, {0, 4, 1.5})});
  v.push_back({sml_test::make_pinhole(160, 120, 140, 80, 60), look_at({0, 3.7, 1.5}, {-8, 3.9, 1.5})}); // 0.3 from the wall
  v.push_back({sml_test::make_pinhole(120, 90, 100, 60, 45), look_at({-2.2, -2.6, 1.0}, {-2.2, -1.0, 1.0})}); // 0.6 from the box
  v.push_back({sml_test::make_pinhole(160, 120, 120, 80, 60), look_at({5.2, -5, 2.0}, {6, 0, 1.0})}); // grazing the x = 6 wall
  return v;
}

// Equal buffers for the faces of the first `num_faces` (the original scene):
// the same face and depth, bit for bit, wherever the original saw one of its
// faces; elsewhere only faces added after them; the same sub-pixel records
// of original faces.
void expect_same_view(const Face_id_buffer& a, const Face_id_buffer& b, std::size_t num_faces, const std::string& what)
{
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  std::size_t covered = 0, differing = 0;
  for (std::size_t i = 0; i < a.face.size(); ++i) {
    if (a.face[i] >= 0) {
      ++covered;
      differing += a.face[i] != b.face[i] || a.depth[i] != b.depth[i];
    } else if (b.face[i] >= 0) {
      differing += std::size_t(b.face[i]) < num_faces;
    }
  }
  EXPECT_GT(covered, a.face.size() / 4) << what << ": the view should see the scene";
  EXPECT_EQ(differing, 0u) << what << ": pixels whose original face or depth changed, of " << covered;
  std::vector<sml::Subpixel_face> sa, sb;
  for (const auto& s : a.subpixel_faces) sa.push_back(s);
  for (const auto& s : b.subpixel_faces)
    if (s.face < num_faces) sb.push_back(s);
  ASSERT_EQ(sa.size(), sb.size()) << what << ": sub-pixel faces";
  for (std::size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(sa[i].face, sb[i].face) << what;
    EXPECT_EQ(sa[i].x, sb[i].x) << what;
    EXPECT_EQ(sa[i].y, sb[i].y) << what;
    EXPECT_EQ(sa[i].area, sb[i].area) << what;
  }
}

const double distances[] = {1e3, 1e4, 1e5, 1e6, 1e7, 3e7, 1e8};

class Far_vertices : public ::testing::TestWithParam<Visibility_backend>
{};

/// Every view's buffers of the scene without additions: what the tests compare with.
std::vector<Face_id_buffer> renders_of(const Scene& scene, const std::vector<View>& views, const Visibility_options& options)
{
  const Visibility_context clean(sml_test::make_mesh(scene.points, scene.triangles));
  std::vector<Face_id_buffer> out;
  for (const View& v : views) out.push_back(clean.render(v.camera, v.pose, options));
  return out;
}

TEST_P(Far_vertices, UnusedVerticesChangeNothing)
{
  const Scene scene = make_street();
  const std::vector<View> views = make_views();
  Visibility_options options;
  options.backend = GetParam();
  const std::vector<Face_id_buffer> reference = renders_of(scene, views, options);

  for (const double d : distances)
    for (const Eigen::Vector3d& where : {Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(-d, d, -d), Eigen::Vector3d(0, 0, d)}) {
      Scene s = scene;
      s.points.push_back(where); // used by no face
      s.points.push_back(Eigen::Vector3d(0, 0, 0) - 0.5 * where);
      const Visibility_context context(sml_test::make_mesh(s.points, s.triangles));
      for (std::size_t k = 0; k < views.size(); ++k)
        expect_same_view(reference[k], context.render(views[k].camera, views[k].pose, options), scene.triangles.size(),
                         "unused vertex at (" + std::to_string(where.x()) + ", " + std::to_string(where.y()) + ", " +
                           std::to_string(where.z()) + "), view " + std::to_string(k));
    }
}

TEST_P(Far_vertices, FarComponentsChangeNothing)
{
  const Scene scene = make_street();
  const std::vector<View> views = make_views();
  Visibility_options options;
  options.backend = GetParam();
  const std::vector<Face_id_buffer> reference = renders_of(scene, views, options);

  for (const double d : distances) {
    // Two components: a large square far out along +y (behind the scene for
    // view 0: it fills the sky), one far below and aside (seen by no view).
    Scene s = scene;
    sml_test::add_quad(s.points, s.triangles, -d, -0.5 * d, d, 0.5 * d, 0.0);
    for (std::size_t i = s.points.size() - 4; i < s.points.size(); ++i)
      s.points[i] = Eigen::Vector3d(s.points[i].x(), d, s.points[i].y());
    sml_test::add_quad(s.points, s.triangles, d, d, d + 10, d + 10, -d);
    const Visibility_context context(sml_test::make_mesh(s.points, s.triangles));
    for (std::size_t k = 0; k < views.size(); ++k)
      expect_same_view(reference[k], context.render(views[k].camera, views[k].pose, options), scene.triangles.size(),
                       "far components at " + std::to_string(d) + ", view " + std::to_string(k));
  }
}

TEST_P(Far_vertices, NearPlaneFollowsTheNearestUsedVertex)
{
  // The near plane comes from the view, not from the mesh's extent: a view
  // 0.3 from a wall sees it whatever the rest of the mesh spans.
  Scene s = make_street();
  const std::vector<View> views = make_views();
  const Visibility_context context(sml_test::make_mesh(s.points, s.triangles));
  for (const View& v : views) {
    const double near_z = context.near_plane_of_view(v.pose);
    double z_min = INFINITY;
    for (const Eigen::Vector3d& p : s.points) {
      const double z = v.pose.to_camera(p).z();
      if (z > 0) z_min = std::min(z, z_min);
    }
    EXPECT_GT(near_z, 0.0);
    EXPECT_NEAR(near_z, std::ldexp(z_min, -20), 1e-12 * z_min);
  }
  // Every vertex behind the camera: nothing to see, near plane 0.
  EXPECT_EQ(context.near_plane_of_view(look_at({0, 0, 1e4}, {0, 1e3, 2e4})), 0.0);
  Visibility_options options;
  options.backend = GetParam();
  const Face_id_buffer none = context.render(views[0].camera, look_at({0, 0, 1e4}, {0, 1e3, 2e4}), options);
  for (const std::int32_t f : none.face) ASSERT_EQ(f, -1);
  EXPECT_TRUE(none.subpixel_faces.empty());
}

TEST_P(Far_vertices, UtmScaleCoordinatesWithoutRecentring)
{
  // The library's context does not recentre: a mesh given at UTM scale
  // (5e5, 5e6) with the views moved along sees what the scene at 0 sees, up
  // to the rounding of coordinates at 5e6 (1e-9), which moves no pixel here.
  const Scene scene = make_street();
  const std::vector<View> views = make_views();
  Visibility_options options;
  options.backend = GetParam();
  const Eigen::Vector3d offset(500000, 5000000, 100);
  const Visibility_context clean(sml_test::make_mesh(scene.points, scene.triangles));
  Scene moved = scene;
  for (Eigen::Vector3d& p : moved.points) p += offset;
  moved.points.push_back(Eigen::Vector3d::Zero()); // a stray vertex at the origin, used by no face
  const Visibility_context context(sml_test::make_mesh(moved.points, moved.triangles));
  for (std::size_t k = 0; k < views.size(); ++k) {
    const Face_id_buffer a = clean.render(views[k].camera, views[k].pose, options);
    const Pose pose{views[k].pose.R, views[k].pose.t - views[k].pose.R * offset};
    const Face_id_buffer b = context.render(views[k].camera, pose, options);
    std::size_t same = 0, covered = 0;
    for (std::size_t i = 0; i < a.face.size(); ++i) {
      covered += a.face[i] >= 0;
      same += a.face[i] >= 0 && a.face[i] == b.face[i];
    }
    EXPECT_GT(covered, a.face.size() / 4);
    EXPECT_GE(same, covered - covered / 1000) << "view " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Far_vertices,
                         ::testing::Values(Visibility_backend::rasterize, Visibility_backend::ray_cast),
                         [](const ::testing::TestParamInfo<Visibility_backend>& info) {
                           return std::string(info.param == Visibility_backend::rasterize ? "rasterize" : "ray_cast");
                         });

} // namespace

} // namespace sml_far_vertices_test
