// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>
#include <sml/synth/synthesize.h>
#include <sml/visibility.h>

#include "synth/synth_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_synthesize_test {

namespace fs = std::filesystem;
using namespace sml;
using namespace sml::synth;

namespace {

fs::path scratch(const std::string& name) { return sml_test::synth_scratch(name); }
using sml_test::folder_contents;

Synth_options small(Preset preset, std::uint64_t seed = 1)
{
  Synth_options o;
  o.preset = preset;
  o.seed = seed;
  o.faces = 20000;
  o.views = 4;
  o.width = 320;
  o.height = 240;
  return o;
}

// The argmax labels of a scene from a subset of its views.
std::vector<int> argmax_labels(const Synthetic_scene& scene, const Visibility_context& ctx, const Synth_options& o,
                               std::size_t first, std::size_t step)
{
  Argmax_face_accumulator acc(scene.mesh.number_of_faces());
  for (std::size_t i = first; i < scene.views.size(); i += step) acc.add(synthesize_view(scene, ctx, i, o));
  return acc.labels();
}

} // namespace

TEST(Synth, ParsesPresetsAndDtypes)
{
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard, Preset::failure}) {
    Preset q = Preset::street;
    ASSERT_TRUE(parse_preset(preset_name(p), q));
    EXPECT_EQ(p, q);
  }
  Preset q;
  EXPECT_FALSE(parse_preset("forest", q));
  Likelihood_dtype d;
  ASSERT_TRUE(parse_likelihood_dtype("float16", d));
  EXPECT_EQ(d, Likelihood_dtype::float16);
  EXPECT_FALSE(parse_likelihood_dtype("int16", d));
}

TEST(Synth, FaceCountFollowsTheRequest)
{
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard})
    for (std::size_t n : {std::size_t(3000), std::size_t(20000), std::size_t(150000)}) {
      Synth_options o = small(p);
      o.faces = n;
      const Synthetic_scene s = make_synthetic_scene(o);
      const double ratio = double(s.mesh.number_of_faces()) / double(n);
      EXPECT_NEAR(ratio, 1.0, 0.10) << preset_name(p) << " faces=" << n << " got " << s.mesh.number_of_faces();
      EXPECT_EQ(s.gt_faces.size(), s.mesh.number_of_faces());
      EXPECT_TRUE(s.mesh.is_valid(false));
    }
}

TEST(Synth, EveryClassIsPresentInEveryPreset)
{
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard, Preset::failure}) {
    const Synthetic_scene s = make_synthetic_scene(small(p));
    std::vector<std::size_t> count(num_synth_classes, 0);
    for (int g : s.gt_faces) {
      ASSERT_GE(g, 0);
      ASSERT_LT(g, num_synth_classes);
      ++count[g];
    }
    for (int c = 0; c < num_synth_classes; ++c) EXPECT_GT(count[c], 50u) << preset_name(p) << " class " << c;
  }
}

TEST(Synth, SurfaceNormalsAreNotTriviallyPlanar)
{
  // The ground is one patch: with surface detail its normals spread.
  const Synthetic_scene s = make_synthetic_scene(small(Preset::street));
  const Triangle_arrays tris = make_triangle_arrays(s.mesh);
  const auto normals = compute_face_normals(tris);
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0, down = 0;
  for (std::size_t f = 0; f < normals.size(); ++f)
    if (s.gt_faces[f] == ground) {
      sum += normals[f].z();
      sum2 += normals[f].z() * normals[f].z();
      ++n;
      if (normals[f].z() < 0.0) ++down;
    }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_GT(mean, 0.95);          // oriented up
  EXPECT_GT(var, 1e-6);           // not all parallel
  EXPECT_EQ(down, 0u);
}

