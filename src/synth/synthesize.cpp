// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/synth/synthesize.h>

#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/internal/stopwatch.h>
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>

#include "synth/classifier_model.h"
#include "synth/patch_mesh.h"
#include "synth/procedural_noise.h"
#include "synth/scene_layout.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sml {
namespace synth {

namespace {

constexpr int C = num_synth_classes;

using sml::internal::Stopwatch;

std::vector<Class_info> synth_classes()
{
  std::vector<Class_info> classes(C);
  classes[ground] = {ground, "ground", {{128, 64, 128}}, Class_orientation::up};
  classes[wall] = {wall, "wall", {{180, 120, 90}}, Class_orientation::horizontal};
  classes[vegetation] = {vegetation, "vegetation", {{60, 160, 40}}, Class_orientation::none};
  classes[other] = {other, "other", {{230, 200, 40}}, Class_orientation::none};
  return classes;
}

// World-to-camera rotation of a camera at `position` looking at `target`,
// x to the right and y down in the image (COLMAP), the horizon level.
Pose look_at_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& target)
{
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX(); // looking straight up or down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose pose;
  pose.R.row(0) = x.transpose();
  pose.R.row(1) = y.transpose();
  pose.R.row(2) = z.transpose();
  pose.t = -pose.R * position;
  return pose;
}

std::vector<View> make_views(const std::vector<internal::Camera_spot>& spots, const Synth_options& options)
{
  const std::uint64_t key = internal::hash_key(options.seed, 0xCA3E5Aull);
  std::vector<View> views(spots.size());
  for (std::size_t i = 0; i < spots.size(); ++i) {
    View& v = views[i];
    v.image_id = int(i) + 1;
    char name[32];
    std::snprintf(name, sizeof name, "view_%03d", int(i));
    v.stem = name;
    v.name = v.stem + ".jpg";
    Camera& cam = v.camera;
    cam.id = int(i) + 1;
    cam.width = options.width;
    cam.height = options.height;
    // About 67 degrees of horizontal field at eye height, 75 from a drone.
    const double f = options.width * (spots[i].drone ? 0.65 : 0.75) * internal::uniform(key, 2 * i, 0.95, 1.05);
    const double cx = 0.5 * options.width, cy = 0.5 * options.height;
    if (i % 4 == 3) {
      // One view in four with a little barrel distortion, so that the
      // distortion code of every stage is exercised.
      cam.model = Camera_model::simple_radial;
      cam.params = {f, cx, cy, internal::uniform(key, 2 * i + 1, -0.04, -0.01)};
    } else {
      cam.model = Camera_model::pinhole;
      cam.params = {f, f, cx, cy};
    }
    v.pose = look_at_pose(spots[i].position, spots[i].target);
  }
  return views;
}

void check_options(const Synth_options& o)
{
  if (o.faces < 100 || o.faces > 20000000) throw std::invalid_argument("synthesize: faces must be in [100, 2e7]");
  if (o.views < 1) throw std::invalid_argument("synthesize: at least one view is needed");
  if (o.width < 16 || o.height < 16) throw std::invalid_argument("synthesize: images must be at least 16x16");
  if (!(o.difficulty >= 0.0) || !std::isfinite(o.difficulty))
    throw std::invalid_argument("synthesize: difficulty must be a finite number >= 0");
  if (!(o.confusion >= 0.0) || !std::isfinite(o.confusion))
    throw std::invalid_argument("synthesize: confusion must be a finite number >= 0");
}

Synthetic_scene make_scene(const Synth_options& options, std::vector<std::pair<std::string, double>>* seconds)
{
  check_options(options);
  Stopwatch clock;
  Synthetic_scene scene;
  internal::Scene_layout layout = internal::make_scene_layout(options);
  internal::Tessellation_options tess;
  tess.target_faces = options.faces;
  tess.detail_key = internal::hash_key(options.seed, 0xDE7A11ull);
  scene.mesh = internal::tessellate_patches(layout.patches, tess, scene.gt_faces);
  scene.classes = synth_classes();
  if (seconds) seconds->emplace_back("geometry", clock.lap());
  scene.views = make_views(layout.cameras, options);
  scene.face_logits =
      internal::compute_face_logits(scene.mesh, scene.gt_faces, layout.shades, options, internal::Classifier_model());
  if (seconds) seconds->emplace_back("surface noise", clock.lap());
  return scene;
}

} // namespace

bool parse_preset(const std::string& name, Preset& preset)
{
  for (Preset p : {Preset::street, Preset::fountain, Preset::courtyard, Preset::failure})
    if (name == preset_name(p)) {
      preset = p;
      return true;
    }
  return false;
}

const char* preset_name(Preset preset)
{
  switch (preset) {
  case Preset::street: return "street";
  case Preset::fountain: return "fountain";
  case Preset::courtyard: return "courtyard";
  case Preset::failure: return "failure";
  }
  return "unknown";
}

bool parse_difficulty_level(const std::string& name, Difficulty_level& level)
{
  for (Difficulty_level l : {Difficulty_level::base, Difficulty_level::hard, Difficulty_level::harder})
    if (name == difficulty_level_name(l)) {
      level = l;
      return true;
    }
  return false;
}

