// SPDX-License-Identifier: GPL-3.0-or-later
// The segmentation network in the sml program, end to end on a small
// synthesized scene whose photos are drawn here (the synthesizer writes
// none): `sml label --images --segmentation-model` needs no likelihood file
// and uses every view; `sml segment` then `sml label` on its .npy files gives
// the same labels, bit for bit; bad photos and class maps exit 3 naming the
// file, and `sml segment` writes all its files or none.
// Needs the program built first: add_dependencies(test_segmentation sml_program).
#include "io/io_test_util.h"
#include "segmentation/test_pictures.h"
#include "sml_program_runner.h"

#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/segmentation.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_segment_command_test {

namespace {

namespace fs = std::filesystem;
using sml_test::quoted;
using sml_test::read_text;
using sml_test::run_sml;
using sml_test::Run_result;

class Segment_command : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_segmentation_scratch" / ("segment." + std::to_string(::getpid())));
    fs::remove_all(*root);
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.seed = 7;
    o.faces = 3000;
    o.views = 3;
    o.width = 240;
    o.height = 160;
    sml::synth::synthesize_scene(o, pristine());
    // A photo per view, of its camera's size: any content does.
    const sml::Scene scene = sml::read_scene(pristine());
    for (std::size_t i = 0; i < scene.views.size(); ++i) {
      const sml::View& v = scene.views[i];
      fs::create_directories((images() / v.name).parent_path());
      ASSERT_TRUE(cv::imwrite((images() / v.name).string(),
                              sml_test::street_picture(v.camera.width, v.camera.height, int(7 * i))));
    }
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }
  static fs::path pristine() { return *root / "pristine"; }
  static fs::path images() { return *root / "images"; }
  static std::string model() { return quoted(sml_test::espnet_model()); }

  /// A copy of the scene without its likelihood files.
  fs::path scene_without_likelihoods() const
  {
    const fs::path s = m_dir / "scene";
    fs::copy(pristine(), s, fs::copy_options::recursive);
    fs::remove_all(s / "likelihoods");
    return s;
  }

  static fs::path* root;
  sml_test::Scratch_dir m_dir;
};
fs::path* Segment_command::root = nullptr;

TEST_F(Segment_command, label_with_the_network_equals_segment_then_label_and_reads_no_likelihood_file)
{
  const fs::path scene = scene_without_likelihoods();
  // 1. Scores from the photos, in memory: no likelihood file needed, every view used.
  const fs::path direct = m_dir / "direct";
  const Run_result label = run_sml("label --scene " + quoted(scene) + " --images " + quoted(images()) +
                                     " --segmentation-model " + model() + " --out " + quoted(direct),
                                   m_dir.path());
  ASSERT_EQ(label.exit_code, 0) << label.output;
  EXPECT_NE(label.output.find("class_map_outdoor.json (default)"), std::string::npos) << label.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(direct / "report.json"));
  ASSERT_EQ(report["result"]["views"].size(), 3u);
  for (const nlohmann::json& v : report["result"]["views"]) {
    EXPECT_TRUE(v["used"].get<bool>()) << v.dump();
    EXPECT_EQ(v["width"], 240);
    EXPECT_EQ(v["height"], 160);
    EXPECT_GT(v["visible_faces"].get<int>(), 0);
  }
  EXPECT_EQ(report["inputs"]["images"], images().string());
  EXPECT_EQ(report["parameters"]["segmentation"]["likelihood_dtype"], "float16");
  EXPECT_FALSE(fs::exists(scene / "likelihoods"));

  // 2. sml segment (one thread) writes the files, sml label reads them: the same labels. The model by its name,
  // espnet_cityscapes (found in the source tree from the build tree).
  const Run_result segment = run_sml("--threads 1 segment --scene " + quoted(scene) + " --images " + quoted(images()) +
                                       " --model espnet_cityscapes",
                                     m_dir.path());
  ASSERT_EQ(segment.exit_code, 0) << segment.output;
  const sml::Scene s = sml::read_scene(scene);
  for (const sml::View& v : s.views) {
    ASSERT_EQ(v.likelihood_path, scene / "likelihoods" / (v.stem + ".npy"));
    const sml::Likelihood_image im = sml::read_likelihood_image(v.likelihood_path, 4);
    EXPECT_EQ(im.storage(), sml::Likelihood_image::Storage::float16);
    EXPECT_EQ(im.width(), 240);
    EXPECT_EQ(im.height(), 160);
  }
  const nlohmann::json summary = nlohmann::json::parse(read_text(scene / "likelihoods" / "segmentation.json"));
  ASSERT_EQ(summary["views"].size(), 3u);
  EXPECT_EQ(summary["parameters"]["model"], "espnet_cityscapes") << summary.dump();
  EXPECT_EQ(fs::canonical(summary["parameters"]["description"].get<std::string>()),
            fs::canonical(sml_test::espnet_model()));
  EXPECT_GT(summary["views"][0]["evidence_share"].get<double>(), 0.0);
  EXPECT_TRUE(sml_test::temporary_files(scene).empty());

  const fs::path from_files = m_dir / "from_files";
  const Run_result again = run_sml("label --scene " + quoted(scene) + " --out " + quoted(from_files), m_dir.path());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(read_text(from_files / "labels.txt"), read_text(direct / "labels.txt"));
  EXPECT_EQ(read_text(from_files / "labeled.ply"), read_text(direct / "labeled.ply"));  // posteriors too
}