TEST(Synth, SameSeedSameFilesWhateverTheThreadCount)
{
  Synth_options o = small(Preset::street, 7);
  o.faces = 4000;
  o.views = 3;
  o.width = 96;
  o.height = 72;
  const fs::path a = scratch("seed_a"), b = scratch("seed_b"), c = scratch("seed_c");
  synthesize_scene(o, a);
  {
    tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    synthesize_scene(o, b);
  }
  const auto fa = folder_contents(a), fb = folder_contents(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& kv : fa) {
    ASSERT_TRUE(fb.count(kv.first)) << kv.first;
    EXPECT_TRUE(kv.second == fb.at(kv.first)) << kv.first << " differs between runs";
  }
  EXPECT_TRUE(fa.count("mesh.ply") && fa.count("classes.txt") && fa.count("gt_faces.txt") &&
              fa.count("sparse/cameras.txt") && fa.count("sparse/images.txt") &&
              fa.count("likelihoods/view_000.npy") && fa.count("gt/view_002.png"));

  o.seed = 8;
  synthesize_scene(o, c);
  const auto fc = folder_contents(c);
  EXPECT_NE(fa.at("mesh.ply"), fc.at("mesh.ply"));
  EXPECT_NE(fa.at("likelihoods/view_000.npy"), fc.at("likelihoods/view_000.npy"));
  EXPECT_NE(fa.at("sparse/images.txt"), fc.at("sparse/images.txt"));
}

TEST(Synth, FolderReadsBackAndGroundTruthImagesAgreeWithFaces)
{
  Synth_options o = small(Preset::courtyard, 3);
  o.faces = 8000;
  o.dtype = Likelihood_dtype::float16;
  const fs::path dir = scratch("readback");
  const Synth_summary summary = synthesize_scene(o, dir);
  const Scene scene = read_scene(dir);
  ASSERT_EQ(scene.mesh.number_of_faces(), summary.faces);
  ASSERT_EQ(scene.gt_faces.size(), summary.faces);
  ASSERT_EQ(scene.num_classes(), num_synth_classes);
  EXPECT_EQ(scene.classes[ground].name, "ground");
  EXPECT_EQ(scene.classes[ground].orientation, Class_orientation::up);
  EXPECT_EQ(scene.classes[wall].orientation, Class_orientation::horizontal);
  ASSERT_EQ(int(scene.views.size()), o.views);
  EXPECT_EQ(scene.views[3].camera.model, Camera_model::simple_radial);
  EXPECT_TRUE(scene.views[3].camera.has_distortion());
  EXPECT_EQ(scene.views[0].camera.model, Camera_model::pinhole);

  const Visibility_context ctx(scene.mesh);
  for (const View& v : scene.views) {
    const Face_id_buffer vis = ctx.render(v.camera, v.pose);
    const auto gt = read_label_png(v.gt_path, v.camera.width, v.camera.height);
    const Likelihood_image lk = read_likelihood_image(v.likelihood_path, num_synth_classes);
    EXPECT_EQ(lk.storage(), Likelihood_image::Storage::float16);
    std::size_t agree = 0, covered = 0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      const int expected = vis.face[i] < 0 ? 255 : scene.gt_faces[std::size_t(vis.face[i])];
      agree += gt[i] == expected;
      covered += vis.face[i] >= 0;
    }
    EXPECT_GE(double(agree) / gt.size(), 0.999) << v.name;
    EXPECT_GT(double(covered) / gt.size(), 0.3) << v.name << ": the view sees little of the scene";
    // Probabilities: the scores of a pixel sum to one (float16 rounding).
    const int x = v.camera.width / 2, y = v.camera.height / 2;
    float sum = 0.0f;
    for (int c = 0; c < num_synth_classes; ++c) sum += lk.score(x, y, c);
    EXPECT_NEAR(sum, 1.0f, 4e-3f);
  }
}

TEST(Synth, ArgmaxOfStreetIsAboveChanceAndBelowPerfect)
{
  const fs::path dir = scratch("street");
  const Synth_summary s = synthesize_scene(small(Preset::street), dir);
  std::cout << "street argmax face accuracy " << s.argmax_face_accuracy << ", recall";
  for (double r : s.argmax_class_recall) std::cout << ' ' << r;
  std::cout << ", seen " << s.faces_seen << " of " << s.faces << '\n';
  EXPECT_GT(s.faces_seen, s.faces / 6); // building backs and roofs are not seen from the street
  EXPECT_GT(s.argmax_face_accuracy, 0.55);
  EXPECT_LT(s.argmax_face_accuracy, 0.90);
  for (int c = 0; c < num_synth_classes; ++c) EXPECT_GT(s.argmax_class_recall[c], 0.25) << "class " << c;
}

