// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/data_term.h>
#include <sml/error.h>
#include <sml/internal/object_pool.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tile_jobs.h>
#include <sml/io/likelihood_io.h>
#include <sml/likelihood_source.h>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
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
                     View_evidence& out)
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

namespace internal {

void write_view_coverage(Message_writer& w, const View_coverage& c)
{
  w.string(c.name).value(std::int32_t(c.width)).value(std::int32_t(c.height));
  w.value(std::uint64_t(c.covered_pixels)).value(std::uint64_t(c.visible_faces)).value(std::uint64_t(c.subpixel_faces));
  w.value(std::uint8_t(c.used)).value(std::uint8_t(c.evidence)).value(std::uint8_t(c.visibility_cache));
  w.string(c.visibility_cache_problem);
}

View_coverage read_view_coverage(Message_reader& r)
{
  View_coverage c;
  c.name = r.string();
  c.width = r.value<std::int32_t>();
  c.height = r.value<std::int32_t>();
  c.covered_pixels = std::size_t(r.value<std::uint64_t>());
  c.visible_faces = std::size_t(r.value<std::uint64_t>());
  c.subpixel_faces = std::size_t(r.value<std::uint64_t>());
  c.used = r.value<std::uint8_t>() != 0;
  c.evidence = r.value<std::uint8_t>() != 0;
  c.visibility_cache = Visibility_cache_outcome(r.value<std::uint8_t>());
  c.visibility_cache_problem = r.string();
  return c;
}

namespace {

/// A view's failure, carried to the process that adds the views (and from it
/// to every process), then thrown there as the same exception.
struct View_failure
{
  enum Kind : std::uint8_t { input, option, output, memory, other };
  Kind kind = other;
  std::string text;          // what(); for input: the message after "<file>[:<line>]: "
  std::string file, parameter;
  std::uint64_t line = 0;

  static View_failure of_current_exception()
  {
    View_failure f;
    try {
      throw;
    } catch (const Input_error& e) {
      f.kind = input;
      f.file = e.file().string();
      f.line = e.line();
      const std::string prefix = f.file + (f.line > 0 ? ":" + std::to_string(f.line) : std::string()) + ": ";
      const std::string what = e.what();
      f.text = what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size()) : what;
    } catch (const Option_error& e) {
      f.kind = option;
      f.parameter = e.parameter();
      f.text = e.message();
    } catch (const Output_error& e) {
      f.kind = output;
      f.text = e.what();
    } catch (const std::bad_alloc&) {
      f.kind = memory;
    } catch (const std::exception& e) {
      f.text = e.what();
    } catch (...) {
      f.text = "unknown exception";
    }
    return f;
  }
  [[noreturn]] void raise() const
  {
    switch (kind) {
    case input: throw Input_error(file, std::size_t(line), text);
    case option: throw Option_error(parameter, text);
    case output: throw Output_error(text);
    case memory: throw std::bad_alloc();
    case other: break;
    }
    throw std::runtime_error(text);
  }
  void write(Message_writer& w) const
  {
    w.value(std::uint8_t(kind)).string(text).string(file).string(parameter).value(line);
  }
  static View_failure read(Message_reader& r)
  {
    View_failure f;
    f.kind = Kind(r.value<std::uint8_t>());
    f.text = r.string();
    f.file = r.string();
    f.parameter = r.string();
    f.line = r.value<std::uint64_t>();
    return f;
  }
};

/// A view's contribution (or its failure) as a message to the process that adds the views.
Message encode_contribution(const View_evidence& c, const std::optional<View_failure>& failure)
{
  Message_writer w;
  w.value(std::uint64_t(c.view)).value(std::uint8_t(failure ? 1 : 0));
  if (failure) {
    failure->write(w);
    return w.take();
  }
  write_view_coverage(w, c.coverage);
  w.value(std::uint8_t(c.has_evidence)).vector(c.faces).vector(c.mass).vector(c.area);
  return w.take();
}

std::unique_ptr<View_evidence> decode_contribution(const Message& m, std::size_t view, std::size_t F, int C,
                                                       std::optional<View_failure>& failure)
{
  Message_reader r(m);
  auto c = std::make_unique<View_evidence>();
  c->view = std::size_t(r.value<std::uint64_t>());
  if (c->view != view)
    throw std::logic_error("data term: the contribution of view " + std::to_string(c->view) + " came for view " +
                           std::to_string(view));
  if (r.value<std::uint8_t>() != 0) {
    failure = View_failure::read(r);
    return c;
  }
  c->coverage = read_view_coverage(r);
  c->has_evidence = r.value<std::uint8_t>() != 0;
  c->faces = r.vector<std::uint32_t>();
  c->mass = r.vector<double>();
  c->area = r.vector<float>();
  const bool consistent = c->mass.size() == c->faces.size() * std::size_t(C) && c->area.size() == c->faces.size() &&
                          std::all_of(c->faces.begin(), c->faces.end(), [F](std::uint32_t f) { return f < F; });
  if (!consistent || !r.at_end())
    throw std::logic_error("data term: the contribution of view " + std::to_string(view) + " is malformed");
  return c;
}

} // namespace
} // namespace internal

