// SPDX-License-Identifier: GPL-3.0-or-later
// Far-away and unused vertices do not change labels (issue 16, item 2), read
// from scene folders as `sml label` reads them and labelled with both
// visibility backends. Seen before the fix: one unused vertex at (1e7, 0, 0)
// changed 2103 of 20014 labels (the rasterizer's near plane was 1e-6 of the
// bounding-box diagonal of every vertex: 10 units), at 3e7 no view saw the
// mesh, and a stray (0, 0, 0) vertex in a UTM-scale mesh changed 83 labels
// (its near plane, and a recentring origin half way to the stray vertex).
//
// The scene: a synthesized street whose vertices are rounded to multiples of
// 2^-16, so that translating it by a UTM-scale offset is exact in doubles.
// Compared with the labels of that clean scene, per backend:
//  - an unused vertex at 1e3 .. 1e8, in several directions: identical labels;
//  - a far component (two faces) at 1e3 .. 1e8: identical labels of the
//    scene's faces;
//  - the scene translated by (5e5, 5e6, 100), poses moved along: within 2
//    labels of the untranslated scene's. Not bit for bit, and that is the
//    input's precision, not sml's: a COLMAP pose is (q, t) with t = -R C, so
//    at 5e6 from the origin t carries 1e-9 of rounding (2^-30 is its ulp), a
//    1e-9 shift of the camera that can move a vertex across a 1/256-pixel snap
//    of the rasterizer, rarely;
//  - the translated scene with a stray vertex at (0, 0, 0): identical labels
//    to the translated scene's (same origin, same recentred coordinates).
#include "robustness/robustness_util.h"

#include <sml/error.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_far_vertices_labels_test {