const char* difficulty_level_name(Difficulty_level level)
{
  switch (level) {
  case Difficulty_level::base: return "base";
  case Difficulty_level::hard: return "hard";
  case Difficulty_level::harder: return "harder";
  }
  return "unknown";
}

double level_confusion(Preset preset, Difficulty_level level)
{
  // Calibrated by measurement (doc/synthesizer.md, "Harder scenes";
  // doc/experiments/calibrate_levels.py): the factor that lowers the argmax pixel accuracy of
  // seed 1 (200,000 faces, 10 views of 800 x 600) by 0.055 (hard: street 0.606 -> 0.55) and by
  // 0.15 (harder: street -> 0.455) from the preset's own. failure, street's geometry with a
  // broken ground class, takes street's factors (its base is 0.42; -0.15 is out of reach).
  struct Row { double hard, harder; };
  Row row{1.0, 1.0};
  switch (preset) {
  case Preset::street: row = {1.743, 3.365}; break;
  case Preset::fountain: row = {1.517, 2.511}; break;
  case Preset::courtyard: row = {1.747, 3.382}; break;
  case Preset::failure: row = {1.743, 3.365}; break;
  }
  switch (level) {
  case Difficulty_level::base: return 1.0;
  case Difficulty_level::hard: return row.hard;
  case Difficulty_level::harder: return row.harder;
  }
  return 1.0;
}

bool parse_likelihood_dtype(const std::string& name, Likelihood_dtype& dtype)
{
  for (Likelihood_dtype d : {Likelihood_dtype::uint8, Likelihood_dtype::float16, Likelihood_dtype::float32})
    if (name == likelihood_dtype_name(d)) {
      dtype = d;
      return true;
    }
  return false;
}

const char* likelihood_dtype_name(Likelihood_dtype dtype)
{
  switch (dtype) {
  case Likelihood_dtype::uint8: return "uint8";
  case Likelihood_dtype::float16: return "float16";
  case Likelihood_dtype::float32: return "float32";
  }
  return "unknown";
}

Synthetic_scene make_synthetic_scene(const Synth_options& options) { return make_scene(options, nullptr); }

Synthetic_view synthesize_view(const Synthetic_scene& scene, const Visibility_context& context,
                               std::size_t view_index, const Synth_options& options)
{
  const View& view = scene.views.at(view_index);
  Synthetic_view out;
  out.visibility = context.render(view.camera, view.pose);
  const std::size_t n = out.visibility.face.size();
  out.gt.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t f = out.visibility.face[i];
    out.gt[i] = f < 0 ? std::uint8_t(255) : std::uint8_t(scene.gt_faces[std::size_t(f)]);
  }
  out.likelihood = internal::draw_view_likelihoods(out.visibility, scene.face_logits, view_index, options,
                                                   internal::Classifier_model());
  return out;
}

Argmax_face_accumulator::Argmax_face_accumulator(std::size_t num_faces)
  : m_num_faces(num_faces), m_sums(num_faces * C), m_seen(num_faces)
{
  for (auto& s : m_sums) s.store(0, std::memory_order_relaxed);
  for (auto& s : m_seen) s.store(0, std::memory_order_relaxed);
}

void Argmax_face_accumulator::add(const Synthetic_view& view)
{
  const Face_id_buffer& vis = view.visibility;
  const Likelihood_image& lk = view.likelihood;
  if (lk.num_classes() != C || lk.width() != vis.width || lk.height() != vis.height)
    throw std::invalid_argument("Argmax_face_accumulator: likelihood and visibility do not match");
  auto flush = [this](std::int32_t face, const std::uint64_t* sums) {
    const std::size_t f = std::size_t(face);
    for (int c = 0; c < C; ++c) m_sums[f * C + c].fetch_add(sums[c], std::memory_order_relaxed);
    m_seen[f].store(1, std::memory_order_relaxed);
  };
  tbb::parallel_for(0, vis.height, [&](int y) {
    // Runs of one face along a row are summed locally: one atomic add per run, not per pixel.
    std::int32_t run_face = -1;
    std::uint64_t run[C] = {0, 0, 0, 0};
    for (int x = 0; x < vis.width; ++x) {
      const std::int32_t f = vis.at(x, y);
      if (f != run_face) {
        if (run_face >= 0) flush(run_face, run);
        run_face = f;
        for (int c = 0; c < C; ++c) run[c] = 0;
      }
      if (f >= 0)
        for (int c = 0; c < C; ++c) run[c] += std::uint64_t(std::lround(lk.score(x, y, c) * 255.0f));
    }
    if (run_face >= 0) flush(run_face, run);
  });
  for (const Subpixel_face& s : vis.subpixel_faces) {
    std::uint64_t sums[C];
    for (int c = 0; c < C; ++c) sums[c] = std::uint64_t(std::lround(s.area * lk.score(s.x, s.y, c) * 255.0f));
    flush(std::int32_t(s.face), sums);
  }
}