void add_view_evidence(Class_evidence& ev, const View_evidence& c)
{
  const std::size_t C = std::size_t(ev.num_classes), F = ev.seen_area.size();
  const bool fits = c.view < ev.views.size() && c.mass.size() == c.faces.size() * C &&
                    c.area.size() == c.faces.size() && ev.mass.size() == F * C &&
                    (ev.view_count.empty() || ev.view_count.size() == F) &&
                    std::all_of(c.faces.begin(), c.faces.end(), [F](std::uint32_t f) { return f < F; });
  if (!fits)
    throw std::invalid_argument("data term: the part of view " + std::to_string(c.view) + " does not fit the evidence (" +
                                std::to_string(ev.views.size()) + " views, " + std::to_string(F) + " faces, " +
                                std::to_string(C) + " classes)");
  // A view without evidence adds nothing, not even the area it sees.
  for (std::size_t i = 0; c.has_evidence && i < c.faces.size(); ++i) {
    const std::size_t f = c.faces[i];
    double* dst = ev.mass.data() + f * C;
    const double* src = c.mass.data() + i * C;
    for (std::size_t l = 0; l < C; ++l) dst[l] += src[l];
    ev.seen_area[f] += c.area[i];
  }
  if (c.has_evidence && !ev.view_count.empty())  // its own loop: nothing added to the one above when off
    for (std::size_t i = 0; i < c.faces.size(); ++i) ev.view_count[c.faces[i]] += c.area[i] > 0.f ? 1 : 0;
  ev.views[c.view] = c.coverage;
}