namespace {

using namespace sml_test;

struct World
{
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<sml::View> views;  ///< poses in world coordinates
  std::vector<sml::Class_info> classes;
  fs::path likelihoods;
};

const fs::path& root()
{
  static const fs::path r = scratch_root() / "far_vertices_labels";
  return r;
}

const World& clean_world()
{
  static const World w = [] {
    World w;
    const fs::path base = root() / "synth";
    sml::synth::Synth_options o;
    o.preset = sml::synth::Preset::street;
    o.faces = 8000;
    o.views = 3;
    o.width = 200;
    o.height = 150;
    sml::synth::synthesize_scene(o, base);
    const sml::Scene scene = sml::read_scene(base);
    const sml::Triangle_arrays t = sml::make_triangle_arrays(scene.mesh);
    for (const Eigen::Vector3d& p : t.points) {
      const Eigen::Vector3d x = p + scene.origin;
      w.points.push_back(Eigen::Vector3d(std::ldexp(std::round(std::ldexp(x.x(), 16)), -16),
                                         std::ldexp(std::round(std::ldexp(x.y(), 16)), -16),
                                         std::ldexp(std::round(std::ldexp(x.z(), 16)), -16)));
    }
    w.triangles = t.triangles;
    for (sml::View v : scene.views) {
      v.pose = v.pose.recentred(-scene.origin);
      v.likelihood_path.clear();
      v.gt_path.clear();
      w.views.push_back(v);
    }
    w.classes = scene.classes;
    w.likelihoods = base / "likelihoods";
    return w;
  }();
  return w;
}

/// Writes `w` translated by `offset` (poses moved along), with `extra_points`
/// used by no face and `extra_triangles` (indices after w's points) appended.
fs::path write_scene(const std::string& name, const World& w, const Eigen::Vector3d& offset,
                     const std::vector<Eigen::Vector3d>& extra_points = {},
                     const std::vector<std::array<std::uint32_t, 3>>& extra_triangles = {})
{
  const fs::path dir = root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir / "sparse");
  sml::Mesh mesh;
  std::vector<sml::vertex_descriptor> v;
  for (const Eigen::Vector3d& p : w.points) {
    const Eigen::Vector3d q = p + offset;
    v.push_back(mesh.add_vertex(sml::Point_3(q.x(), q.y(), q.z())));
  }
  for (const Eigen::Vector3d& p : extra_points) v.push_back(mesh.add_vertex(sml::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : w.triangles) EXPECT_NE(mesh.add_face(v[t[0]], v[t[1]], v[t[2]]), sml::Mesh::null_face());
  for (const auto& t : extra_triangles) EXPECT_NE(mesh.add_face(v[t[0]], v[t[1]], v[t[2]]), sml::Mesh::null_face());
  sml::write_mesh_ply(dir / "mesh.ply", mesh, Eigen::Vector3d::Zero());
  std::vector<sml::View> views = w.views;
  for (sml::View& view : views) view.pose.t -= view.pose.R * offset;
  sml::write_colmap_text(dir / "sparse", views);
  sml::write_classes(dir / "classes.txt", w.classes);
  fs::copy(w.likelihoods, dir / "likelihoods", fs::copy_options::recursive);
  return dir;
}

struct Labels
{
  std::vector<int> labels;
  std::vector<float> posteriors;
};

/// Labels with `backend` and `variant`: "local" (the defaults), "local, fixed
/// cell" (--cell-size 5), "none" or "argmax".
Labels labels_of(const fs::path& scene_dir, sml::Visibility_backend backend, const std::string& variant = "local")
{
  const sml::Scene scene = sml::read_scene(scene_dir);
  sml::Labeling_options o;
  o.data.visibility.backend = backend;
  if (variant == "argmax") o.method = sml::Labeling_method::argmax;
  if (variant == "none") o.prior = "none";
  if (variant == "local, fixed cell") o.local.cell_size = 5.0;
  sml::Scene_labeling r = sml::label_scene(scene, o);
  return {std::move(r.labels), std::move(r.posteriors)};
}

/// Whether the posteriors of the first faces of `b` are those of `a`, bit for bit.
bool same_posteriors(const Labels& a, const Labels& b)
{
  return b.posteriors.size() >= a.posteriors.size() &&
         std::memcmp(a.posteriors.data(), b.posteriors.data(), a.posteriors.size() * sizeof(float)) == 0;
}

std::size_t differing(const std::vector<int>& reference, const std::vector<int>& labels)
{
  EXPECT_GE(labels.size(), reference.size());
  std::size_t n = 0;
  for (std::size_t f = 0; f < reference.size() && f < labels.size(); ++f) n += reference[f] != labels[f];
  return n;
}

const char* name_of(sml::Visibility_backend b) { return b == sml::Visibility_backend::rasterize ? "rasterize" : "ray_cast"; }

const sml::Visibility_backend backends[] = {sml::Visibility_backend::rasterize, sml::Visibility_backend::ray_cast};

TEST(Far_vertices_labels, UnusedVerticesAndFarComponentsChangeNoLabel)
{
  const World& w = clean_world();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const fs::path clean = write_scene("clean", w, zero);
  const std::uint32_t n = std::uint32_t(w.points.size());
  const std::vector<std::string> variants = {"local", "local, fixed cell", "none", "argmax"};
  for (const sml::Visibility_backend backend : backends) {
    std::vector<Labels> reference;
    for (const std::string& v : variants) reference.push_back(labels_of(clean, backend, v));
    ASSERT_EQ(reference[0].labels.size(), w.triangles.size());
    for (const double d : {1e3, 1e4, 1e5, 1e6, 1e7, 3e7, 1e8}) {
      const std::string at = std::to_string(d) + " (" + name_of(backend) + ")";
      const fs::path unused =
        write_scene("unused", w, zero, {Eigen::Vector3d(d, 0, 0), Eigen::Vector3d(-0.3 * d, d, -0.1 * d)});
      const Labels u = labels_of(unused, backend);
      EXPECT_TRUE(same_posteriors(reference[0], u)) << "unused vertices at " << at;
      EXPECT_EQ(differing(reference[0].labels, u.labels), 0u) << "unused vertices at " << at;
      // A small component (a square of side 5, two faces) far away along x,
      // and one high above. What the views give the scene's faces (the data
      // term's posteriors) is the same bit for bit, and so are the labels of
      // every labeling that does not measure the mesh's extent. The local
      // prior's default lattice does (--cell-fraction: a fraction of the
      // largest extent of the faces' bounding box, which the far component
      // widens): that is the option's definition, not a loss of precision;
      // with --cell-size the labels are the same.
      if (d != 1e3 && d != 1e5 && d != 1e7 && d != 1e8) continue;  // fewer runs: components at 1e3, 1e5, 1e7, 1e8
      const std::vector<Eigen::Vector3d> far = {{d, 0, 0}, {d + 5, 0, 0}, {d + 5, 5, 0}, {d, 5, 0},
                                                {0, 0, d}, {5, 0, d}, {5, 5, d}, {0, 5, d}};
      const fs::path component = write_scene("component", w, zero, far,
                                             {{n, n + 1, n + 2}, {n, n + 2, n + 3}, {n + 4, n + 5, n + 6}, {n + 4, n + 6, n + 7}});
      for (std::size_t k = 1; k < variants.size(); ++k) {
        if (variants[k] == "local, fixed cell" && d >= 1e8) {
          // The lattice is in the scene frame (issue 17), whose horizontal axes
          // follow the walls: here 0.07 degrees off the file's x, so the
          // component 1e8 along x spans 1.3e5 along e2 too, and cells of 5
          // would number more than 4e18, the bound of the lattice's 64-bit
          // keys. That is said, naming the option, not labeled wrongly.
          try {
            labels_of(component, backend, variants[k]);
            ADD_FAILURE() << "far components at " << at << ": expected the lattice bound's Option_error";
          } catch (const sml::Option_error& e) {
            EXPECT_NE(std::string(e.what()).find("too small for the scene"), std::string::npos) << e.what();
          }
          continue;
        }
        const Labels c = labels_of(component, backend, variants[k]);
        EXPECT_TRUE(same_posteriors(reference[k], c)) << "far components at " << at << ", " << variants[k];
        EXPECT_EQ(differing(reference[k].labels, c.labels), 0u) << "far components at " << at << ", " << variants[k];
      }
    }
  }
}

TEST(Far_vertices_labels, UtmScaleSceneWithAndWithoutAStrayVertexAtTheOrigin)
{
  const World& w = clean_world();
  const Eigen::Vector3d offset(500000, 5000000, 100);
  const fs::path clean = write_scene("clean", w, Eigen::Vector3d::Zero());
  const fs::path utm = write_scene("utm", w, offset);
  const fs::path stray = write_scene("utm_stray", w, offset, {Eigen::Vector3d::Zero()});
  EXPECT_EQ(sml::read_scene(stray).origin, sml::read_scene(utm).origin);
  for (const sml::Visibility_backend backend : backends) {
    const Labels reference = labels_of(clean, backend);
    const Labels translated = labels_of(utm, backend);
    const Labels with_stray = labels_of(stray, backend);
    const std::size_t moved = differing(reference.labels, translated.labels);
    std::printf("[ utm ] %s: %zu of %zu labels differ from the untranslated scene's\n", name_of(backend), moved,
                reference.labels.size());
    EXPECT_LE(moved, 2u) << "translated scene (" << name_of(backend) << ")";
    EXPECT_TRUE(same_posteriors(translated, with_stray)) << "stray vertex at 0,0,0 (" << name_of(backend) << ")";
    EXPECT_EQ(differing(translated.labels, with_stray.labels), 0u) << "stray vertex at 0,0,0 (" << name_of(backend) << ")";
  }
  fs::remove_all(root());
}

} // namespace

} // namespace sml_far_vertices_labels_test
