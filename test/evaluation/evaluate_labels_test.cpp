// SPDX-License-Identifier: GPL-3.0-or-later
// The rendering path on a hand-built scene: two quads (four triangles) in
// front of one 8x8 pinhole camera, and a ground-truth image built here.
//
// Camera: f = 4, c = (4, 4), identity pose; the quads lie on z = 2, so a
// point (X, Y, 2) projects to pixel (4 + 2X, 4 + 2Y).
//   left quad  X in [-1, 0], Y in [-1, 1] -> pixels u in [2, 4), v in [2, 6): class 0
//   right quad X in [ 0, 1], Y in [-1, 1] -> pixels u in [4, 6), v in [2, 6): class 1
// Each quad is split along the diagonal from its pixel corner (u0, 2) to
// (u0 + 2, 6); no pixel centre lies on an edge. Face 1 (the lower-left
// triangle of the left quad) covers the pixel centres of (2,3) (2,4) (2,5) (3,5).
#include <sml/error.h>
#include <sml/evaluation.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include <fstream>
#include <memory>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_evaluate_labels_test {

namespace {

namespace fs = std::filesystem;

fs::path scratch_dir(const std::string& name)
{
  const fs::path dir = fs::path(SML_BINARY_DIR) / "test_evaluation_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The gt of the 8x8 view: the quads' classes, void at (5,5), class 0 on
// row 0 where nothing is rendered, void elsewhere.
cv::Mat ground_truth_8x8()
{
  cv::Mat gt(8, 8, CV_8UC1, cv::Scalar(255));
  for (int v = 2; v < 6; ++v)
    for (int u = 2; u < 6; ++u) gt.at<std::uint8_t>(v, u) = u < 4 ? 0 : 1;
  gt.at<std::uint8_t>(5, 5) = 255;
  for (int u = 0; u < 8; ++u) gt.at<std::uint8_t>(0, u) = 0;
  return gt;
}

class Two_quads : public ::testing::Test
{
protected:
  void SetUp() override
  {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    m_dir = scratch_dir(name);
    fs::create_directories(m_dir / "gt");
    using P = sml::Point_3;
    sml::Mesh& mesh = m_scene.mesh;
    const auto a0 = mesh.add_vertex(P(-1, -1, 2)), a1 = mesh.add_vertex(P(0, -1, 2));
    const auto a2 = mesh.add_vertex(P(0, 1, 2)), a3 = mesh.add_vertex(P(-1, 1, 2));
    const auto b1 = mesh.add_vertex(P(1, -1, 2)), b2 = mesh.add_vertex(P(1, 1, 2));
    mesh.add_face(a0, a1, a2);  // face 0: 4 pixels, class 0
    mesh.add_face(a0, a2, a3);  // face 1: 4 pixels, class 0
    mesh.add_face(a1, b1, b2);  // face 2: 4 pixels, class 1
    mesh.add_face(a1, b2, a2);  // face 3: 4 pixels, class 1 (one of them void)
    m_scene.root = m_dir;
    m_scene.classes = {{0, "ground", {{200, 100, 50}}, {}},
                       {1, "wall", {{20, 40, 250}}, {}},
                       {2, "vegetation", {{0, 255, 0}}, {}}};
    add_view("view0", ground_truth_8x8());
    m_context = std::make_unique<sml::Visibility_context>(m_scene.mesh);
  }

  void add_view(const std::string& stem, const cv::Mat& gt)
  {
    sml::View view;
    view.image_id = int(m_scene.views.size()) + 1;
    view.name = stem + ".jpg";
    view.stem = stem;
    view.camera.id = view.image_id;
    view.camera.model = sml::Camera_model::pinhole;
    view.camera.width = 8;
    view.camera.height = 8;
    view.camera.params = {4, 4, 4, 4};
    if (!gt.empty()) {
      view.gt_path = m_dir / "gt" / (stem + ".png");
      ASSERT_TRUE(cv::imwrite(view.gt_path.string(), gt));
    }
    m_scene.views.push_back(view);
  }

  sml::Evaluation evaluate(const std::vector<int>& labels, const fs::path& out = {})
  {
    sml::Evaluation_options options;
    options.out_dir = out;
    return sml::evaluate_labels(m_scene, *m_context, labels, options);
  }

  fs::path m_dir;
  sml::Scene m_scene;
  std::unique_ptr<sml::Visibility_context> m_context;
};

TEST_F(Two_quads, perfect_labels_score_one)
{
  const sml::Evaluation e = evaluate({0, 0, 1, 1});
  ASSERT_EQ(e.views.size(), 1u);
  const sml::View_evaluation& v = e.views[0];
  EXPECT_EQ(v.width, 8);
  EXPECT_EQ(v.height, 8);
  EXPECT_EQ(v.background_pixels, 8u);  // row 0
  EXPECT_EQ(v.void_pixels, 64u - 16u - 8u + 1u);
  EXPECT_EQ(v.unlabeled_pixels, 0u);
  EXPECT_EQ(e.pixels.confusion.at(0, 0), 8u);
  EXPECT_EQ(e.pixels.confusion.at(1, 1), 7u);
  EXPECT_EQ(e.pixels.total, 15u);
  EXPECT_EQ(e.pixels.accuracy, 1.0);
  EXPECT_EQ(e.pixels.mean_iou, 1.0);  // vegetation is absent: left out
  EXPECT_EQ(e.pixels.num_present_classes, 2);
  EXPECT_EQ(e.pixels.overall.f1, 1.0);
  EXPECT_EQ(e.pixels.average.precision, 1.0);
  EXPECT_FALSE(e.faces.has_value());
}

TEST_F(Two_quads, a_wrong_face_gives_its_pixels)
{
  const sml::Evaluation e = evaluate({0, 1, 1, 1});
  const sml::Confusion_matrix& m = e.pixels.confusion;
  EXPECT_EQ(m.at(0, 0), 4u);
  EXPECT_EQ(m.at(0, 1), 4u);
  EXPECT_EQ(m.at(1, 1), 7u);
  EXPECT_EQ(m.at(1, 0), 0u);
  EXPECT_NEAR(e.pixels.accuracy, 11.0 / 15, 1e-12);
  EXPECT_NEAR(e.pixels.classes[0].iou, 4.0 / 8, 1e-12);
  EXPECT_NEAR(e.pixels.classes[1].iou, 7.0 / 11, 1e-12);
  EXPECT_NEAR(e.pixels.mean_iou, (4.0 / 8 + 7.0 / 11) / 2, 1e-12);
}

TEST_F(Two_quads, an_unlabeled_face_is_a_miss_not_a_false_positive)
{
  const sml::Evaluation e = evaluate({0, -1, 1, 1});
  const sml::Confusion_matrix& m = e.pixels.confusion;
  EXPECT_EQ(m.at(0, 0), 4u);
  EXPECT_EQ(m.unlabeled(0), 4u);
  EXPECT_EQ(e.views[0].unlabeled_pixels, 4u);
  EXPECT_EQ(e.pixels.total, 15u);
  EXPECT_NEAR(e.pixels.classes[0].recall, 4.0 / 8, 1e-12);
  EXPECT_EQ(e.pixels.classes[0].precision, 1.0);
  EXPECT_EQ(e.pixels.classes[1].precision, 1.0);
}

TEST_F(Two_quads, face_metrics_when_gt_faces_exist)
{
  m_scene.gt_faces = {0, 0, 1, -1};
  const sml::Evaluation e = evaluate({0, 1, 1, 0});
  ASSERT_TRUE(e.faces.has_value());
  EXPECT_EQ(e.faces->total, 3u);
  EXPECT_NEAR(e.faces->accuracy, 2.0 / 3, 1e-12);
  m_scene.gt_faces = {0, 0, 1, 3};
  EXPECT_THROW(evaluate({0, 1, 1, 0}), sml::Input_error);
}

TEST_F(Two_quads, gt_at_twice_the_resolution_renders_at_its_size)
{
  m_scene.views.clear();
  cv::Mat gt16;
  cv::resize(ground_truth_8x8(), gt16, cv::Size(16, 16), 0, 0, cv::INTER_NEAREST);
  add_view("view0", gt16);
  const sml::Evaluation e = evaluate({0, 0, 1, 1});
  EXPECT_EQ(e.views[0].width, 16);
  EXPECT_EQ(e.views[0].height, 16);
  EXPECT_EQ(e.pixels.confusion.at(0, 0), 32u);
  EXPECT_EQ(e.pixels.confusion.at(1, 1), 28u);
  EXPECT_EQ(e.views[0].background_pixels, 32u);
}

TEST_F(Two_quads, bad_gt_images_name_the_file)
{
  m_scene.views.clear();
  add_view("wrong_aspect", cv::Mat(6, 8, CV_8UC1, cv::Scalar(0)));
  try {
    evaluate({0, 0, 1, 1});
    FAIL() << "a gt image of the wrong aspect was accepted";
  } catch (const sml::Input_error& e) {
    EXPECT_NE(std::string(e.what()).find("wrong_aspect.png"), std::string::npos) << e.what();
  }
  m_scene.views.clear();
  add_view("bad_value", cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)));
  try {
    evaluate({0, 0, 1, 1});
    FAIL() << "a gt value that is no class was accepted";
  } catch (const sml::Input_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_value.png"), std::string::npos) << e.what();
  }
}

