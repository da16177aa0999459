// SPDX-License-Identifier: GPL-3.0-or-later
// The Python module `sml` (its compiled part `sml._sml`): numpy in, numpy out,
// the library's one pipeline (internal::run_labeling) behind it.
#include "convert.h"
#include "option_names.h"  // the program's words of the options
#include "report_json.h"   // report.json's pieces, shared with the sml program
#include "memory_estimate.h"  // --max-memory, as the program estimates it
#include "command.h"          // the program's log (silent here)
#include "view_overlays.h"    // --overlays, the program's pictures
#include "io/input_mesh_order.h"  // Scene.input_vertex / input_faces: labeled.ply's vertices and faces

#include <CLI/CLI.hpp>  // parse_memory_size reports with CLI::ValidationError

#include <sml/atomic_file.h>
#include <sml/data_term.h>
#include <sml/error.h>
#include <sml/evaluation.h>
#include <sml/io/obj_export.h>
#include <sml/internal/run_labeling.h>
#include <sml/io/crs.h>
#include <sml/io/fixed_labels.h>
#include <sml/io/gltf_writer.h>
#include <sml/io/scene_io.h>
#include <sml/io/vertex_labels.h>
#include <sml/label_faces.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/mrf/potts_solver.h>
#include <sml/priors/prior_registry.h>
#include <sml/segmentation.h>
#include <sml/synth/synthesize.h>
#include <sml/visibility.h>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <tbb/info.h>

#include <chrono>
#include <optional>

namespace py = pybind11;

// The program's log and progress bars (demo/sml/progress.cpp, used by the
// overlays): silent in the module; a script reports through `progress=`.
namespace sml::cli {
Global_options& global_options()
{
  static Global_options options = [] {
    Global_options o;
    o.quiet = true;
    return o;
  }();
  return options;
}
void log(const std::string&) {}
void log_verbose(const std::string&) {}
} // namespace sml::cli
using namespace sml;
using namespace sml::python;

namespace {

/// A vector moved into a NumPy array (no copy): the array owns it.
template <typename T>
py::array_t<T> to_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape)
{
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), owner);
}

/// What sml.label returns.
struct Result
{
  py::array labels, posteriors;
  py::object energy = py::none();  ///< None with method='argmax' (no energy)
  /// face_visibility=True: (F,) uint32 views with evidence per face, (F,) float32 visible pixels; else None.
  py::object view_count = py::none(), visible_area = py::none();
  py::object vertex_labels = py::none();  ///< vertex_labels=True: (V,) int32; else None
  py::dict report;
};

/// A scene held by Python: its mesh stays where read_scene put it.
struct Py_scene
{
  std::shared_ptr<Scene> scene;
  Mesh_read_report repairs;  ///< what reading the mesh repaired (report.json's input_repairs)
};

double seconds_since(std::chrono::steady_clock::time_point t)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// The result and its report (the layout of report.json's parameters and result).
Result make_result(Scene_labeling&& labeling, const Labeling_options& o, std::size_t num_classes,
                   nlohmann::json* report_out = nullptr)
{
  Result r;
  const std::size_t F = labeling.labels.size();
  nlohmann::json report;
  report["parameters"] = cli::labeling_options_json(o, labeling.report);
  report["result"] = cli::labeling_report_json(labeling.report, o);
  const Labeling_report& lr = labeling.report;
  report["seconds"] = {{"data_term", lr.data_seconds}, {"graph", lr.graph_seconds}, {"coarse", lr.coarse_seconds},
                       {"prior", lr.prior_seconds},    {"histograms", lr.histogram_seconds},
                       {"fine", lr.fine_seconds}};
  if (o.method != Labeling_method::argmax) r.energy = py::float_(lr.total_energy);
  r.report = json_to_python(report.dump()).cast<py::dict>();
  if (report_out) *report_out = std::move(report);
  if (!labeling.view_count.empty()) r.view_count = to_numpy(std::move(labeling.view_count), {py::ssize_t(F)});
  if (!labeling.visible_area.empty()) r.visible_area = to_numpy(std::move(labeling.visible_area), {py::ssize_t(F)});
  r.labels = to_numpy(std::move(labeling.labels), {py::ssize_t(F)});
  if (labeling.posteriors.size() == F * num_classes)
    r.posteriors = to_numpy(std::move(labeling.posteriors), {py::ssize_t(F), py::ssize_t(num_classes)});
  else
    r.posteriors = py::array_t<float>(std::vector<py::ssize_t>{0, py::ssize_t(num_classes)});
  return r;
}

/// The keyword `fixed_labels` (corrections by hand, `sml label --fixed-labels`), taken out of the options:
/// None, one label per face (-1 = free, else the class the face keeps), or the path of a fixed-labels file.
py::object take_fixed_labels_keyword(py::kwargs& kwargs) { return kwargs.attr("pop")("fixed_labels", py::none()); }

std::vector<int> fixed_labels_from_python(py::object fixed, const Fixed_labels_mesh& mesh,
                                          const std::vector<Class_info>& classes)
{
  if (fixed.is_none()) return {};
  if (py::isinstance<py::str>(fixed) || py::hasattr(fixed, "__fspath__"))
    return read_fixed_labels(fixed.cast<std::filesystem::path>(), mesh, classes);
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(fixed);
  if (!a || a.ndim() != 1 || std::size_t(a.shape(0)) != mesh.num_faces)
    throw Input_error("fixed_labels", "expected one label per face, shape (" + std::to_string(mesh.num_faces) +
                                        ",), or the path of a fixed-labels file");
  std::vector<int> out(mesh.num_faces);
  for (std::size_t i = 0; i < mesh.num_faces; ++i) {
    const long long v = a.data()[i];
    if (v < -1 || v >= (long long)classes.size())
      throw Input_error("fixed_labels", "face " + std::to_string(i) + ": label " + std::to_string(v) +
                                          ", expected -1 (free) or a class index < " + std::to_string(classes.size()));
    out[i] = int(v);
  }
  return out;
}

std::vector<int> ground_truth_from_python(py::object gt, std::size_t num_faces, int num_classes)
{
  if (gt.is_none()) return {};
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(gt);
  if (!a || a.ndim() != 1 || std::size_t(a.shape(0)) != num_faces)
    throw Input_error("ground_truth", "expected one label per face, shape (" + std::to_string(num_faces) + ",)");
  std::vector<int> out(num_faces);
  for (std::size_t i = 0; i < num_faces; ++i) {
    const long long v = a.data()[i];
    if (v < -1 || v >= num_classes)
      throw Input_error("ground_truth", "face " + std::to_string(i) + ": label " + std::to_string(v) +
                                          ", expected -1 (void) or a class index < " + std::to_string(num_classes));
    out[i] = int(v);
  }
  return out;
}

/// The views without a likelihood source: each needs its file (a View from read_scene).
void check_views_have_scores(const std::vector<View>& views, const std::shared_ptr<const Likelihood_source>& source)
{
  if (source) return;
  for (const View& v : views)
    if (!v.likelihood_path.empty()) return;
  throw Input_error("likelihoods", "none given and no view has a likelihood file: pass likelihoods=[arrays] or "
                                   "a callable f(view_index)");
}

