// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/data_term.h>
#include <sml/error.h>
#include <sml/io/likelihood_io.h>
#include <sml/likelihood_source.h>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>

namespace sml {

std::size_t Class_evidence::num_unseen() const
{
  std::size_t n = 0;
  for (float a : seen_area)
    if (!(a > 0.f)) ++n;
  return n;
}

namespace internal {

/// The camera of a view at the resolution of its likelihood image.
/// \throws Input_error when the image is not a uniform scaling of the camera.
Camera camera_for_image(const View& view, int width, int height, const std::filesystem::path& file)
{
  const Camera& cam = view.camera;
  if (width == cam.width && height == cam.height) return cam;
  // A uniform factor s, both sides rounded to whole pixels the same way: both
  // down (floor, as PyTorch's interpolate), both up (ceil, as pyrDown) or both
  // to the nearest. Rounding one side down and the other up would let a map
  // one pixel off the camera's aspect (320x241 for 640x480) through.
  const double W = cam.width, H = cam.height, w = width, h = height;
  // The factors s each rounding allows are intervals, half-open for floor and
  // ceil (strict <), closed for the nearest; the map fits when they meet.
  const auto meet = [](double lo1, double hi1, double lo2, double hi2, bool closed) {
    const double lo = std::max(lo1, lo2), hi = std::min(hi1, hi2);
    return closed ? lo <= hi * (1.0 + 1e-12) : lo < hi;
  };
  const bool uniform = meet(w / W, (w + 1) / W, h / H, (h + 1) / H, false) ||                 // floor
                       meet((w - 1) / W, w / W, (h - 1) / H, h / H, false) ||                 // ceil
                       meet((w - 0.5) / W, (w + 0.5) / W, (h - 0.5) / H, (h + 0.5) / H, true);  // nearest
  if (!uniform)
    throw Input_error(file, "image is " + std::to_string(width) + "x" + std::to_string(height) +
                                " but camera " + std::to_string(cam.id) + " is " + std::to_string(cam.width) + "x" +
                                std::to_string(cam.height) + "; expected the same size or a uniform scaling of it");
  return cam.scaled_to(width, height);
}

namespace {

/// What one view contributes: the facets it sees, each with its summed class
/// likelihoods, in the order of first appearance in the buffer.
struct View_contribution
{
  std::size_t view = 0;
  View_coverage coverage;
  std::vector<std::uint32_t> faces;
  std::vector<double> mass;  // faces.size() x C
  std::vector<float> area;   // faces.size()
  /// Some pixel of the view gave a class a score above zero. A view without
  /// any (all-zero scores, all "unknown" labels) sees no face: its areas are
  /// not added, so a face seen only by such views counts as unseen.
  bool has_evidence = false;
};

/// Adds `weight * score(x, y, c)` to `out[c]` for every class, with the
/// conventions of Likelihood_image::accumulate but in double (uint8 scores
/// as their byte values: the caller divides by 255). A float32 score
/// times a pixel count (< 2^62) times an area stays far inside the range of a
/// double (about 1e308; the largest float is 3.4e38), and a float's smallest
/// subnormal (1.4e-45) times the smallest sub-pixel area is still a normal
/// double: every finite score file sums without overflow or underflow, so
/// scaling every score by a power of two scales every sum by exactly that
/// factor, and the per-facet normalisation then gives the same bits (a factor
/// that is not a power of two changes the scores themselves, by the rounding
/// of float32, and the sums by the same relative amount). Float sums, as
/// before, overflowed to infinity from about 1e38 / pixels per facet.
inline void add_scores(const Likelihood_image& image, const std::uint8_t* bytes, int x, int y, double weight,
                       double* out)
{
  const int C = image.num_classes();
  const std::size_t p = std::size_t(y) * std::size_t(image.width()) + std::size_t(x);
  switch (image.storage()) {
  case Likelihood_image::Storage::float32: {
    const std::uint8_t* src = bytes + p * C * 4;
    for (int c = 0; c < C; ++c) {
      float v;
      std::memcpy(&v, src + 4 * c, 4);
      out[c] += weight * double(v);
    }
    return;
  }
  case Likelihood_image::Storage::float16: {
    const std::uint8_t* src = bytes + p * C * 2;
    for (int c = 0; c < C; ++c) {
      std::uint16_t h;
      std::memcpy(&h, src + 2 * c, 2);
      out[c] += weight * double(internal::half_to_float(h));
    }
    return;
  }
  case Likelihood_image::Storage::uint8: {
    // The byte values themselves: whole pixels then sum to integers, exact,
    // so equal evidence stays equal; the view's sums are divided by 255 at
    // its end (accumulate_view).
    const std::uint8_t* src = bytes + p * C;
    for (int c = 0; c < C; ++c) out[c] += weight * double(src[c]);
    return;
  }
  case Likelihood_image::Storage::hard_labels: {
    const int label = bytes[p];
    if (label == 255) return;
    const double confidence = double(image.hard_confidence);
    if (C == 1) {
      out[0] += weight * confidence;
      return;
    }
    const double other = weight * ((1.0 - confidence) / double(C - 1));
    for (int c = 0; c < C; ++c) out[c] += other;
    out[label] += weight * confidence - other;
    return;
  }
  }
}

/// A per-face slot index, reused across the views one token handles; reset
/// through the list of touched faces, so its cost is O(visible faces) per view.
struct Slot_map
{
  std::vector<std::int32_t> slot;
  explicit Slot_map(std::size_t faces) : slot(faces, -1) {}
};

void accumulate_view(const Likelihood_image& image, const Face_id_buffer& buffer, int C, Slot_map& slots,
                     View_contribution& out)
{
  const std::uint8_t* bytes = image.bytes().data();
  auto slot_of = [&](std::uint32_t f) -> std::int32_t {
    std::int32_t& s = slots.slot[f];
    if (s < 0) {
      s = static_cast<std::int32_t>(out.faces.size());
      out.faces.push_back(f);
      out.mass.resize(out.mass.size() + C, 0.0);
      out.area.push_back(0.f);
    }
    return s;
  };
  std::size_t covered = 0;
  for (int y = 0; y < buffer.height; ++y) {
    const std::int32_t* row = buffer.face.data() + std::size_t(y) * buffer.width;
    for (int x = 0; x < buffer.width; ++x) {
      const std::int32_t f = row[x];
      if (f < 0) continue;
      ++covered;
      const std::int32_t s = slot_of(static_cast<std::uint32_t>(f));
      add_scores(image, bytes, x, y, 1.0, out.mass.data() + std::size_t(s) * C);
      out.area[s] += 1.f;
    }
  }
  for (const Subpixel_face& sp : buffer.subpixel_faces) {
    const std::int32_t s = slot_of(sp.face);
    add_scores(image, bytes, sp.x, sp.y, double(sp.area), out.mass.data() + std::size_t(s) * C);
    out.area[s] += sp.area;
  }
  if (image.storage() == Likelihood_image::Storage::uint8)
    for (double& m : out.mass) m /= 255.0;
  out.has_evidence = std::any_of(out.mass.begin(), out.mass.end(), [](double m) { return m > 0.0; });
  out.coverage.evidence = out.has_evidence;
  for (std::uint32_t f : out.faces) slots.slot[f] = -1;
  out.coverage.covered_pixels = covered;
  out.coverage.visible_faces = out.faces.size();
  out.coverage.subpixel_faces = buffer.subpixel_faces.size();
}

} // namespace
} // namespace internal

Class_evidence accumulate_class_evidence(const std::vector<View>& views, int num_classes,
                                         const Visibility_context& visibility, const Data_term_options& options)
{
  const int C = num_classes;
  const std::size_t F = visibility.triangles().num_faces();
  const std::shared_ptr<const Likelihood_source> source =
    options.likelihoods ? options.likelihoods : std::make_shared<File_likelihood_source>(options.palette);
  Class_evidence ev;
  ev.num_classes = C;
  ev.mass.assign(F * std::size_t(C), 0.0);
  ev.seen_area.assign(F, 0.f);
  if (options.count_views) ev.view_count.assign(F, 0);
  ev.views.resize(views.size());

  // Slot maps are large (4 bytes per face); keep one per token in flight.
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<internal::Slot_map>> pool;
  auto take_slots = [&]() {
    std::lock_guard<std::mutex> lock(pool_mutex);
    if (pool.empty()) return std::make_unique<internal::Slot_map>(F);
    auto s = std::move(pool.back());
    pool.pop_back();
    return s;
  };
  auto give_slots = [&](std::unique_ptr<internal::Slot_map> s) {
    std::lock_guard<std::mutex> lock(pool_mutex);
    pool.push_back(std::move(s));
  };

  // The mesh's key, once for every view (a few milliseconds per million faces).
  std::optional<Mesh_digest> digest;
  if (options.visibility_cache) digest = mesh_digest(visibility.triangles());

  std::size_t next = 0, done = 0;
  const std::size_t tokens = std::size_t(tbb::this_task_arena::max_concurrency()) + 1;
  // The contributions are owned here, not by the pipeline: only view indices
  // travel between the filters. When a view throws (a bad likelihood file),
  // oneTBB cancels the pipeline without destroying the items in flight, which
  // leaked them when they were shared_ptrs (found by LeakSanitizer).
  std::vector<std::unique_ptr<internal::View_contribution>> contributions(views.size());
  tbb::parallel_pipeline(
    tokens,
    tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                        [&](tbb::flow_control& fc) -> std::size_t {
                                          if (next >= views.size()) {
                                            fc.stop();
                                            return 0;
                                          }
                                          return next++;
                                        }) &
      tbb::make_filter<std::size_t, std::size_t>(
        tbb::filter_mode::parallel,
        [&](std::size_t v) -> std::size_t {
          contributions[v] = std::make_unique<internal::View_contribution>();
          internal::View_contribution* out = contributions[v].get();
          out->view = v;
          const View& view = views[v];
          out->coverage.name = view.name;
          std::optional<Likelihood_image> loaded = source->load(v, view, C);
          if (!loaded) return v;
          Likelihood_image& image = *loaded;
          image.hard_confidence = options.hard_confidence;
          const Camera cam = internal::camera_for_image(view, image.width(), image.height(), source->origin(v, view));
          Face_id_buffer buffer;
          if (options.visibility_cache) {
            Visibility_cache::Result cached =
              options.visibility_cache->render(visibility, *digest, view.name, v, cam, view.pose, options.visibility);
            buffer = std::move(cached.buffer);
            out->coverage.visibility_cache = cached.outcome;
            out->coverage.visibility_cache_problem = std::move(cached.problem);
          } else {
            buffer = visibility.render(cam, view.pose, options.visibility);
          }
          out->coverage.width = image.width();
          out->coverage.height = image.height();
          out->coverage.used = true;
          auto slots = take_slots();
          internal::accumulate_view(image, buffer, C, *slots, *out);
          give_slots(std::move(slots));
          return v;
        }) &
      tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t v) {
        const std::unique_ptr<internal::View_contribution> c = std::move(contributions[v]);
        // Views are added in scene order: the sums do not depend on the threads.
        // A view without evidence adds nothing, not even the area it sees.
        for (std::size_t i = 0; c->has_evidence && i < c->faces.size(); ++i) {
          const std::size_t f = c->faces[i];
          double* dst = ev.mass.data() + f * C;
          const double* src = c->mass.data() + i * C;
          for (int l = 0; l < C; ++l) dst[l] += src[l];
          ev.seen_area[f] += c->area[i];
        }
        if (c->has_evidence && options.count_views)  // its own loop: nothing added to the one above when off
          for (std::size_t i = 0; i < c->faces.size(); ++i) ev.view_count[c->faces[i]] += c->area[i] > 0.f ? 1 : 0;
        ev.views[c->view] = std::move(c->coverage);
        ++done;
        if (options.progress) options.progress(done, views.size());
      }));
  return ev;
}

Class_evidence class_evidence_of_triangles(const Triangle_arrays& triangles, const std::vector<View>& views,
                                           const std::vector<Class_info>& classes, const Data_term_options& options)
{
  const Visibility_context visibility(triangles);
  Data_term_options data = options;
  if (data.palette.empty())
    for (const Class_info& c : classes) data.palette.push_back(c.rgb);
  return accumulate_class_evidence(views, static_cast<int>(classes.size()), visibility, data);
}

} // namespace sml