TEST_F(Two_quads, bad_labels_are_rejected)
{
  EXPECT_THROW(evaluate({0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(evaluate({0, 0, 1, 3}), std::invalid_argument);
  sml::Evaluation_options options;
  options.labels_path = m_dir / "labels.txt";
  EXPECT_THROW(sml::evaluate_labels(m_scene, *m_context, {0, 0, 1, -2}, options), sml::Input_error);
}

TEST_F(Two_quads, views_sum_in_order_and_views_without_gt_are_skipped)
{
  add_view("no_gt", cv::Mat());
  add_view("view2", ground_truth_8x8());
  const sml::Evaluation e = evaluate({0, 1, 1, 1});
  ASSERT_EQ(e.views.size(), 2u);
  EXPECT_EQ(e.views[0].view_index, 0u);
  EXPECT_EQ(e.views[1].view_index, 2u);
  EXPECT_EQ(e.views[1].stem, "view2");
  EXPECT_EQ(e.pixels.total, 30u);
  EXPECT_EQ(e.pixels.confusion.at(0, 1), 8u);

  // Same numbers whatever the thread count.
  nlohmann::json one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = sml::evaluation_to_json(evaluate({0, 1, 1, 1}), m_scene.classes);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = sml::evaluation_to_json(evaluate({0, 1, 1, 1}), m_scene.classes);
  }
  EXPECT_EQ(one.dump(), two.dump());
}

TEST_F(Two_quads, writes_three_panels_json_and_table)
{
  const fs::path out = m_dir / "out";
  m_scene.gt_faces = {0, 0, 1, 1};
  const sml::Evaluation e = evaluate({0, 1, 1, 1}, out);
  const fs::path png = out / "view0_eval.png";
  ASSERT_TRUE(fs::exists(png));
  EXPECT_EQ(e.views[0].image_path, png);
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.cols, 24);
  EXPECT_EQ(img.rows, 8);
  const cv::Vec3b ground(50, 100, 200), wall(250, 40, 20);  // BGR of the classes
  // Ground truth panel.
  EXPECT_EQ(img.at<cv::Vec3b>(3, 2), ground);
  EXPECT_EQ(img.at<cv::Vec3b>(3, 4), wall);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 3), ground);        // gt on a background pixel is still shown
  EXPECT_EQ(img.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));  // void
  // Prediction panel: face 1 predicted as wall.
  EXPECT_EQ(img.at<cv::Vec3b>(3, 8 + 2), wall);
  EXPECT_EQ(img.at<cv::Vec3b>(2, 8 + 2), ground);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 8 + 3), cv::Vec3b(0, 0, 0));  // background
  // Error panel.
  EXPECT_EQ(img.at<cv::Vec3b>(3, 16 + 2), cv::Vec3b(0, 0, 230));   // wrong: red
  EXPECT_EQ(img.at<cv::Vec3b>(2, 16 + 2), cv::Vec3b(0, 200, 0));   // correct: green
  EXPECT_EQ(img.at<cv::Vec3b>(5, 16 + 5), cv::Vec3b(96, 96, 96));  // rendered, void gt: grey
  EXPECT_EQ(img.at<cv::Vec3b>(0, 16 + 3), cv::Vec3b(0, 0, 0));     // background: black

  ASSERT_TRUE(fs::exists(out / "evaluation.json"));
  std::ifstream in(out / "evaluation.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"pixel_accuracy", "mean_iou", "face_accuracy", "face_mean_iou", "pixels", "faces", "views"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["pixel_accuracy"].get<double>(), 11.0 / 15, 1e-12);
  EXPECT_NEAR(j["face_accuracy"].get<double>(), 3.0 / 4, 1e-12);
  const nlohmann::json& pixels = j["pixels"];
  for (const char* key : {"total", "correct", "accuracy", "mean_iou", "per_class", "overall", "average", "confusion_matrix"})
    EXPECT_TRUE(pixels.contains(key)) << key;
  ASSERT_EQ(pixels["per_class"].size(), 3u);
  const nlohmann::json& wall_scores = pixels["per_class"][1];
  EXPECT_EQ(wall_scores["name"], "wall");
  for (const char* key : {"precision", "recall", "f1", "iou", "accuracy", "support", "true_positives"})
    EXPECT_TRUE(wall_scores.contains(key)) << key;
  EXPECT_NEAR(wall_scores["precision"].get<double>(), 7.0 / 11, 1e-12);
  EXPECT_TRUE(pixels["per_class"][2]["iou"].is_null());  // vegetation is absent
  EXPECT_EQ(pixels["confusion_matrix"]["counts"][0][1], 4);
  for (const char* key : {"overall", "average"})
    for (const char* s : {"precision", "recall", "f1", "iou", "accuracy"}) EXPECT_TRUE(pixels[key].contains(s));
  const nlohmann::json& view = j["views"][0];
  EXPECT_EQ(view["stem"], "view0");
  EXPECT_EQ(view["scored_pixels"], 15);
  EXPECT_EQ(view["void_pixels"], 41);
  EXPECT_EQ(view["background_pixels"], 8);
  EXPECT_EQ(view["per_class"][0]["gt_pixels"], 8);
  EXPECT_EQ(view["per_class"][1]["predicted_pixels"], 11);

  ASSERT_TRUE(fs::exists(out / "evaluation.txt"));
  const std::string table = sml::format_evaluation_table(e, m_scene.classes);
  for (const char* word : {"ground", "wall", "vegetation", "overall", "average", "pixel accuracy", "mean IoU",
                           "face accuracy", "face mean IoU", "0.7333"})
    EXPECT_NE(table.find(word), std::string::npos) << word << "\n" << table;
}

} // namespace

} // namespace sml_evaluate_labels_test