/// The outputs of `sml label` (labeled.ply, labeled.obj/.mtl, labels.txt, report.json), all or none.
/// The optional outputs of `sml label` (--glb, --overlays).
struct Extra_outputs
{
  bool glb = false;
  bool overlays = false;
  Visibility_options visibility;  ///< how the overlays render the mesh (the data term's)
  /// labeled.ply's optional properties (face_visibility=True, vertex_labels=True)
  const std::vector<std::uint32_t>* view_count = nullptr;
  const std::vector<float>* visible_area = nullptr;
  const std::vector<int>* vertex_labels = nullptr;
};

/// The keyword `vertex_labels` (not a labeling option: the labels of the vertices, made from the faces'), taken out.
bool take_vertex_labels_keyword(py::kwargs& kwargs)
{
  const py::object value = kwargs.attr("pop")("vertex_labels", false);
  return value.cast<bool>();
}

void write_label_outputs(const std::filesystem::path& out, const Scene& scene, const std::vector<Class_info>& classes,
                         const std::vector<int>& labels, const std::vector<float>& posteriors, nlohmann::json report,
                         const std::filesystem::path& classes_file, const Extra_outputs& extra)
{
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out))
    throw Output_error(out.string() + ": cannot create the output folder" + (ec ? " (" + ec.message() + ")" : ""));
  Staged_output_folder staged(out);
  Labeled_ply_properties ply_properties;
  ply_properties.label_probabilities = &posteriors;
  ply_properties.view_count = extra.view_count;
  ply_properties.visible_area = extra.visible_area;
  ply_properties.vertex_labels = extra.vertex_labels;
  write_labeled_ply(staged.path("labeled.ply"), scene.mesh, scene.origin, labels, classes, ply_properties);
  write_labeled_obj(staged.path("labeled.obj"), scene.mesh, scene.origin, labels, classes);
  write_face_labels(staged.path("labels.txt"), labels);
  staged.also_replaces({"overlays", "labeled.glb", "tileset.json"});  // an older run's go when this one writes none
  if (extra.glb) {
    Gltf_write_options glb_options;
    glb_options.crs = read_scene_crs(scene.root);
    glb_options.generator = "sml (Python module)";
    write_labeled_glb(staged.path("labeled.glb"), scene.mesh, scene.origin, labels, classes, glb_options);
    write_labeled_tileset(staged.path("tileset.json"), "labeled.glb", scene.mesh, scene.origin, glb_options);
  }
  if (extra.overlays) cli::write_view_overlays(scene, labels, extra.visibility, staged.staging());
  nlohmann::json j;
  j["command"] = "label";
  j["interface"] = "python";
  j["inputs"] = {{"scene", scene.root.string()},
                 {"classes_file", classes_file.string()},
                 {"mesh", scene.mesh_path.string()},
                 {"faces", scene.mesh.number_of_faces()},
                 {"views", scene.views.size()},
                 {"classes", cli::class_names_json(classes)}};
  j["parameters"] = report["parameters"];
  j["result"] = report["result"];
  j["seconds"] = report["seconds"];
  if (report.contains("input_repairs")) j["input_repairs"] = report["input_repairs"];  // report.json's, as the program's
  j["outputs"] = {{"labeled_ply", (out / "labeled.ply").string()},
                  {"labeled_obj", (out / "labeled.obj").string()},
                  {"labeled_mtl", (out / "labeled.mtl").string()},
                  {"labels", (out / "labels.txt").string()}};
  if (extra.glb) {
    j["outputs"]["labeled_glb"] = (out / "labeled.glb").string();
    j["outputs"]["tileset"] = (out / "tileset.json").string();
  }
  if (extra.overlays) j["outputs"]["overlays"] = (out / "overlays").string();
  write_file_atomically(staged.path("report.json"), j.dump(2) + "\n");
  staged.commit();
}

/// The inputs of label() and data_costs() from their Python arguments: the mesh,
/// views, classes, the options from the keywords and the likelihood source.
struct Array_inputs
{
  Mesh_arrays mesh;
  std::vector<View> views;
  std::vector<Class_info> classes;
  std::shared_ptr<Cancel_flag> cancel = std::make_shared<Cancel_flag>();
  Labeling_options o;
  int threads = 0;
};

Array_inputs array_inputs(py::object vertices, py::object faces, py::object views_obj, py::object classes_obj,
                          py::object likelihoods, const py::kwargs& kwargs)
{
  Array_inputs in;
  in.mesh = mesh_arrays_from_python(vertices, faces);
  in.views = views_from_python(views_obj);
  in.classes = classes_from_python(classes_obj);
  apply_labeling_keywords(in.o, kwargs, in.threads, &in.classes, in.cancel);
  in.o.data.likelihoods =
    likelihood_source_from_python(likelihoods, in.views.size(), int(in.classes.size()), in.cancel);
  check_views_have_scores(in.views, in.o.data.likelihoods);
  return in;
}

/// The pipeline's flat inputs from them (the adjacency moved out when the geometry stage asks for it).
internal::Labeling_input pipeline_input(Array_inputs& in)
{
  internal::Labeling_input input;
  input.triangles = &in.mesh.triangles;
  input.adjacency = [&in] { return std::move(in.mesh.adjacency); };
  input.views = &in.views;
  input.classes = &in.classes;
  return input;
}

Result label_arrays(py::object vertices, py::object faces, py::object views_obj, py::object classes_obj,
                    py::object likelihoods, py::object ground_truth, py::kwargs kwargs)
{
  const bool want_vertex_labels = take_vertex_labels_keyword(kwargs);
  const py::object fixed_obj = take_fixed_labels_keyword(kwargs);
  Array_inputs in = array_inputs(vertices, faces, views_obj, classes_obj, likelihoods, kwargs);
  const std::vector<int> fixed = fixed_labels_from_python(fixed_obj, {in.mesh.num_faces(), 0, "faces"}, in.classes);
  const std::vector<int> gt =
    ground_truth_from_python(ground_truth, in.mesh.num_faces(), int(in.classes.size()));
  if (in.o.histograms_from == Histogram_source::ground_truth && gt.empty())
    throw Input_error("ground_truth", "histograms_from='gt' needs the ground-truth face labels");
  Scene_labeling labeling;
  internal::Labeling_input input = pipeline_input(in);
  input.ground_truth = &gt;
  input.fixed_labels = &fixed;
  std::vector<int> vertex_labels;  // in the order of `vertices`
  run_without_gil(
    [&] {
      labeling = internal::run_labeling(input, in.o);
      if (want_vertex_labels) vertex_labels = sml::vertex_labels(in.mesh.triangles, labeling.labels);
    },
    in.threads, *in.cancel);
  Result r = make_result(std::move(labeling), in.o, in.classes.size());
  r.report["result"]["fixed_faces"] = count_fixed_faces(fixed);
  if (want_vertex_labels) r.vertex_labels = to_numpy(std::move(vertex_labels), {py::ssize_t(in.mesh.triangles.points.size())});
  return r;
}

