// SPDX-License-Identifier: GPL-3.0-or-later
// The real regression scene, end to end: test/data/real_fountain (Strecha's
// fountain-P11, 11 photos downscaled to 768x512, the binary model COLMAP's
// point_triangulator wrote, the mesh tools/real_scene made from its points;
// test/data/real_fountain/README.md) labeled by the sml program straight from
// the photos with the shipped ESPNet network (`sml label --images
// --segmentation-model`). There is no ground truth; checked is what can be
// checked without it: the run succeeds on COLMAP's own binary model, every
// view is used and sees the mesh, the labels do not depend on the thread
// count, and the ground and wall classes sit on facets of the orientation
// they should have (area shares, thresholds measured and justified below and
// in the scene's README).
// Needs the program built first: add_dependencies(test_segmentation sml_program).
#include "io/io_test_util.h"
#include "segmentation/test_pictures.h"
#include "sml_program_runner.h"

#include <sml/io/scene_io.h>
#include <sml/mesh.h>
#include <sml/scene.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_real_scene_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;

fs::path real_fountain() { return fs::path(SML_TEST_DATA_DIR) / "real_fountain"; }

/// The mean of the cameras' image-up vectors in world coordinates (minus the
/// second row of each world-to-camera rotation: COLMAP's camera y points down),
/// normalised. Strecha's photos are taken upright, so this is the scene's up.
Eigen::Vector3d up_from_cameras(const sml::Scene& scene)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const sml::View& v : scene.views) sum -= v.pose.R.row(1).transpose();
  return sum.normalized();
}

double degrees_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

/// Area shares of the facets of one class by orientation.
struct Class_orientation_share
{
  std::size_t faces = 0;
  double area = 0;              ///< the class's area, scene units^2
  double upward_share = 0;      ///< share of that area on facets with |n.up| > cos(25 deg)
  double vertical_share = 0;    ///< share on facets with |n.up| < 0.3 (normal more than 72.5 deg from up)
};

// |n.up|: the mesh's facets are oriented towards the cameras by
// points_to_mesh, but a facet nearly parallel to its viewing rays can be
// turned wrongly, and any other mesh may be inconsistently oriented.
constexpr double upward_cos = 0.90630778703665;  // cos(25 deg)
constexpr double vertical_cos = 0.3;               // |n.up| < 0.3: the facet within 17.5 deg of vertical

Class_orientation_share share_of(const std::vector<int>& labels, int label, const std::vector<Eigen::Vector3d>& normals,
                                 const std::vector<double>& areas, const Eigen::Vector3d& up)
{
  Class_orientation_share s;
  double upward = 0, vertical = 0;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] != label) continue;
    ++s.faces;
    s.area += areas[f];
    const double c = std::abs(normals[f].dot(up));
    if (c > upward_cos) upward += areas[f];
    if (c < vertical_cos) vertical += areas[f];
  }
  if (s.area > 0) {
    s.upward_share = upward / s.area;
    s.vertical_share = vertical / s.area;
  }
  return s;
}

class Real_scene : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_segmentation_scratch" / ("real." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    sml::Scene_read_options ro;
    ro.read_ground_truth = false;
    ro.require_likelihoods = false;
    scene = new sml::Scene(sml::read_scene(real_fountain(), ro));
    up = new Eigen::Vector3d(up_from_cameras(*scene));
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
    delete scene;
    delete up;
  }
  static fs::path out(int threads) { return *root / ("threads" + std::to_string(threads)); }
  /// The default labeling (local prior), given the scene's up (sml assumes +Z
  /// and Strecha's frame is z-down), with 1 or 2 threads; run on first use
  /// (CTest runs each test in a process of its own: a test runs only what it needs).
  static const Run_result& run(int threads)
  {
    Run_result& r = runs[threads - 1];
    if (r.exit_code != -1) return r;
    std::ostringstream up_args;
    up_args.precision(17);
    up_args << (*up)[0] << ' ' << (*up)[1] << ' ' << (*up)[2];
    r = run_sml("--threads " + std::to_string(threads) + " label --quiet --scene " + quoted(real_fountain()) +
                    " --images " + quoted(real_fountain() / "images") + " --segmentation-model " +
                    quoted(sml_test::espnet_model()) + " --up " + up_args.str() + " --out " + quoted(out(threads)),
                *root);
    return r;
  }
  static std::vector<int> labels(int threads)
  {
    return sml::read_labels_file(out(threads) / "labels.txt", scene->mesh.number_of_faces());
  }
  static int class_index(const std::string& name)
  {
    for (const sml::Class_info& c : scene->classes)
      if (c.name == name) return c.index;
    ADD_FAILURE() << "no class " << name;
    return -1;
  }

  static fs::path* root;
  static sml::Scene* scene;
  static Eigen::Vector3d* up;
  static Run_result runs[2];
};
fs::path* Real_scene::root = nullptr;
sml::Scene* Real_scene::scene = nullptr;
Eigen::Vector3d* Real_scene::up = nullptr;
Run_result Real_scene::runs[2];

