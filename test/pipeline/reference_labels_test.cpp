// SPDX-License-Identifier: GPL-3.0-or-later
// No behaviour change across refactorings of the pipeline (issue 11): on a
// small scene of every synthesizer preset, every prior, argmax, the oracle and
// both visibility backends give the labels recorded in
// test/data/reference_labels.txt, byte for byte (as an FNV-1a hash of
// labels.txt's bytes, with the count of each class to read a mismatch by); so
// does the FaceListGraph entry (face_graph_labeling.h) with its defaults.
//
// The file was recorded with the code before the one-pipeline change (commit
// 970928f); SML_RECORD_REFERENCE_LABELS=FILE writes a new one (only when a
// behaviour change is intended and said so in its commit).
#include <sml/face_graph_labeling.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_reference_labels_test {

namespace {

namespace fs = std::filesystem;

struct Case
{
  std::string preset, variant;
};

std::uint64_t fnv1a(const std::vector<int>& labels)
{
  std::uint64_t h = 1469598103934665603ull;
  for (int l : labels)
    for (char c : std::to_string(l) + "\n") {
      h ^= std::uint8_t(c);
      h *= 1099511628211ull;
    }
  return h;
}

std::string class_counts(const std::vector<int>& labels)
{
  std::map<int, int> n;
  for (int l : labels) ++n[l];
  std::ostringstream s;
  for (const auto& [l, k] : n) s << (s.tellp() > 0 ? "," : "") << l << ":" << k;
  return s.str();
}

/// The options of a variant: a prior name, "argmax", "oracle" or "ray-cast".
sml::Labeling_options options_for(const std::string& variant)
{
  sml::Labeling_options o;
  if (variant == "argmax") o.method = sml::Labeling_method::argmax;
  else if (variant == "oracle") o.histograms_from = sml::Histogram_source::ground_truth;
  else if (variant == "ray-cast") o.data.visibility.backend = sml::Visibility_backend::ray_cast;
  else if (variant == "none") o.prior = sml::Prior_kind::none;
  else if (variant == "gravity") o.prior = sml::Prior_kind::gravity;
  else if (variant == "global") o.prior = sml::Prior_kind::global;
  else if (variant == "robust") o.prior = sml::Prior_kind::robust;
  else if (variant != "local" && variant != "face-graph") ADD_FAILURE() << "unknown variant " << variant;
  return o;
}

std::map<std::string, std::string> read_reference(const fs::path& path)
{
  std::map<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string preset, variant, rest;
    s >> preset >> variant;
    std::getline(s, rest);
    out[preset + " " + variant] = rest.substr(rest.find_first_not_of(' '));
  }
  return out;
}

TEST(Reference_labels, every_preset_and_prior_gives_the_recorded_labels)
{
  const char* record = std::getenv("SML_RECORD_REFERENCE_LABELS");
  const auto reference = read_reference(fs::path(SML_TEST_DATA_DIR) / "reference_labels.txt");
  if (!record) ASSERT_FALSE(reference.empty()) << "test/data/reference_labels.txt is missing or empty";
  std::ostringstream recorded;
  recorded << "# preset variant fnv1a(labels.txt) class:count,...  (test/pipeline/reference_labels_test.cpp)\n";
  const fs::path root = fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("reference." + std::to_string(::getpid()));
  for (const char* preset : {"street", "fountain", "courtyard", "failure"}) {
    sml::synth::Synth_options so;
    ASSERT_TRUE(sml::synth::parse_preset(preset, so.preset));
    so.seed = 3;
    so.faces = 12000;
    so.views = 4;
    so.width = 240;
    so.height = 180;
    const fs::path dir = root / preset;
    sml::synth::synthesize_scene(so, dir);
    const sml::Scene scene = sml::read_scene(dir);
    for (const char* variant :
         {"local", "none", "gravity", "global", "robust", "argmax", "oracle", "ray-cast", "face-graph"}) {
      sml::Scene_labeling r;
      if (std::string(variant) == "face-graph") {  // the FaceListGraph entry, default options
        sml::Mesh mesh = scene.mesh;
        auto map = mesh.add_property_map<sml::face_descriptor, int>("f:label", -1).first;
        sml::label_faces(mesh, scene.views, scene.classes, map,
                         sml::parameters::labeling_options(sml::Labeling_options()));
        for (sml::face_descriptor f : mesh.faces()) r.labels.push_back(map[f]);
      } else {
        r = sml::label_scene(scene, options_for(variant));
      }
      std::ostringstream line;
      line << std::hex << fnv1a(r.labels) << std::dec << " " << class_counts(r.labels);
      recorded << preset << " " << variant << " " << line.str() << "\n";
      if (!record) {
        const auto it = reference.find(std::string(preset) + " " + variant);
        ASSERT_NE(it, reference.end()) << preset << " " << variant << " is not in the reference file";
        EXPECT_EQ(line.str(), it->second) << preset << " " << variant << ": labels differ from the recorded ones";
      }
    }
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  if (record) {
    std::ofstream(record) << recorded.str();
    std::printf("recorded reference labels into %s\n", record);
  }
}

} // namespace

} // namespace sml_reference_labels_test