Scene_read_options read_options_of(py::object cameras, py::object classes_file, bool require_likelihoods,
                                   bool read_ground_truth, bool strict)
{
  Scene_read_options r;
  r.strict = strict;
  if (!cameras.is_none()) r.sparse_dir = cameras.cast<std::filesystem::path>();
  if (!classes_file.is_none()) r.classes_file = classes_file.cast<std::filesystem::path>();
  r.require_likelihoods = require_likelihoods;
  r.read_ground_truth = read_ground_truth;
  return r;
}

Py_scene read_scene_py(const std::filesystem::path& path, py::object cameras, py::object classes_file,
                       bool require_likelihoods, bool read_ground_truth, bool strict)
{
  const Scene_read_options r = read_options_of(cameras, classes_file, require_likelihoods, read_ground_truth, strict);
  Py_scene s;
  {
    py::gil_scoped_release release;
    s.scene = std::make_shared<Scene>(read_scene(path, r, &s.repairs));
  }
  return s;
}

Result label_scene_py(py::object scene_or_path, py::object out, py::object likelihoods, py::object cameras,
                      py::object classes_file, py::object images, py::object segmentation_model, py::object class_map,
                      py::object max_memory, bool strict, bool glb, bool overlays, py::kwargs kwargs)
{
  const auto start = std::chrono::steady_clock::now();
  const bool want_vertex_labels = take_vertex_labels_keyword(kwargs);
  const py::object fixed_obj = take_fixed_labels_keyword(kwargs);
  // From the photos (`sml label --images`): a network makes each view's scores when the data term asks.
  if (!images.is_none() && !likelihoods.is_none())
    throw Input_error("images", "give either images= (scores from the photos) or likelihoods=, not both");
  if (images.is_none() && (!segmentation_model.is_none() || !class_map.is_none()))
    throw Input_error(segmentation_model.is_none() ? "class_map" : "segmentation_model",
                      "needs images= (the photos the network reads)");
  const bool from_photos = !images.is_none();
  std::shared_ptr<const Scene> scene;
  std::filesystem::path used_classes_file;
  Mesh_read_report repairs;
  if (py::isinstance<Py_scene>(scene_or_path)) {
    scene = scene_or_path.cast<Py_scene&>().scene;
    repairs = scene_or_path.cast<Py_scene&>().repairs;
    used_classes_file = scene->root / "classes.txt";
  } else {
    const Scene_read_options r = read_options_of(cameras, classes_file, likelihoods.is_none() && !from_photos, true, strict);
    const auto path = scene_or_path.cast<std::filesystem::path>();
    used_classes_file = r.classes_file.empty() ? path / "classes.txt" : r.classes_file;
    py::gil_scoped_release release;
    scene = std::make_shared<const Scene>(read_scene(path, r, &repairs));
  }
  const nlohmann::json input_repairs = cli::mesh_repairs_json(repairs, scene->mesh.number_of_vertices());
  const double load_seconds = seconds_since(start);
  std::vector<Class_info> classes = scene->classes;
  auto cancel = std::make_shared<Cancel_flag>();
  Labeling_options o;
  int threads = 0;
  apply_labeling_keywords(o, kwargs, threads, &classes, cancel);
  const std::vector<int> fixed =
    fixed_labels_from_python(fixed_obj, {scene->mesh.number_of_faces(), 0, scene->mesh_path.string()}, classes);
  {
    // `sml label --max-memory`: refuse early a job whose estimated peak exceeds the bound (default 80% of RAM).
    std::uint64_t limit = cli::default_memory_limit();
    if (!max_memory.is_none()) {
      try {
        limit = py::isinstance<py::int_>(max_memory) ? max_memory.cast<std::uint64_t>()
                                                     : cli::parse_memory_size(py::str(max_memory).cast<std::string>());
      } catch (const CLI::Error& e) {
        throw Input_error("max_memory", e.what());
      }
    }
    const unsigned in_flight = threads > 0 ? unsigned(threads) : unsigned(tbb::info::default_concurrency());
    const std::uint64_t need = cli::estimate_label_peak_bytes(*scene, in_flight);
    if (limit > 0 && need > limit) {
      const std::string message = scene->mesh_path.string() + ": this job needs about " + cli::format_bytes(need) +
                                  ", more than max_memory " + cli::format_bytes(limit) +
                                  "; use fewer threads, a smaller mesh or smaller likelihood images, or raise max_memory";
      PyErr_SetString(PyExc_MemoryError, message.c_str());
      throw py::error_already_set();
    }
  }
  if (from_photos) {
    const std::string name =
      segmentation_model.is_none() ? std::string(default_segmentation_model) : py::str(segmentation_model).cast<std::string>();
    const std::filesystem::path map =
      class_map.is_none() ? std::filesystem::path() : class_map.cast<std::filesystem::path>();
    std::shared_ptr<const Segmentation_model> model;
    {
      py::gil_scoped_release release;
      model = std::make_shared<const Segmentation_model>(find_segmentation_model(name), map, classes);
    }
    o.data.likelihoods = std::make_shared<const Network_likelihood_source>(model, images.cast<std::filesystem::path>());
  } else {
    o.data.likelihoods =
      likelihood_source_from_python(likelihoods, scene->views.size(), int(classes.size()), cancel);
    check_views_have_scores(scene->views, o.data.likelihoods);
  }
  if (o.histograms_from == Histogram_source::ground_truth && scene->gt_faces.empty())
    throw Input_error(scene->root / "gt_faces.txt", "histograms_from='gt' needs this file");
  const std::optional<std::filesystem::path> out_dir =
    out.is_none() ? std::nullopt : std::optional<std::filesystem::path>(out.cast<std::filesystem::path>());
  Scene_labeling labeling;
  nlohmann::json report;
  double write_seconds = 0;
  std::vector<int> labels_copy;
  std::vector<int> vertex_labels;  // the scene file's vertices, as labeled.ply's
  run_without_gil(
    [&] {
      labeling = label_views(scene->mesh, scene->views, classes, o, scene->gt_faces, fixed);
      if (want_vertex_labels) vertex_labels = input_vertex_labels(scene->mesh, labeling.labels);
      if (out_dir) {
        const auto t = std::chrono::steady_clock::now();
        nlohmann::json partial;
        partial["parameters"] = cli::labeling_options_json(o, labeling.report);
        partial["result"] = cli::labeling_report_json(labeling.report, o);
        partial["result"]["fixed_faces"] = count_fixed_faces(fixed);
        partial["input_repairs"] = input_repairs;
        const Labeling_report& r = labeling.report;
        partial["seconds"] = {{"load", load_seconds},        {"data_term", r.data_seconds},
                              {"graph", r.graph_seconds},    {"coarse", r.coarse_seconds},
                              {"prior", r.prior_seconds},    {"histograms", r.histogram_seconds},
                              {"fine", r.fine_seconds}};
        cancel->check();
        write_label_outputs(*out_dir, *scene, classes, labeling.labels, labeling.posteriors, partial,
                            used_classes_file,
                            Extra_outputs{glb, overlays, o.data.visibility,
                                          o.face_visibility ? &labeling.view_count : nullptr,
                                          o.face_visibility ? &labeling.visible_area : nullptr,
                                          want_vertex_labels ? &vertex_labels : nullptr});
        write_seconds = seconds_since(t);
      }
    },
    threads, *cancel);
  Result r = make_result(std::move(labeling), o, classes.size());
  r.report["result"]["fixed_faces"] = count_fixed_faces(fixed);
  r.report["input_repairs"] = json_to_python(input_repairs.dump());  // report.json's
  if (want_vertex_labels) {
    const py::ssize_t V = py::ssize_t(vertex_labels.size());
    r.vertex_labels = to_numpy(std::move(vertex_labels), {V});
  }
  r.report["seconds"]["load"] = load_seconds;
  if (out_dir) r.report["seconds"]["write"] = write_seconds;
  r.report["seconds"]["total"] = seconds_since(start);
  return r;
}