TEST_F(Real_scene, the_scene_is_colmaps_binary_model_and_its_up_is_strechas)
{
  // sparse/ holds only what point_triangulator wrote (points3D.bin left out):
  // no text model, so sml reads the binary files.
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(real_fountain() / "sparse")) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"cameras.bin", "images.bin"}));
  ASSERT_EQ(scene->views.size(), 11u);
  for (const sml::View& v : scene->views) {
    EXPECT_EQ(v.camera.width, 3072) << v.name;  // the model is at the photos' full size; images/ is 1/4 of it
    EXPECT_EQ(v.camera.height, 2048) << v.name;
  }
  // scene_info.txt of tools/real_scene/make_scene.sh, from the ground-truth
  // .camera files: 0.0303 0.0450 -0.9985, every camera within 4.2 degrees.
  EXPECT_LT(degrees_between(*up, Eigen::Vector3d(0.0303, 0.0450, -0.9985)), 0.1) << up->transpose();
  for (const sml::View& v : scene->views)
    EXPECT_LT(degrees_between(*up, -v.pose.R.row(1).transpose()), 5.0) << v.name;
}

TEST_F(Real_scene, label_from_the_photos_succeeds_uses_every_view_and_does_not_depend_on_the_thread_count)
{
  for (int threads : {1, 2}) {
    const Run_result& r = run(threads);
    ASSERT_EQ(r.exit_code, 0) << "threads " << threads << ":\n" << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    const nlohmann::json report = nlohmann::json::parse(read_text(out(threads) / "report.json"));
    const nlohmann::json& views = report.at("result").at("views");
    ASSERT_EQ(views.size(), 11u);
    std::set<std::string> names;
    for (const nlohmann::json& v : views) {
      names.insert(v.at("name").get<std::string>());
      EXPECT_TRUE(v.at("used").get<bool>()) << v;
      // The scores are made at the photos' size, 768x512.
      EXPECT_EQ(v.at("width").get<int>(), 768) << v;
      EXPECT_EQ(v.at("height").get<int>(), 512) << v;
      // Every view sees a good part of the mesh: measured 7828..10742 of the
      // 11550 facets and 200393..310736 of the 393216 pixels (0000.jpg least).
      EXPECT_GT(v.at("visible_faces").get<std::size_t>(), 5000u) << v;
      EXPECT_GT(v.at("covered_pixels").get<std::size_t>(), 768u * 512u / 3) << v;
    }
    EXPECT_EQ(names.size(), 11u);
  }
  EXPECT_EQ(read_text(out(1) / "labels.txt"), read_text(out(2) / "labels.txt"));
}

TEST_F(Real_scene, ground_sits_on_upward_facets_and_wall_on_vertical_ones)
{
  ASSERT_EQ(run(2).exit_code, 0) << run(2).output;
  const std::vector<int> l = labels(2);
  const sml::Triangle_arrays tris = sml::make_triangle_arrays(scene->mesh);
  const std::vector<Eigen::Vector3d> normals = sml::compute_face_normals(tris);
  const std::vector<double> areas = sml::compute_face_areas(tris);
  const Class_orientation_share ground = share_of(l, class_index("ground"), normals, areas, *up);
  const Class_orientation_share wall = share_of(l, class_index("wall"), normals, areas, *up);
  RecordProperty("ground_faces", int(ground.faces));
  RecordProperty("ground_upward_share", std::to_string(ground.upward_share));
  RecordProperty("wall_faces", int(wall.faces));
  RecordProperty("wall_vertical_share", std::to_string(wall.vertical_share));
  std::cout << "ground: " << ground.faces << " faces, upward share " << ground.upward_share << "; wall: " << wall.faces
            << " faces, vertical share " << wall.vertical_share << std::endl;
  // Measured (the default, local prior; the same labels with or without
  // --up): ground 641 facets, upward share 0.341; wall 5887 facets, vertical
  // share 0.740, ground's vertical share 0.352. Other labelings of the same
  // scores: --prior none 0.327 / 0.742, gravity 0.418 / 0.751, global 0.368 /
  // 0.747, --method argmax 0.301 / 0.741. The mesh as a whole (what a random
  // labeling, or one class everywhere, gives): upward 0.039, vertical 0.710.
  // The mesh comes from SfM points, and the paving in front of the fountain
  // has few of them: most of the facets the network calls ground are the foot
  // of the wall and of the basin, so ground's upward share is well below 1 on
  // this scene whatever the labeling (README.md of the scene).
  // Not vacuous: ground and wall each hold many facets (measured 456..696 and
  // 5655..5887 over the labelings above).
  EXPECT_GE(ground.faces, 200u);
  EXPECT_GE(wall.faces, 3000u);
  // Ground: threshold 0.20, about 0.6 of the default's 0.341 and below every
  // labeling measured (0.301..0.418); a random or all-ground labeling gives
  // 0.039, the wall class 0.021 (a ground/wall swap), 5 to 10 times lower.
  EXPECT_GT(ground.upward_share, 0.20);
  // Wall: threshold 0.65 (measured 0.740..0.751). On its own this check is
  // weak: the mesh is mostly vertical (0.710), so a random or all-wall
  // labeling passes it; it fails a labeling that puts wall on the basin's
  // rims and the fountain's ledges. Hence the contrast with ground too:
  // measured 0.740 - 0.352 = 0.388 (0.374..0.521 over the labelings above),
  // threshold 0.20; a random labeling gives about 0, a ground/wall swap < 0.
  EXPECT_GT(wall.vertical_share, 0.65);
  EXPECT_GT(wall.vertical_share - ground.vertical_share, 0.20);
}

} // namespace

} // namespace sml_real_scene_test
