// SPDX-License-Identifier: GPL-3.0-or-later
// The sml program as a user runs it: synth -> label -> evaluate on a tiny
// scene, the outputs and report.json, the exit codes of bad input (3) and of
// an output that cannot be written (4), --method argmax and --version.
// Needs the program built first: add_dependencies(test_pipeline sml_program).
#include "io/io_test_util.h"
#include "sml_program_runner.h"

#include <sml/io/scene_io.h>
#include <sml/label_faces.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <regex>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_sml_program_test {

namespace {

namespace fs = std::filesystem;
using sml_test::read_text;
using sml_test::write_text;

using sml_test::quoted;
using sml_test::run_sml;
using sml_test::Run_result;

using sml_test::temporary_files;

class Sml_program : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("program." + std::to_string(::getpid())));
    fs::remove_all(*root);
    fs::create_directories(*root);
    const Run_result r = run_sml("-q synth --preset street --faces 3000 --views 3 --width 160 --height 120 --seed 3 --out " +
                                   quoted(scene()), *root);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete root;
  }
  static fs::path scene() { return *root / "scene"; }

  static fs::path* root;
  sml_test::Scratch_dir m_dir;
};
fs::path* Sml_program::root = nullptr;

TEST_F(Sml_program, synth_label_evaluate_write_the_outputs_and_exit_0)
{
  for (const char* f : {"mesh.ply", "classes.txt", "sparse/cameras.txt", "sparse/images.txt", "gt_faces.txt", "synth.json"})
    EXPECT_TRUE(fs::exists(scene() / f)) << f;
  const fs::path out = m_dir / "labeled";
  const Run_result label = run_sml("label --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  ASSERT_EQ(label.exit_code, 0) << label.output;
  for (const char* f : {"labeled.ply", "labels.txt", "report.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;

  const sml::Scene s = sml::read_scene(scene());
  const std::vector<int> labels = sml::read_face_labels(out / "labels.txt", s.mesh.number_of_faces(), s.num_classes());
  for (int l : labels) ASSERT_GE(l, 0);
  EXPECT_EQ(sml::read_labels_file(out / "labeled.ply", s.mesh.number_of_faces()), labels);

  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  ASSERT_TRUE(report.contains("inputs"));
  EXPECT_EQ(report["inputs"]["faces"].get<std::size_t>(), s.mesh.number_of_faces());
  EXPECT_EQ(report["inputs"]["views"].get<std::size_t>(), 3u);
  ASSERT_TRUE(report.contains("parameters"));
  EXPECT_EQ(report["parameters"]["method"], "mrf");
  EXPECT_EQ(report["parameters"]["prior"], sml::prior_name(sml::Labeling_options().prior));
  EXPECT_DOUBLE_EQ(report["parameters"]["mu1"].get<double>(), 0.2);
  ASSERT_TRUE(report.contains("seconds"));
  for (const char* stage : {"load", "data_term", "graph", "coarse", "prior", "histograms", "fine", "write", "total"}) {
    ASSERT_TRUE(report["seconds"].contains(stage)) << stage;
    EXPECT_GE(report["seconds"][stage].get<double>(), 0.0) << stage;
  }
  const nlohmann::json& sweeps = report["result"]["fine"]["sweep_energies"];
  ASSERT_TRUE(sweeps.is_array());
  ASSERT_FALSE(sweeps.empty());
  for (std::size_t i = 1; i < sweeps.size(); ++i) EXPECT_LE(sweeps[i].get<double>(), sweeps[i - 1].get<double>());
  EXPECT_TRUE(report["result"].contains("faces_unseen"));

  const fs::path eval = m_dir / "eval";
  const Run_result evaluate = run_sml("evaluate --scene " + quoted(scene()) + " --labels " +
                                        quoted(out / "labeled.ply") + " --out " + quoted(eval), m_dir.path());
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.output;
  EXPECT_NE(evaluate.output.find("mean IoU"), std::string::npos) << evaluate.output;
  const nlohmann::json metrics = nlohmann::json::parse(read_text(eval / "evaluation.json"));
  EXPECT_FALSE(metrics.empty());
  EXPECT_TRUE(temporary_files(m_dir.path()).empty());
}

TEST_F(Sml_program, label_with_the_defaults_gives_the_library_defaults)
{
  const fs::path out = m_dir / "defaults";
  const Run_result r = run_sml("-q label --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const sml::Scene s = sml::read_scene(scene());
  const std::vector<int> expected = sml::label_scene(s).labels;
  EXPECT_EQ(sml::read_face_labels(out / "labels.txt", s.mesh.number_of_faces()), expected);
}

TEST_F(Sml_program, method_argmax_works)
{
  const fs::path out = m_dir / "argmax";
  const Run_result r = run_sml("label --method argmax --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(out / "report.json"));
  EXPECT_EQ(report["parameters"]["method"], "argmax");
  const sml::Scene s = sml::read_scene(scene());
  const std::vector<int> labels = sml::read_face_labels(out / "labels.txt", s.mesh.number_of_faces(), s.num_classes());
  for (int l : labels) ASSERT_GE(l, 0);
}

TEST_F(Sml_program, version_prints)
{
  const Run_result r = run_sml("--version", m_dir.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(std::regex_search(r.output, std::regex("sml [0-9]+\\.[0-9]+\\.[0-9]+"))) << r.output;
}

TEST_F(Sml_program, a_missing_scene_folder_exits_3_naming_it)
{
  const fs::path missing = m_dir / "no_such_scene";
  const Run_result r = run_sml("label --scene " + quoted(missing) + " --out " + quoted(m_dir / "out"), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no_such_scene"), std::string::npos) << r.output;
  const Run_result e = run_sml("evaluate --scene " + quoted(missing) + " --labels " + quoted(m_dir / "labels.txt"),
                               m_dir.path());
  EXPECT_EQ(e.exit_code, 3) << e.output;
  EXPECT_NE(e.output.find("no_such_scene"), std::string::npos) << e.output;
}

TEST_F(Sml_program, a_classes_file_with_a_gap_exits_3_naming_it)
{
  const fs::path bad = m_dir / "gap_scene";
  fs::copy(scene(), bad, fs::copy_options::recursive);
  write_text(bad / "classes.txt", "0 ground 128 64 128\n1 wall 70 70 70\n3 vegetation 0 255 0\n4 other 255 0 0\n");
  const Run_result r = run_sml("label --scene " + quoted(bad) + " --out " + quoted(m_dir / "out"), m_dir.path());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("classes.txt:3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(m_dir / "out" / "labels.txt"));
}

TEST_F(Sml_program, an_unwritable_output_exits_4_and_leaves_no_partial_file)
{
  // An output folder that cannot be created: its parent is a regular file.
  write_text(m_dir / "a_file", "x");
  const Run_result r = run_sml("label --scene " + quoted(scene()) + " --out " + quoted(m_dir / "a_file" / "out"),
                               m_dir.path());
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_NE(r.output.find("a_file"), std::string::npos) << r.output;

  // An output that cannot be put in place (labels.txt is taken by a folder):
  // found before anything is moved, so no output of the set appears, and the
  // staging folder is removed.
  const fs::path out = m_dir / "blocked";
  fs::create_directories(out / "labels.txt");
  const Run_result b = run_sml("label --scene " + quoted(scene()) + " --out " + quoted(out), m_dir.path());
  EXPECT_EQ(b.exit_code, 4) << b.output;
  EXPECT_NE(b.output.find("labels.txt"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("is a folder; expected a file"), std::string::npos) << "the reason is lost: " << b.output;
  EXPECT_TRUE(temporary_files(out).empty());
  EXPECT_TRUE(fs::is_directory(out / "labels.txt"));
  EXPECT_FALSE(fs::exists(out / "report.json"));
  EXPECT_FALSE(fs::exists(out / "labeled.ply"));
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().filename(), "labels.txt");

  // A read-only folder (meaningful only without root, who may write anywhere).
  if (::geteuid() != 0) {
    const fs::path ro = m_dir / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    const Run_result c = run_sml("label --scene " + quoted(scene()) + " --out " + quoted(ro), m_dir.path());
    fs::permissions(ro, fs::perms::owner_all);
    EXPECT_EQ(c.exit_code, 4) << c.output;
    EXPECT_TRUE(fs::is_empty(ro));
  }
}

} // namespace

} // namespace sml_sml_program_test