TEST_F(Segment_command, bad_photos_and_class_maps_exit_3_naming_the_file_and_segment_writes_nothing)
{
  const fs::path scene = scene_without_likelihoods();
  const sml::Scene s = sml::read_scene(scene, [] {
    sml::Scene_read_options o;
    o.require_likelihoods = false;
    return o;
  }());
  // A photo folder where view 1's photo is missing.
  const fs::path photos = m_dir / "photos";
  fs::copy(images(), photos, fs::copy_options::recursive);
  const fs::path missing = photos / s.views[1].name;
  fs::remove(missing);
  const fs::path out = m_dir / "out";
  fs::create_directories(out);
  Run_result r = run_sml("segment --scene " + quoted(scene) + " --images " + quoted(photos) + " --model " + model() +
                           " --out " + quoted(out),
                         m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("sml: error: " + missing.string() + ": missing (the photo of a view)"), std::string::npos)
    << r.output;
  EXPECT_TRUE(fs::is_empty(out)) << "segment left files in " << out;  // all or nothing

  // The photo is back, at the wrong size: exit 3 from label too, naming it.
  ASSERT_TRUE(cv::imwrite(missing.string(), sml_test::street_picture(200, 160)));
  r = run_sml("label --scene " + quoted(scene) + " --images " + quoted(photos) + " --segmentation-model " + model() +
                " --out " + quoted(m_dir / "labeled"),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(missing.string() + ": image is 200x160 but camera"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(m_dir / "labeled" / "labels.txt"));

  // A class map naming a class the scene does not have.
  nlohmann::json map = nlohmann::json::parse(read_text(sml_test::espnet_class_map()));
  map["map"]["car"] = "vehicle";
  sml_test::write_text(m_dir / "map.json", map.dump());
  r = run_sml("segment --scene " + quoted(scene) + " --images " + quoted(images()) + " --model " + model() +
                " --class-map " + quoted(m_dir / "map.json") + " --out " + quoted(out),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find((m_dir / "map.json").string() +
                          ": field map.car: target 'vehicle' is not a class of the scene (classes.txt)"),
            std::string::npos)
    << r.output;
  EXPECT_TRUE(fs::is_empty(out));

  // The command line: --segmentation-model and --class-map need --images (which without them uses the shipped
  // model), and --images excludes --overlays (exit 2).
  r = run_sml("label --scene " + quoted(scene) + " --segmentation-model " + model() + " --out " + quoted(out),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--segmentation-model requires --images"), std::string::npos) << r.output;
  r = run_sml("label --scene " + quoted(scene) + " --class-map " + quoted(m_dir / "map.json") + " --out " +
                quoted(out),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--class-map requires --images"), std::string::npos) << r.output;
  r = run_sml("label --scene " + quoted(scene) + " --images " + quoted(images()) +
                " --segmentation-model no_such_model --out " + quoted(out),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no_such_model: no such file, and no model of that name in"), std::string::npos)
    << r.output;
  r = run_sml("label --scene " + quoted(scene) + " --images " + quoted(images()) + " --segmentation-model " + model() +
                " --overlays --out " + quoted(out),
              m_dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--overlays excludes --images"), std::string::npos) << r.output;
  // Without --images, label still needs the likelihood files.
  r = run_sml("label --scene " + quoted(scene) + " --out " + quoted(out), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("likelihoods/view_000.npy: missing"), std::string::npos) << r.output;
}

TEST_F(Segment_command, one_copy_of_the_network_behind_the_lock_gives_the_same_labels_in_the_data_term)
{
  // The data term asks its source from several TBB threads; with one copy of
  // the network, a worker waits for it (and the holder's parallel loops are
  // isolated, so it is never handed another view's load while it holds the
  // copy: that would wait forever).
  sml::Scene_read_options read;
  read.require_likelihoods = false;
  const sml::Scene scene = sml::read_scene(pristine(), read);
  std::vector<std::vector<int>> labels;
  for (int networks : {1, 0}) {
    sml::Segmentation_options so;
    so.max_networks = networks;
    auto model = std::make_shared<const sml::Segmentation_model>(sml_test::espnet_model(), fs::path(), scene.classes, so);
    sml::Labeling_options o;
    o.data.likelihoods = std::make_shared<sml::Network_likelihood_source>(model, images());
    const sml::Scene_labeling r = sml::label_scene(scene, o);
    for (const sml::View_coverage& v : r.report.views) EXPECT_TRUE(v.used) << v.name;
    if (networks == 1) EXPECT_EQ(model->networks_created(), 1);
    labels.push_back(r.labels);
  }
  EXPECT_EQ(labels[0], labels[1]);
}

} // namespace

namespace {

TEST_F(Segment_command, a_scene_without_classes_txt_takes_the_classes_beside_the_model_when_scores_come_from_photos)
{
  const fs::path scene = scene_without_likelihoods();
  fs::remove(scene / "classes.txt");
  const fs::path model_classes = fs::path(SML_SOURCE_DIR) / "models" / sml::default_segmentation_model / "classes.txt";
  // sml label --images: the model's classes.txt, said in the log and in report.json.
  const fs::path out = m_dir / "out";
  Run_result r = run_sml("label --scene " + quoted(scene) + " --images " + quoted(images()) + " --out " + quoted(out),
                         m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("the scene has no classes.txt: the classes of the segmentation model"), std::string::npos)
    << r.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_EQ(fs::canonical(report["inputs"]["classes_file"].get<std::string>()), fs::canonical(model_classes));
  EXPECT_EQ(report["inputs"]["classes"].size(), 4u);
  // No --segmentation-model: the default model, by its name.
  EXPECT_EQ(report["parameters"]["segmentation"]["model"], sml::default_segmentation_model);
  EXPECT_EQ(fs::canonical(report["parameters"]["segmentation"]["description"].get<std::string>()),
            fs::canonical(fs::path(SML_SOURCE_DIR) / "models" / sml::default_segmentation_model / "model.json"));
  // sml segment too; and --classes names another file.
  r = run_sml("segment --scene " + quoted(scene) + " --images " + quoted(images()) + " --out " +
                quoted(m_dir / "scores"),
              m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(read_text(m_dir / "scores" / "segmentation.json"));
  EXPECT_EQ(fs::canonical(summary["inputs"]["classes_file"].get<std::string>()), fs::canonical(model_classes));
  // Without --images there is no model: classes.txt is missing, exit 3 naming it, nothing written.
  const fs::path out2 = m_dir / "out2";
  r = run_sml("label --scene " + quoted(scene) + " --out " + quoted(out2), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find((scene / "classes.txt").string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out2 / "labels.txt"));
}

} // namespace

} // namespace sml_segment_command_test