TEST(Synth, DifficultyScalesTheNoise)
{
  Synth_options o = small(Preset::street);
  o.faces = 8000;
  o.views = 3;
  double acc[3];
  const double difficulty[3] = {0.0, 1.0, 2.0};
  for (int k = 0; k < 3; ++k) {
    o.difficulty = difficulty[k];
    acc[k] = synthesize_scene(o, scratch("difficulty")).argmax_face_accuracy;
  }
  EXPECT_GT(acc[0], 0.99); // the class evidence alone is always right
  EXPECT_GT(acc[0], acc[1] + 0.08);
  EXPECT_GT(acc[1], acc[2] + 0.05);
}

TEST(Synth, FailurePresetMissesTheGround)
{
  const Synth_summary street = synthesize_scene(small(Preset::street), scratch("street_for_failure"));
  const Synth_summary failure = synthesize_scene(small(Preset::failure), scratch("failure"));
  std::cout << "ground recall: street " << street.argmax_class_recall[ground] << ", failure "
            << failure.argmax_class_recall[ground] << '\n';
  EXPECT_EQ(street.faces, failure.faces); // same geometry
  EXPECT_GT(street.argmax_class_recall[ground], 0.5);
  EXPECT_LT(failure.argmax_class_recall[ground], 0.2);
}

TEST(Synth, ErrorsAreSharedAcrossViews)
{
  // Argmax from two disjoint sets of views: with independent per-view noise
  // only, the faces one set gets wrong would mostly be right in the other.
  // A real classifier (and this model) errs the same way on the same surface.
  Synth_options o = small(Preset::fountain, 5);
  o.views = 6;
  const Synthetic_scene scene = make_synthetic_scene(o);
  const Visibility_context ctx(scene.mesh);
  const auto even = argmax_labels(scene, ctx, o, 0, 2), odd = argmax_labels(scene, ctx, o, 1, 2);
  std::size_t wrong_even = 0, wrong_both_same = 0;
  for (std::size_t f = 0; f < even.size(); ++f)
    if (even[f] >= 0 && odd[f] >= 0 && even[f] != scene.gt_faces[f]) {
      ++wrong_even;
      wrong_both_same += odd[f] == even[f];
    }
  ASSERT_GT(wrong_even, 100u);
  const double shared = double(wrong_both_same) / wrong_even;
  std::cout << "faces wrong in the even views: " << wrong_even << ", same wrong label in the odd views: " << shared
            << '\n';
  EXPECT_GT(shared, 0.4);
}

TEST(Synth, SmoothingFixesSomeErrorsButNotAll)
{
  // A majority filter over the face adjacency stands in for the MRF's
  // smoothness term: it must remove part of the argmax errors (per-facet
  // noise is isolated) but leave many (3D confusion fields and class-specific
  // confusions are clustered on the surface).
  const Synth_options o = small(Preset::street, 2);
  const Synthetic_scene scene = make_synthetic_scene(o);
  const Visibility_context ctx(scene.mesh);
  std::vector<int> labels = argmax_labels(scene, ctx, o, 0, 1);
  auto accuracy = [&](const std::vector<int>& l) {
    std::size_t seen = 0, right = 0;
    for (std::size_t f = 0; f < l.size(); ++f)
      if (l[f] >= 0) {
        ++seen;
        right += l[f] == scene.gt_faces[f];
      }
    return double(right) / double(seen);
  };
  const double before = accuracy(labels);
  for (int it = 0; it < 3; ++it) {
    std::vector<int> next = labels;
    for (face_descriptor f : scene.mesh.faces()) {
      if (labels[f.idx()] < 0) continue;
      int votes[num_synth_classes] = {0, 0, 0, 0};
      ++votes[labels[f.idx()]];
      for (halfedge_descriptor h : CGAL::halfedges_around_face(scene.mesh.halfedge(f), scene.mesh)) {
        const face_descriptor g = scene.mesh.face(scene.mesh.opposite(h));
        if (g != Mesh::null_face() && labels[g.idx()] >= 0) ++votes[labels[g.idx()]];
      }
      const int best = int(std::max_element(votes, votes + num_synth_classes) - votes);
      if (votes[best] >= 3) next[f.idx()] = best;
    }
    labels.swap(next);
  }
  const double after = accuracy(labels);
  std::cout << "argmax face accuracy " << before << ", after a majority filter " << after << '\n';
  EXPECT_GT(after, before + 0.03);
  EXPECT_LT(after, 0.95);
}

} // namespace sml_synthesize_test
