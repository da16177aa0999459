// SPDX-License-Identifier: GPL-3.0-or-later
// Example: label a CGAL::Surface_mesh you already hold in memory.
//
//   label_mesh_in_memory [SCENE_FOLDER]
//
// With a scene folder (doc/scene_format.md), its mesh, views and classes are
// loaded. Without one, a small street is synthesized in memory and only its
// per-view likelihoods are written, to a temporary folder, because views
// refer to their likelihood files by path (they are streamed, one view at a
// time, not held in memory). Then sml::label_faces writes the label of every
// face into a "f:label" property map of the mesh, and a few numbers are printed.
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/synth/synthesize.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv)
{
  sml::Mesh mesh;
  std::vector<sml::View> views;
  std::vector<sml::Class_info> classes;
  std::vector<int> gt_faces;  // ground truth of the synthesized scene
  std::filesystem::path tmp;
  if (argc > 1) {
    sml::Scene scene = sml::read_scene(argv[1]);
    mesh = std::move(scene.mesh);
    views = std::move(scene.views);
    classes = std::move(scene.classes);
  } else {
    sml::synth::Synth_options o;
    o.faces = 50000;
    o.views = 6;
    o.width = 480;
    o.height = 360;
    sml::synth::Synthetic_scene s = sml::synth::make_synthetic_scene(o);
    tmp = std::filesystem::temp_directory_path() / ("sml_example_" + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp);
    const sml::Visibility_context context(s.mesh);
    for (std::size_t i = 0; i < s.views.size(); ++i) {
      const sml::Likelihood_image lik = sml::synth::synthesize_view(s, context, i, o).likelihood;  // uint8 scores
      s.views[i].likelihood_path = tmp / (s.views[i].stem + ".npy");
      sml::write_npy_uint8(s.views[i].likelihood_path, lik.height(), lik.width(), lik.num_classes(), lik.bytes().data());
    }
    mesh = std::move(s.mesh);
    views = std::move(s.views);
    classes = std::move(s.classes);
    gt_faces = std::move(s.gt_faces);
  }

  auto label_map = mesh.add_property_map<sml::face_descriptor, int>("f:label", -1).first;
  sml::Labeling_options options;  // the paper's method: local prior, mu = (0.2, 0.2, 1.0)
  const sml::Labeling_report report = sml::label_faces(mesh, views, classes, label_map, options);
  if (!tmp.empty()) std::filesystem::remove_all(tmp);

  std::vector<std::size_t> count(classes.size(), 0);
  for (sml::face_descriptor f : mesh.faces()) ++count[label_map[f]];
  std::printf("%zu faces (%zu seen by no view), %zu views\n", report.faces, report.unseen_faces, views.size());
  std::printf("energy %.1f -> %.1f in %d sweeps; seconds: data %.2f, coarse %.2f, prior %.2f, fine %.2f\n",
              report.fine.initial_energy, report.fine.energy, report.fine.sweeps, report.data_seconds,
              report.coarse_seconds, report.prior_seconds, report.fine_seconds);
  for (std::size_t c = 0; c < classes.size(); ++c)
    std::printf("  %-12s %8zu faces\n", classes[c].name.c_str(), count[c]);
  std::size_t scored = 0, correct = 0;
  for (sml::face_descriptor f : mesh.faces())
    if (!gt_faces.empty() && gt_faces[f.idx()] >= 0) {
      ++scored;
      correct += label_map[f] == gt_faces[f.idx()];
    }
  if (scored > 0) std::printf("face accuracy against the ground truth: %.3f\n", double(correct) / scored);
  return 0;
}