std::vector<int> Argmax_face_accumulator::labels() const
{
  std::vector<int> out(m_num_faces, -1);
  for (std::size_t f = 0; f < m_num_faces; ++f) {
    if (!m_seen[f].load(std::memory_order_relaxed)) continue;
    int best = 0;
    for (int c = 1; c < C; ++c)
      if (m_sums[f * C + c].load(std::memory_order_relaxed) > m_sums[f * C + best].load(std::memory_order_relaxed))
        best = c;
    out[f] = best;
  }
  return out;
}

Synth_summary synthesize_scene(const Synth_options& options, const std::filesystem::path& folder)
{
  Stopwatch total, clock;
  Synth_summary summary;
  Synthetic_scene scene = make_scene(options, &summary.seconds);

  for (const char* sub : {"", "sparse", "likelihoods", "gt"}) create_output_folders(folder / sub);
  for (View& v : scene.views) {
    v.likelihood_path = folder / "likelihoods" / (v.stem + ".npy");
    v.gt_path = folder / "gt" / (v.stem + ".png");
  }
  write_mesh_ply(folder / "mesh.ply", scene.mesh, Eigen::Vector3d::Zero());
  write_classes(folder / "classes.txt", scene.classes);
  write_colmap_text(folder / "sparse", scene.views);
  write_face_labels(folder / "gt_faces.txt", scene.gt_faces);
  summary.seconds.emplace_back("write scene", clock.lap());

  const Visibility_context context(scene.mesh);
  summary.seconds.emplace_back("visibility setup", clock.lap());

  // Views in parallel: each writes its own files, and the argmax sums are
  // order-independent integers, so the thread count changes nothing.
  Argmax_face_accumulator argmax(scene.mesh.number_of_faces());
  std::atomic<long long> render_us{0}, write_us{0};
  std::atomic<std::size_t> labelled_pixels{0}, right_pixels{0};
  tbb::parallel_for(std::size_t(0), scene.views.size(), [&](std::size_t i) {
    Stopwatch view_clock;
    const Synthetic_view sv = synthesize_view(scene, context, i, options);
    render_us += (long long)(view_clock.lap() * 1e6);
    const View& v = scene.views[i];
    const int w = sv.visibility.width, h = sv.visibility.height;
    write_label_png(v.gt_path, w, h, sv.gt);
    const auto* bytes = sv.likelihood.bytes().data();
    switch (options.dtype) {
    case Likelihood_dtype::uint8: write_npy_uint8(v.likelihood_path, h, w, C, bytes); break;
    case Likelihood_dtype::float16:
      write_npy_float16(v.likelihood_path, h, w, C, reinterpret_cast<const std::uint16_t*>(bytes));
      break;
    case Likelihood_dtype::float32:
      write_npy_float32(v.likelihood_path, h, w, C, reinterpret_cast<const float*>(bytes));
      break;
    }
    write_us += (long long)(view_clock.lap() * 1e6);
    argmax.add(sv);
    // The pixel accuracy of the likelihood argmax (first class of largest score) against gt/.
    std::size_t labelled = 0, right = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t g = sv.gt[std::size_t(y) * w + x];
        if (g == 255) continue;
        int best = 0;
        for (int c = 1; c < C; ++c)
          if (sv.likelihood.score(x, y, c) > sv.likelihood.score(x, y, best)) best = c;
        ++labelled;
        if (best == int(g)) ++right;
      }
    labelled_pixels += labelled;
    right_pixels += right;
  });
  summary.seconds.emplace_back("views", clock.lap());
  summary.seconds.emplace_back("views: render + likelihoods (thread-seconds)", double(render_us.load()) * 1e-6);
  summary.seconds.emplace_back("views: write (thread-seconds)", double(write_us.load()) * 1e-6);

  const std::vector<int> labels = argmax.labels();
  summary.faces = scene.mesh.number_of_faces();
  summary.vertices = scene.mesh.number_of_vertices();
  summary.views = int(scene.views.size());
  summary.class_faces.assign(C, 0);
  std::vector<std::size_t> seen_per_class(C, 0), right_per_class(C, 0);
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const int g = scene.gt_faces[f];
    ++summary.class_faces[g];
    if (labels[f] < 0) continue;
    ++seen_per_class[g];
    if (labels[f] == g) ++right_per_class[g];
  }
  std::size_t right = 0;
  summary.argmax_class_recall.assign(C, 0.0);
  for (int c = 0; c < C; ++c) {
    summary.faces_seen += seen_per_class[c];
    right += right_per_class[c];
    if (seen_per_class[c] > 0) summary.argmax_class_recall[c] = double(right_per_class[c]) / seen_per_class[c];
  }
  summary.argmax_face_accuracy = summary.faces_seen > 0 ? double(right) / summary.faces_seen : 0.0;
  summary.labelled_pixels = labelled_pixels.load();
  summary.argmax_pixel_accuracy =
    summary.labelled_pixels > 0 ? double(right_pixels.load()) / double(summary.labelled_pixels) : 0.0;
  summary.seconds.emplace_back("argmax summary", clock.lap());
  summary.seconds.emplace_back("total", total.lap());
  return summary;
}

} // namespace synth
} // namespace sml