py::tuple data_costs_py(py::object vertices, py::object faces, py::object views_obj, py::object classes_obj,
                        py::object likelihoods, py::kwargs kwargs)
{
  Array_inputs in = array_inputs(vertices, faces, views_obj, classes_obj, likelihoods, kwargs);
  internal::Stage_results results;
  internal::Labeling_input input = pipeline_input(in);
  input.last_stage = internal::Last_stage::data_term;
  input.results = &results;
  Scene_labeling labeling;
  run_without_gil([&] { labeling = internal::run_labeling(input, in.o); }, in.threads, *in.cancel);
  const py::ssize_t F = py::ssize_t(in.mesh.num_faces()), C = py::ssize_t(in.classes.size());
  return py::make_tuple(to_numpy(std::move(results.data_costs), {F, C}), to_numpy(std::move(labeling.posteriors), {F, C}),
                        to_numpy(std::move(results.seen_area), {F}));
}

py::tuple solve_potts_py(py::object unary_obj, py::object edges_obj, py::object weights_obj, py::object labels_obj,
                         int max_sweeps, double tolerance, const std::string& solver, int threads)
{
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  using Indices = py::array_t<long long, py::array::c_style | py::array::forcecast>;
  const auto unary = Doubles::ensure(unary_obj);
  if (!unary || unary.ndim() != 2 || unary.shape(1) < 1)
    throw Input_error("unary", "expected a (N, L) array of costs");
  const auto edges = Indices::ensure(edges_obj);
  if (!edges || edges.ndim() != 2 || edges.shape(1) != 2) throw Input_error("edges", "expected an (E, 2) array of node indices");
  const auto weights = Doubles::ensure(weights_obj);
  if (!weights || weights.ndim() != 1 || weights.shape(0) != edges.shape(0))
    throw Input_error("weights", "expected one weight per edge, shape (" + std::to_string(edges.shape(0)) + ",)");
  Potts_problem problem;
  problem.num_nodes = std::size_t(unary.shape(0));
  problem.num_labels = int(unary.shape(1));
  problem.unary.assign(unary.data(), unary.data() + unary.size());
  for (std::size_t i = 0; i < problem.unary.size(); ++i)
    if (!std::isfinite(problem.unary[i]))
      throw Input_error("unary", "node " + std::to_string(i / problem.num_labels) + " label " +
                                   std::to_string(i % problem.num_labels) + ": cost is not finite");
  problem.edges.resize(std::size_t(edges.shape(0)));
  for (std::size_t e = 0; e < problem.edges.size(); ++e)
    for (int k = 0; k < 2; ++k) {
      const long long v = edges.data()[2 * e + k];
      if (v < 0 || std::size_t(v) >= problem.num_nodes)
        throw Input_error("edges", "row " + std::to_string(e) + ": node " + std::to_string(v) +
                                     " out of range, there are " + std::to_string(problem.num_nodes) + " nodes");
      problem.edges[e][k] = std::uint32_t(v);
    }
  problem.weights.assign(weights.data(), weights.data() + weights.size());
  for (std::size_t e = 0; e < problem.weights.size(); ++e)
    if (!(problem.weights[e] >= 0) || !std::isfinite(problem.weights[e]))
      throw Input_error("weights", "row " + std::to_string(e) + ": weight " + std::to_string(problem.weights[e]) +
                                     ", expected a finite value >= 0");
  std::vector<int> labels;
  if (!labels_obj.is_none()) {
    const auto l = Indices::ensure(labels_obj);
    if (!l || l.ndim() != 1 || std::size_t(l.shape(0)) != problem.num_nodes)
      throw Input_error("labels", "expected one start label per node");
    for (py::ssize_t i = 0; i < l.shape(0); ++i) {
      if (l.data()[i] < 0 || l.data()[i] >= problem.num_labels)
        throw Input_error("labels", "node " + std::to_string(i) + ": label out of range");
      labels.push_back(int(l.data()[i]));
    }
  }
  Potts_solver backend;
  if (solver == potts_solver(Sml_alpha_expansion_tag()).name) backend = potts_solver(Sml_alpha_expansion_tag());
  else if (solver == potts_solver(Cgal_alpha_expansion_tag()).name) backend = potts_solver(Cgal_alpha_expansion_tag());
  else throw Input_error("solver", "'" + solver + "', expected sml or cgal");
  Alpha_expansion_options options;
  options.max_sweeps = max_sweeps;
  options.relative_tolerance = tolerance;
  auto cancel = std::make_shared<Cancel_flag>();
  options.sweep_done = [cancel](int, int, double) { cancel->check(); };
  Alpha_expansion_result result;
  run_without_gil([&] { result = backend.solve(problem, labels, options, Solve_stage::fine); }, threads, *cancel);
  py::dict info = json_to_python(cli::solve_json(result).dump()).cast<py::dict>();  // report.json's solve figures
  const py::ssize_t N = py::ssize_t(labels.size());
  return py::make_tuple(to_numpy(std::move(labels), {N}), result.energy, info);
}

const char* orientation_word(const std::optional<Class_orientation>& o)
{
  if (!o) return nullptr;
  switch (*o) {
  case Class_orientation::up: return "up";
  case Class_orientation::down: return "down";
  case Class_orientation::horizontal: return "horizontal";
  case Class_orientation::none: return "none";
  }
  return nullptr;
}

} // namespace