Class_evidence accumulate_class_evidence(const std::vector<View>& views, int num_classes,
                                         const Visibility_context& visibility, const Data_term_options& options)
{
  const int C = num_classes;
  const std::size_t F = visibility.triangles().num_faces();
  const std::shared_ptr<const Likelihood_source> source =
    options.likelihoods ? options.likelihoods : std::make_shared<File_likelihood_source>(options.palette);
  // The processes (process_group.h): view v is read and rendered by process
  // view_owner(v, P), which sends each process the part of it for the faces
  // that process adds (faces_begin: contiguous ranges of the face index).
  // Each process adds its faces' parts of every view in scene order (the
  // serial order, so each face's sums are the single process's bit for bit),
  // and the ranges are then gathered into every process. One process: as always.
  internal::Process_group& group = internal::current_process_group();
  const int P = group.size(), me = group.rank();
  const bool distributed = P > 1;
  Class_evidence ev;
  ev.num_classes = C;
  ev.views.resize(views.size());
  if (!options.view_sink) {  // a sink takes the parts: nothing to add them to
    ev.mass.assign(F * std::size_t(C), 0.0);
    ev.seen_area.assign(F, 0.f);
    if (options.count_views) ev.view_count.assign(F, 0);
  }

  // Slot maps are large (4 bytes per face); keep one per token in flight.
  internal::Object_pool<internal::Slot_map> slot_maps;

  if (!options.views_read.empty() && options.views_read.size() != views.size())
    throw std::invalid_argument("data term: views_read has " + std::to_string(options.views_read.size()) +
                                " entries for " + std::to_string(views.size()) + " views");
  if (options.view_sink && distributed)
    throw std::invalid_argument("data term: a view sink runs on one process");

  // The mesh's key, once for every view (a few milliseconds per million faces).
  std::optional<Mesh_digest> digest;
  if (options.visibility_cache) digest = mesh_digest(visibility.triangles());

  // One view read, rendered and summed per facet.
  const auto contribute = [&](std::size_t v, View_evidence& out) {
    out.view = v;
    const View& view = views[v];
    out.coverage.name = view.name;
    if (!options.views_read.empty() && !options.views_read[v]) return;  // not this part's view
    std::optional<Likelihood_image> loaded = source->load(v, view, C);
    if (!loaded) return;
    Likelihood_image& image = *loaded;
    image.hard_confidence = options.hard_confidence;
    const Camera cam = internal::camera_for_image(view, image.width(), image.height(), source->origin(v, view));
    Face_id_buffer buffer;
    if (options.visibility_cache) {
      Visibility_cache::Result cached =
        options.visibility_cache->render(visibility, *digest, view.name, v, cam, view.pose, options.visibility);
      buffer = std::move(cached.buffer);
      out.coverage.visibility_cache = cached.outcome;
      out.coverage.visibility_cache_problem = std::move(cached.problem);
    } else {
      buffer = visibility.render(cam, view.pose, options.visibility);
    }
    out.coverage.width = image.width();
    out.coverage.height = image.height();
    out.coverage.used = true;
    auto slots = slot_maps.take([F] { return std::make_unique<internal::Slot_map>(F); });
    internal::accumulate_view(image, buffer, C, *slots, out);
    slot_maps.give(std::move(slots));
  };
  // Views are added in scene order: the sums do not depend on the threads or
  // the processes. A view without evidence adds nothing, not even the area it sees.
  std::size_t done = 0;
  const auto add = [&](View_evidence& c) {
    if (options.view_sink) {
      ev.views[c.view] = c.coverage;
      options.view_sink(std::move(c));
    } else {
      add_view_evidence(ev, c);
    }
    ++done;
    if (options.progress) options.progress(done, views.size());
  };

  std::size_t next = 0;
  const std::size_t tokens = std::size_t(tbb::this_task_arena::max_concurrency()) + 1;
  // The contributions are owned here, not by the pipeline: only view indices
  // travel between the filters. When a view throws (a bad likelihood file),
  // oneTBB cancels the pipeline without destroying the items in flight, which
  // leaked them when they were shared_ptrs (found by LeakSanitizer).
  std::vector<std::unique_ptr<View_evidence>> contributions(views.size());
  // With several processes a view's failure does not cancel the pipeline: it
  // travels to every process in the view's parts, so that every process takes
  // part in the same messages; the first failure in view order is thrown by
  // every process after the exchange.
  std::vector<std::optional<internal::View_failure>> failures(distributed ? views.size() : 0);
  std::optional<internal::View_failure> first_failure;

  // Several processes: the exchange runs on a thread of its own, in view
  // order: for a view of this process it takes the view's parts from the
  // pipeline, sends the others theirs and adds its own; for another's view it
  // receives its part from the owner and adds it. The pipeline's threads never
  // wait for a message, so they render this process's next views meanwhile
  // (when they did, the processes went in lockstep, one rendering while the
  // other waited). At most `tokens` views' parts wait for the exchange.
  struct Ready_view
  {
    std::size_t view = 0;
    std::vector<View_evidence> parts;  // by process
    std::optional<internal::View_failure> failure;
  };
  std::mutex ready_mutex;
  std::condition_variable ready_changed;
  std::deque<Ready_view> ready;
  bool exchange_failed = false;
  std::exception_ptr exchange_error;
  const auto exchange = [&] {
    try {
      for (std::size_t v = 0; v < views.size(); ++v) {
        const int owner = internal::view_owner(v, P);
        View_evidence mine;
        std::optional<internal::View_failure> failure;
        if (owner == me) {
          Ready_view r;
          {
            std::unique_lock<std::mutex> lock(ready_mutex);
            ready_changed.wait(lock, [&] { return !ready.empty(); });
            r = std::move(ready.front());
            ready.pop_front();
          }
          ready_changed.notify_all();
          if (r.view != v)
            throw std::logic_error("data term: view " + std::to_string(r.view) + " came for view " + std::to_string(v));
          for (int q = 0; q < P; ++q)
            if (q != me)
              group.send(q, internal::Message_tag::view_contribution,
                         internal::encode_contribution(r.parts[std::size_t(q)], r.failure));
          mine = std::move(r.parts[std::size_t(me)]);
          failure = std::move(r.failure);
        } else {
          mine = std::move(*internal::decode_contribution(
            group.receive(owner, internal::Message_tag::view_contribution), v, F, C, failure));
        }
        if (failure) {
          if (!first_failure) first_failure = std::move(failure);
          continue;
        }
        if (!first_failure) add(mine);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(ready_mutex);
      exchange_error = std::current_exception();
      exchange_failed = true;  // the pipeline stops waiting for room, and its views are dropped
      ready.clear();
    }
    ready_changed.notify_all();
  };
  // A view of this process, split by the processes that add its faces (or its failure).
  const auto split = [&](std::size_t v) {
    Ready_view r;
    r.view = v;
    r.parts.resize(std::size_t(P));
    const std::unique_ptr<View_evidence> c = std::move(contributions[v]);
    r.failure = std::move(failures[v]);
    for (View_evidence& part : r.parts) {
      part.view = v;
      part.coverage = c->coverage;
      part.has_evidence = c->has_evidence;
    }
    if (r.failure) return r;
    try {
      std::vector<std::size_t> count(std::size_t(P), 0);
      for (const std::uint32_t f : c->faces) ++count[std::size_t(internal::face_owner(f, F, P))];
      for (int q = 0; q < P; ++q) {
        r.parts[std::size_t(q)].faces.reserve(count[std::size_t(q)]);
        r.parts[std::size_t(q)].mass.reserve(count[std::size_t(q)] * std::size_t(C));
        r.parts[std::size_t(q)].area.reserve(count[std::size_t(q)]);
      }
      for (std::size_t i = 0; i < c->faces.size(); ++i) {
        View_evidence& part = r.parts[std::size_t(internal::face_owner(c->faces[i], F, P))];
        part.faces.push_back(c->faces[i]);
        part.mass.insert(part.mass.end(), c->mass.begin() + std::ptrdiff_t(i * std::size_t(C)),
                         c->mass.begin() + std::ptrdiff_t((i + 1) * std::size_t(C)));
        part.area.push_back(c->area[i]);
      }
    } catch (...) {  // out of memory: the view's failure, for every process
      r.failure = internal::View_failure::of_current_exception();
      for (View_evidence& part : r.parts) {
        std::vector<std::uint32_t>().swap(part.faces);
        std::vector<double>().swap(part.mass);
        std::vector<float>().swap(part.area);
      }
    }
    return r;
  };
  std::thread exchanger;
  if (distributed) exchanger = std::thread(exchange);
  // Several processes: the filters keep every failure as data, so the
  // pipeline ends normally and the exchange with it. Should it throw all the
  // same (a lock that fails), the exchange may wait for a message that will
  // never come, and cannot be interrupted: the process ends here, and mpirun
  // ends the others (a dead process: doc/scale_out.md, "Logs and errors").
  try {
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
            if (internal::view_owner(v, P) != me) return v;  // another process's view
            contributions[v] = std::make_unique<View_evidence>();
            if (!distributed) {
              contribute(v, *contributions[v]);
              return v;
            }
            try {
              contribute(v, *contributions[v]);
            } catch (...) {
              failures[v] = internal::View_failure::of_current_exception();
            }
            return v;
          }) &
        tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t v) {
          if (!distributed) {
            add(*contributions[v]);
            contributions[v].reset();
            return;
          }
          if (internal::view_owner(v, P) != me) return;  // the exchange receives its part
          Ready_view r = split(v);
          std::unique_lock<std::mutex> lock(ready_mutex);
          ready_changed.wait(lock, [&] { return exchange_failed || ready.size() < tokens; });
          if (!exchange_failed) ready.push_back(std::move(r));
          lock.unlock();
          ready_changed.notify_all();
        }));
  } catch (...) {
    if (exchanger.joinable()) std::terminate();
    throw;
  }
  if (!distributed) return ev;
  exchanger.join();
  if (exchange_error) std::rethrow_exception(exchange_error);
  // Every process saw every view's failure: all throw the first, in view order.
  if (first_failure) {
    internal::mark_failure_shared();  // every process throws it: process 0 says it
    first_failure->raise();
  }
  // Each process's range of faces, to every process, in place (no copy of
  // the faces x classes sums: 1.4 GB at 20M faces and 4 classes).
  for (int p = 0; p < P; ++p) {
    const std::size_t b = internal::faces_begin(p, F, P), e = internal::faces_begin(p + 1, F, P);
    group.broadcast_bytes(ev.mass.data() + b * std::size_t(C), (e - b) * std::size_t(C) * sizeof(double), p);
    group.broadcast_bytes(ev.seen_area.data() + b, (e - b) * sizeof(float), p);
    if (!ev.view_count.empty())
      group.broadcast_bytes(ev.view_count.data() + b, (e - b) * sizeof(ev.view_count[0]), p);
  }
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