PYBIND11_MODULE(_sml, m)
{
  m.doc() = "sml: semantic mesh labeling (Romanoni & Matteucci, 3DV 2018); numpy in, numpy out, the library's "
            "one pipeline behind it. See doc/python.md.";

  static py::exception<Input_error> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() = "Bad input: names the file, array or field, and what was expected (sml::Input_error).";
  static py::exception<Output_error> output_error(m, "OutputError", PyExc_OSError);
  output_error.doc() = "An output could not be written (sml::Output_error): names the file and why.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Input_error& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const Output_error& e) {
      PyErr_SetString(output_error.ptr(), e.what());
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });

  py::class_<Camera>(m, "Camera", "Intrinsics of a view in COLMAP's conventions (model, image size, parameters).")
    .def(py::init([](const std::string& model, int width, int height, std::vector<double> params, int id) {
           Camera c;
           if (!parse_camera_model(model, c.model))
             throw Input_error("model", "'" + model + "', expected " + camera_model_list());
           if (int(params.size()) != camera_model_num_params(c.model))
             throw Input_error("params", std::to_string(params.size()) + " values, camera model " + model + " has " +
                                           std::to_string(camera_model_num_params(c.model)));
           if (width <= 0 || height <= 0) throw Input_error("width, height", "expected positive sizes");
           c.width = width, c.height = height, c.params = std::move(params), c.id = id;
           return c;
         }),
         py::arg("model"), py::arg("width"), py::arg("height"), py::arg("params"), py::arg("id") = 0,
         "Camera(model, width, height, params, id=0): model is COLMAP's name (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
         "RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV, FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, THIN_PRISM_FISHEYE), "
         "params in COLMAP's order.")
    .def_property("model", [](const Camera& c) { return std::string(camera_model_name(c.model)); },
                  [](Camera& c, const std::string& name) {
                    if (!parse_camera_model(name, c.model))
                      throw Input_error("model", "unknown camera model " + name + ", expected " + camera_model_list());
                  }, "COLMAP model name")
    .def_readwrite("id", &Camera::id)
    .def_readwrite("width", &Camera::width)
    .def_readwrite("height", &Camera::height)
    .def_readwrite("params", &Camera::params, "COLMAP's parameter order for the model")
    .def("scaled_to", &Camera::scaled_to, py::arg("width"), py::arg("height"),
         "The same camera for an image of another size (intrinsics scaled).")
    .def("__repr__", [](const Camera& c) {
      return "sml.Camera('" + std::string(camera_model_name(c.model)) + "', " + std::to_string(c.width) + ", " +
             std::to_string(c.height) + ")";
    });

  py::class_<Pose>(m, "Pose", "World-to-camera transform: x_cam = R @ X + t (COLMAP's).")
    .def(py::init([](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) { return Pose{R, t}; }), py::arg("R"),
         py::arg("t"))
    .def_static("from_colmap",
                [](const std::array<double, 4>& q, const Eigen::Vector3d& t) {
                  return pose_from_colmap(q[0], q[1], q[2], q[3], t);
                },
                py::arg("qvec"), py::arg("tvec"), "From COLMAP's (qw, qx, qy, qz) quaternion and translation.")
    .def_readwrite("R", &Pose::R)
    .def_readwrite("t", &Pose::t)
    .def_property_readonly("center", &Pose::center, "The camera centre in world coordinates.");

  py::class_<View>(m, "View", "A calibrated view: camera, pose, and where its scores and ground truth are.")
    .def(py::init([](const Camera& camera, const Pose& pose, const std::string& name) {
           View v;
           v.camera = camera, v.pose = pose, v.name = name;
           v.stem = std::filesystem::path(name).replace_extension().string();
           return v;
         }),
         py::arg("camera"), py::arg("pose"), py::arg("name") = "")
    .def_readwrite("image_id", &View::image_id)
    .def_readwrite("name", &View::name)
    .def_readwrite("stem", &View::stem)
    .def_readwrite("camera", &View::camera)
    .def_readwrite("pose", &View::pose)
    .def_property("likelihood_path", [](const View& v) { return v.likelihood_path.string(); },
                  [](View& v, const std::string& p) { v.likelihood_path = p; },
                  "The view's likelihood file (its likelihood source when no likelihoods are passed); '' if none")
    .def_property("gt_path", [](const View& v) { return v.gt_path.string(); },
                  [](View& v, const std::string& p) { v.gt_path = p; })
    .def("__repr__", [](const View& v) { return "sml.View('" + v.name + "')"; });

  py::class_<Class_info>(m, "ClassInfo", "A semantic class: index, name, colour, optional orientation.")
    .def(py::init([](const std::string& name, std::array<std::uint8_t, 3> rgb, py::object orientation) {
           py::list one;
           py::dict d;
           d["name"] = name;
           d["rgb"] = rgb;
           d["orientation"] = orientation;
           one.append(d);
           return classes_from_python(one).front();
         }),
         py::arg("name"), py::arg("rgb") = std::array<std::uint8_t, 3>{{0, 0, 0}}, py::arg("orientation") = py::none())
    .def_readwrite("index", &Class_info::index)
    .def_readwrite("name", &Class_info::name)
    .def_readwrite("rgb", &Class_info::rgb)
    .def_property("orientation", [](const Class_info& c) -> py::object {
                    const char* w = orientation_word(c.orientation);
                    return w ? py::object(py::str(w)) : py::object(py::none());
                  },
                  [](Class_info& c, py::object o) {
                    if (o.is_none()) {
                      c.orientation.reset();
                      return;
                    }
                    py::list one;
                    py::dict d;
                    d["name"] = c.name;
                    d["orientation"] = o;
                    one.append(d);
                    c.orientation = classes_from_python(one).front().orientation;
                  },
                  "up | down | horizontal | none, or None (the gravity prior's defaults)")
    .def("__repr__", [](const Class_info& c) { return "sml.ClassInfo(" + std::to_string(c.index) + ", '" + c.name + "')"; });

  py::class_<Py_scene>(m, "Scene", "A scene folder in memory (sml.read_scene). Vertices are recentred: file "
                                   "coordinates = vertices + origin; the poses are those of the recentred mesh.")
    .def_property_readonly("vertices", [](const Py_scene& s) {
      const Mesh& mesh = s.scene->mesh;
      std::vector<double> v;
      v.reserve(3 * mesh.number_of_vertices());
      for (vertex_descriptor x : mesh.vertices()) {
        const Point_3& p = mesh.point(x);
        v.insert(v.end(), {p.x(), p.y(), p.z()});
      }
      return to_numpy(std::move(v), {py::ssize_t(mesh.number_of_vertices()), 3});
    }, "(V, 3) float64, recentred (add origin for the file's coordinates): the vertices of the mesh as labeled, "
       "which are the file's unless reading repaired it (input_repairs['repaired']): then input_vertex maps them "
       "to the file's")
    .def_property_readonly("file_vertices", [](const Py_scene& s) {
      // The writers' coordinates (internal::Input_mesh_order::point): the file's, bit for bit.
      const internal::Input_mesh_order order(s.scene->mesh);
      std::vector<double> v;
      v.reserve(3 * order.num_vertices());
      for (std::size_t i = 0; i < order.num_vertices(); ++i) {
        const Point_3 p = order.point(i, s.scene->origin);
        v.insert(v.end(), {p.x(), p.y(), p.z()});
      }
      return to_numpy(std::move(v), {py::ssize_t(order.num_vertices()), 3});
    }, "(input_repairs['file_vertices'], 3) float64: the mesh file's vertices in its order, bit for bit (what "
       "labeled.ply holds; vertices + origin can differ from them in the last bit where the coordinates are small "
       "next to the integer origin)")
    .def_property_readonly("input_repairs", [](const Py_scene& s) {
      return json_to_python(cli::mesh_repairs_json(s.repairs, s.scene->mesh.number_of_vertices()).dump());
    }, "what reading the mesh repaired: report.json's input_repairs (dict)")
    .def_property_readonly("input_vertex", [](const Py_scene& s) {
      // The file vertex each vertex is or copies: labeled.ply's vertex order (internal::Input_mesh_order).
      const internal::Input_mesh_order order(s.scene->mesh);
      std::vector<std::int64_t> map(s.scene->mesh.number_of_vertices(), -1);
      for (std::size_t i = 0; i < order.num_vertices(); ++i) map[order.vertex(i).idx()] = std::int64_t(i);
      const auto [source, has_source] =
        s.scene->mesh.property_map<vertex_descriptor, std::uint32_t>(internal::input_vertex_map_name);
      for (vertex_descriptor v : s.scene->mesh.vertices())
        if (map[v.idx()] < 0 && has_source) map[v.idx()] = map[source[v]];
      return to_numpy(std::move(map), {py::ssize_t(s.scene->mesh.number_of_vertices())});
    }, "(V,) int64: the index in the mesh file of each vertex of vertices (arange(V) when nothing was repaired); "
       "the file's vertices are file = empty((input_repairs['file_vertices'], 3)); file[input_vertex] = vertices")
    .def_property_readonly("input_faces", [](const Py_scene& s) {
      const internal::Input_mesh_order order(s.scene->mesh);
      std::vector<std::int32_t> f;
      f.reserve(3 * s.scene->mesh.number_of_faces());
      for (face_descriptor x : s.scene->mesh.faces()) {
        const auto t = order.face(x);
        f.insert(f.end(), {std::int32_t(t[0]), std::int32_t(t[1]), std::int32_t(t[2])});
      }
      return to_numpy(std::move(f), {py::ssize_t(s.scene->mesh.number_of_faces()), 3});
    }, "(F, 3) int32: the faces as the file has them (indices of the file's vertices, the file's vertex order), "
       "as labeled.ply writes them; equal to faces when nothing was repaired")
    .def_property_readonly("faces", [](const Py_scene& s) {
      const Mesh& mesh = s.scene->mesh;
      std::vector<std::int32_t> f;  // a Surface_mesh's indices are 32-bit
      f.reserve(3 * mesh.number_of_faces());
      const Triangle_arrays arrays = make_triangle_arrays(mesh);
      for (const auto& t : arrays.triangles)
        f.insert(f.end(), {std::int32_t(t[0]), std::int32_t(t[1]), std::int32_t(t[2])});
      return to_numpy(std::move(f), {py::ssize_t(mesh.number_of_faces()), 3});
    }, "(F, 3) int32 vertex indices; face i is face i of the file")
    .def_property("classes", [](const Py_scene& s) { return s.scene->classes; },
                  [](Py_scene& s, py::object c) { s.scene->classes = classes_from_python(c); },
                  "list of ClassInfo (a copy; assign a list to change them)")
    .def_property("views", [](const Py_scene& s) { return s.scene->views; },
                  [](Py_scene& s, py::object v) { s.scene->views = views_from_python(v); },
                  "list of View (a copy; assign a list to change them)")
    .def_property_readonly("origin", [](const Py_scene& s) { return s.scene->origin; })
    .def_property_readonly("gt_faces", [](const Py_scene& s) -> py::object {
      if (s.scene->gt_faces.empty()) return py::none();
      std::vector<int> g = s.scene->gt_faces;
      return to_numpy(std::move(g), {py::ssize_t(g.size())});
    }, "(F,) int32 ground-truth labels (-1 void), or None")
    .def_property_readonly("root", [](const Py_scene& s) { return s.scene->root.string(); })
    .def_property_readonly("mesh_path", [](const Py_scene& s) { return s.scene->mesh_path.string(); })
    .def_property_readonly("num_faces", [](const Py_scene& s) { return s.scene->mesh.number_of_faces(); })
    .def("__repr__", [](const Py_scene& s) {
      return "sml.Scene('" + s.scene->root.string() + "', " + std::to_string(s.scene->mesh.number_of_faces()) +
             " faces, " + std::to_string(s.scene->views.size()) + " views)";
    });

  py::class_<Result>(m, "Result", "What a labeling returns.")
    .def_readonly("labels", &Result::labels, "(F,) int32 class per face")
    .def_readonly("posteriors", &Result::posteriors, "(F, C) float32 normalised data-term posteriors")
    .def_readonly("view_count", &Result::view_count,
                  "(F,) uint32 views with evidence that see each face (face_visibility=True), else None")
    .def_readonly("visible_area", &Result::visible_area,
                  "(F,) float32 visible projected area of each face in pixels (face_visibility=True), else None")
    .def_readonly("vertex_labels", &Result::vertex_labels,
                  "(V,) int32 area-weighted majority of each vertex's faces, -1 void (vertex_labels=True), else None")
    .def_readonly("energy", &Result::energy,
                  "total energy of the labeling (report['result']['energy']), None with method='argmax'")
    .def_readonly("report", &Result::report, "the report as a dict (report.json's parameters, result, seconds)")
    .def("__repr__", [](const Result& r) {
      return "sml.Result(" + std::to_string(r.labels.size()) + " faces, energy " + py::repr(r.energy).cast<std::string>() + ")";
    });

  m.def("read_scene", &read_scene_py, py::arg("path"), py::kw_only(), py::arg("cameras") = py::none(),
        py::arg("classes") = py::none(), py::arg("require_likelihoods") = true,
        py::arg("read_ground_truth") = true, py::arg("strict") = false,
        "read_scene(path, *, cameras=None, classes=None, require_likelihoods=True, read_ground_truth=True, "
        "strict=False) -> Scene\n\n"
        "Loads a scene folder (doc/scene_format.md): mesh, classes.txt, the COLMAP model (text or binary) of "
        "sparse/ or `cameras`, and the paths of likelihoods/ and gt/. Raises InputError for a bad file, and with "
        "strict=True (`sml label --strict`) for a mesh that would need a repair.");

  m.def("label", &label_arrays, py::arg("vertices"), py::arg("faces"), py::arg("views"), py::arg("classes"),
        py::kw_only(), py::arg("likelihoods") = py::none(), py::arg("ground_truth") = py::none(),
        "label(vertices, faces, views, classes, *, likelihoods=None, ground_truth=None, **options) -> Result\n\n"
        "Labels the faces of a mesh from calibrated views: the pipeline of `sml label` (visibility, data term, "
        "coarse labeling, prior, fine labeling). vertices (V, 3) float in the coordinates of the poses; faces "
        "(F, 3) int; views: sml.View or dicts {model, width, height, params, qvec, tvec[, name]}; classes: "
        "sml.ClassInfo, names or dicts {name, rgb, orientation}. likelihoods: a list of (H, W, C) float32 / "
        "float16 / uint8 arrays or (H, W) uint8 labels, one per view (None: the view has none), shared without a "
        "copy; or a callable f(view_index) -> array called once per view from worker threads; or None: the views' "
        "likelihood files. options: the keywords of sml.default_options() (those of `sml label`). Runs with the "
        "GIL released; Ctrl-C interrupts it.\n"
        "fixed_labels: corrections by hand (`sml label --fixed-labels`), one label per face (-1: free, else the "
        "class the face keeps; the MRF propagates it) or the path of a fixed-labels file (doc/scene_format.md); "
        "report['result']['fixed_faces'] counts them. Also a keyword of label_scene.");

  m.def("label_scene", &label_scene_py, py::arg("scene"), py::kw_only(), py::arg("out") = py::none(),
        py::arg("likelihoods") = py::none(), py::arg("cameras") = py::none(), py::arg("classes") = py::none(),
        py::arg("images") = py::none(), py::arg("segmentation_model") = py::none(), py::arg("class_map") = py::none(),
        py::arg("max_memory") = py::none(), py::arg("strict") = false, py::arg("glb") = false,
        py::arg("overlays") = false,
        "label_scene(scene, *, out=None, likelihoods=None, cameras=None, classes=None, images=None, "
        "segmentation_model=None, class_map=None, max_memory=None, strict=False, glb=False, overlays=False, "
        "**options) -> Result\n\n"
        "glb, overlays (with out): `sml label --glb` (labeled.glb and tileset.json) and `--overlays` "
        "(overlays/<stem>.png per view: likelihood argmax | labeled mesh | disagreement).\n"
        "strict: `sml label --strict`, a scene folder's mesh that would need a repair raises InputError.\n"
        "max_memory: bytes or '8G', '500M' (`sml label --max-memory`; default 80% of RAM): a job whose estimated peak "
        "exceeds it raises MemoryError before any work.\n"
        "images: the photos' folder (`sml label --images`): the segmentation network (segmentation_model, a model "
        "name or model.json; default the shipped default model) makes each view's scores in memory, mapped to the "
        "scene's classes by class_map (default: the map beside the model for these classes); no likelihood file is "
        "read.\n"
        "What `sml label --scene SCENE --out OUT` does: scene is a folder or an sml.Scene; with out, writes "
        "labeled.ply, labeled.obj/.mtl, labels.txt and report.json there, all or none (the same files and labels "
        "as the program). Options as sml.label; orientation={'wall': 'horizontal'} overrides classes.txt.");

  m.def("data_costs", &data_costs_py, py::arg("vertices"), py::arg("faces"), py::arg("views"), py::arg("classes"),
        py::kw_only(), py::arg("likelihoods") = py::none(),
        "data_costs(vertices, faces, views, classes, *, likelihoods=None, **options) -> (costs, posteriors, seen)\n\n"
        "The data term alone: costs (F, C) float32 E_data, posteriors (F, C) float32, seen (F,) float32 projected "
        "area in pixels (0: no view sees the face). For users with their own MRF.");

  {
    const Alpha_expansion_options d;
    m.def("solve_potts", &solve_potts_py, py::arg("unary"), py::arg("edges"), py::arg("weights"),
          py::kw_only(), py::arg("labels") = py::none(), py::arg("max_sweeps") = d.max_sweeps,
          py::arg("tolerance") = d.relative_tolerance,
          py::arg("solver") = potts_solver(Sml_alpha_expansion_tag()).name, py::arg("threads") = 0,
          "solve_potts(unary, edges, weights, *, labels=None, max_sweeps, tolerance, solver='sml', threads=0) "
          "-> (labels, energy, info)\n\n"
          "Minimises sum_v unary[v, l_v] + sum_e weights[e] [l_u != l_v] by alpha-expansion (the pipeline's "
          "solver): unary (N, L), edges (E, 2) node indices, weights (E,) >= 0, labels an optional start.");
  }

  m.def("write_labeled_ply",
        [](const std::filesystem::path& path, py::object vertices, py::object faces, py::object labels_obj,
           py::object classes_obj, py::object posteriors_obj, py::object origin_obj) {
          const Mesh mesh = mesh_from_arrays(vertices, faces);
          const std::vector<Class_info> classes = classes_from_python(classes_obj);
          const std::size_t F = mesh.number_of_faces(), C = classes.size();
          const auto l = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(labels_obj);
          if (!l || l.ndim() != 1 || std::size_t(l.shape(0)) != F)
            throw Input_error("labels", "expected one label per face, shape (" + std::to_string(F) + ",)");
          const std::vector<int> labels(l.data(), l.data() + F);
          for (std::size_t i = 0; i < F; ++i)
            if (labels[i] < -1 || labels[i] >= int(C))
              throw Input_error("labels", "face " + std::to_string(i) + ": label " + std::to_string(labels[i]) +
                                            ", expected -1 or a class index < " + std::to_string(C));
          const Eigen::Vector3d origin =
            origin_obj.is_none() ? Eigen::Vector3d::Zero() : origin_obj.cast<Eigen::Vector3d>();
          std::vector<float> posteriors;
          if (!posteriors_obj.is_none()) {
            const auto p = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(posteriors_obj);
            if (!p || p.ndim() != 2 || std::size_t(p.shape(0)) != F || std::size_t(p.shape(1)) != C)
              throw Input_error("posteriors", "expected shape (" + std::to_string(F) + ", " + std::to_string(C) + ")");
            posteriors.assign(p.data(), p.data() + p.size());
          }
          py::gil_scoped_release release;
          if (posteriors.empty()) write_labeled_ply(path, mesh, origin, labels, classes);
          else write_labeled_ply(path, mesh, origin, labels, classes, posteriors);
        },
        py::arg("path"), py::arg("vertices"), py::arg("faces"), py::arg("labels"), py::arg("classes"),
        py::kw_only(), py::arg("posteriors") = py::none(), py::arg("origin") = py::none(),
        "write_labeled_ply(path, vertices, faces, labels, classes, *, posteriors=None, origin=None)\n\n"
        "Writes the labeled PLY of `sml label` (binary; x y z = vertices + origin; per face the label, the class "
        "colour and, with posteriors, label_probabilities), atomically.");

  m.def("priors", [] {
    py::list out;
    for (const Prior_entry* e : registered_priors()) {
      py::dict d;
      d["name"] = e->name;
      d["description"] = e->description;
      d["mu1"] = e->default_weights.mu1;
      d["mu2"] = e->default_weights.mu2;
      d["mu3"] = e->default_weights.mu3;
      out.append(d);
    }
    return out;
  }, "The registered priors: name, description and default weights (mu1, mu2, mu3).");

  m.def("default_options", &default_labeling_keywords,
        "Every keyword option of label / label_scene / data_costs with the library's default (None: per prior or "
        "computed).");

  m.def("prior_costs",
        [](const std::string& name, py::object vertices, py::object faces, py::object classes_obj,
           py::object data_costs_obj, py::object coarse_obj, py::kwargs kwargs) {
          Mesh_arrays mesh = mesh_arrays_from_python(vertices, faces);
          std::vector<Class_info> classes = classes_from_python(classes_obj);
          auto cancel = std::make_shared<Cancel_flag>();
          Labeling_options o;
          int threads = 0;
          kwargs["prior"] = name;
          apply_labeling_keywords(o, kwargs, threads, &classes, cancel);
          const std::size_t F = mesh.num_faces(), C = classes.size();
          const auto costs = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(data_costs_obj);
          if (!costs || costs.ndim() != 2 || std::size_t(costs.shape(0)) != F || std::size_t(costs.shape(1)) != C)
            throw Input_error("data_costs", "expected shape (" + std::to_string(F) + ", " + std::to_string(C) + ")");
          const std::vector<float> unary(costs.data(), costs.data() + costs.size());
          std::vector<int> coarse;
          if (!coarse_obj.is_none()) {
            const auto c = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(coarse_obj);
            if (!c || c.ndim() != 1 || std::size_t(c.shape(0)) != F)
              throw Input_error("coarse_labels", "expected one label per face");
            coarse.assign(c.data(), c.data() + F);
            for (std::size_t f = 0; f < F; ++f)
              if (coarse[f] < 0 || std::size_t(coarse[f]) >= C)
                throw Input_error("coarse_labels", "face " + std::to_string(f) + ": label " +
                                                     std::to_string(coarse[f]) + ", expected a class index < " +
                                                     std::to_string(C));
          }
          const Prior_entry& entry = o.prior.entry();
          if (entry.needs_coarse && entry.needs_coarse(o) && coarse.empty())
            throw Input_error("coarse_labels", "the prior '" + name + "' needs the coarse labeling");
          // The pipeline up to the prior's table, on the caller's costs and coarse labeling.
          internal::Stage_results results;
          internal::Labeling_input input;
          input.triangles = &mesh.triangles;
          input.adjacency = [&mesh] { return std::move(mesh.adjacency); };
          input.data_costs = &unary;
          input.classes = &classes;
          input.coarse_labels = coarse.empty() ? nullptr : &coarse;
          input.last_stage = internal::Last_stage::prior;
          input.results = &results;
          run_without_gil([&] { internal::run_labeling(input, o); }, threads, *cancel);
          if (results.prior_costs.empty()) return py::array_t<float>(std::vector<py::ssize_t>{0, py::ssize_t(C)});
          return to_numpy(std::move(results.prior_costs), {py::ssize_t(F), py::ssize_t(C)});
        },
        py::arg("prior"), py::arg("vertices"), py::arg("faces"), py::arg("classes"), py::arg("data_costs"),
        py::kw_only(), py::arg("coarse_labels") = py::none(),
        "prior_costs(prior, vertices, faces, classes, data_costs, *, coarse_labels=None, **options) -> (F, C) "
        "float32\n\nThe cost table E_prior of a registered prior (empty for 'none'); the local, robust and global "
        "priors read the coarse labeling.");

  m.def("render",
        [](py::object vertices, py::object faces, const View& view, const std::string& backend, bool cull) {
          const Mesh mesh = mesh_from_arrays(vertices, faces);
          Visibility_options options;
          options.backend = cli::from_word(backend, options.backend);
          if (cli::word(options.backend) != backend) throw Input_error("backend", "expected rasterize or ray-cast");
          options.cull_back_faces = cull;
          Face_id_buffer buffer;
          {
            py::gil_scoped_release release;
            const Visibility_context context(mesh);
            buffer = context.render(view.camera, view.pose, options);
          }
          const py::ssize_t H = buffer.height, W = buffer.width;
          return py::make_tuple(to_numpy(std::move(buffer.face), {H, W}), to_numpy(std::move(buffer.depth), {H, W}));
        },
        py::arg("vertices"), py::arg("faces"), py::arg("view"), py::kw_only(),
        py::arg("backend") = cli::word(Visibility_options().backend),
        py::arg("cull_back_faces") = Visibility_options().cull_back_faces,
        "render(vertices, faces, view, *, backend='rasterize', cull_back_faces=False) -> (face_ids, depth)\n\n"
        "The face-ID buffer (H, W) int32 (-1: no face) and depth (H, W) float32 of a view at its camera's size.");

  m.def("evaluate",
        [](const Py_scene& s, py::object labels_obj, py::object out) {
          const Scene& scene = *s.scene;
          const auto l = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(labels_obj);
          if (!l || l.ndim() != 1 || std::size_t(l.shape(0)) != scene.mesh.number_of_faces())
            throw Input_error("labels", "expected one label per face, shape (" +
                                          std::to_string(scene.mesh.number_of_faces()) + ",)");
          const std::vector<int> labels(l.data(), l.data() + l.shape(0));
          for (std::size_t i = 0; i < labels.size(); ++i)
            if (labels[i] < -1 || labels[i] >= scene.num_classes())
              throw Input_error("labels", "face " + std::to_string(i) + ": label " + std::to_string(labels[i]) +
                                            ", expected -1 or a class index < " + std::to_string(scene.num_classes()));
          Evaluation_options options;
          if (!out.is_none()) options.out_dir = out.cast<std::filesystem::path>();
          else options.write_view_images = options.write_report = false;
          std::string json;
          {
            py::gil_scoped_release release;
            if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
            const Visibility_context context(scene.mesh);
            json = evaluation_to_json(evaluate_labels(scene, context, labels, options), scene.classes).dump();
          }
          return json_to_python(json);
        },
        py::arg("scene"), py::arg("labels"), py::kw_only(), py::arg("out") = py::none(),
        "evaluate(scene, labels, *, out=None) -> dict\n\nWhat `sml evaluate` computes: the labels rendered into "
        "the views' gt/ images and compared per pixel, and per face with gt_faces.txt (doc/metrics.md). With out, "
        "writes evaluation.json, evaluation.txt and the per-view images there.");

  {
    const synth::Synth_options d;
    m.def("synthesize",
          [](const std::filesystem::path& out, const std::string& preset, std::size_t faces, int views, int width,
             int height, std::uint64_t seed, double difficulty, const std::string& dtype) {
            synth::Synth_options o;
            if (!synth::parse_preset(preset, o.preset))
              throw Input_error("preset", "'" + preset + "', expected street, fountain, courtyard or failure");
            if (!synth::parse_likelihood_dtype(dtype, o.dtype))
              throw Input_error("dtype", "'" + dtype + "', expected uint8, float16 or float32");
            if (faces < 100 || views < 1 || width < 16 || height < 16)
              throw Input_error("faces, views, width, height", "expected faces >= 100, views >= 1, sizes >= 16");
            o.faces = faces, o.views = views, o.width = width, o.height = height, o.seed = seed;
            o.difficulty = difficulty;
            synth::Synth_summary s;
            {
              py::gil_scoped_release release;
              s = synth::synthesize_scene(o, out);
            }
            py::dict d;
            d["faces"] = s.faces;
            d["vertices"] = s.vertices;
            d["views"] = s.views;
            d["class_faces"] = s.class_faces;
            d["faces_seen"] = s.faces_seen;
            d["argmax_face_accuracy"] = s.argmax_face_accuracy;
            d["argmax_class_recall"] = s.argmax_class_recall;
            return d;
          },
          py::arg("out"), py::kw_only(), py::arg("preset") = synth::preset_name(d.preset),
          py::arg("faces") = d.faces, py::arg("views") = d.views, py::arg("width") = d.width,
          py::arg("height") = d.height, py::arg("seed") = d.seed, py::arg("difficulty") = d.difficulty,
          py::arg("dtype") = synth::likelihood_dtype_name(d.dtype),
          "synthesize(out, *, preset='street', faces, views, width, height, seed, difficulty, dtype) -> dict\n\n"
          "Writes a synthetic scene folder (what `sml synth` writes) and returns its summary.");
  }
}
