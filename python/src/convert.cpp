// SPDX-License-Identifier: GPL-3.0-or-later
// NumPy and Python objects <-> the library's types, with the checks of bad input.
#include "convert.h"

#include <sml/mrf/mesh_potts_graph.h>

#include "io/mesh_soup.h"      // internal::triangle_soup_to_mesh: the mesh read_scene builds
#include "option_names.h"      // the program's words for the enumerations

#include <sml/error.h>
#include <sml/priors/prior_registry.h>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

namespace sml::python {

namespace {

std::string shape_string(const py::array& a)
{
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_string(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

/// `obj` as a NumPy array (np.asarray: lists, subclasses such as trimesh's TrackedArray).
py::array as_array(py::handle obj, const std::string& what)
{
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  try {
    return py::module_::import("numpy").attr("asarray")(obj).cast<py::array>();
  } catch (py::error_already_set&) {
    throw Input_error(what, "cannot be converted to a NumPy array");
  }
}

bool big_endian(const py::array& a) { return a.dtype().attr("byteorder").cast<std::string>() == ">"; }

/// A Python object whose last reference may be dropped on any thread (the GIL is taken for it).
std::shared_ptr<py::object> shared_object(py::object obj)
{
  return std::shared_ptr<py::object>(new py::object(std::move(obj)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

[[noreturn]] void bad_score(const std::string& what, std::size_t index, std::size_t width, int num_classes,
                            const char* problem)
{
  const std::size_t c = index % std::size_t(num_classes), pixel = index / std::size_t(num_classes);
  throw Input_error(what, "value at pixel (x=" + std::to_string(pixel % width) + ", y=" +
                            std::to_string(pixel / width) + ") class " + std::to_string(c) + " is " + problem +
                            ", expected a finite score >= 0");
}

/// NaN, inf and negative scores are refused (as the .npy reader refuses them), by bit tests.
template <typename Bits>
void check_ieee(const std::string& what, const std::uint8_t* p, std::size_t n, std::size_t width, int C,
                Bits exponent_mask, Bits mantissa_mask)
{
  const Bits sign_mask = Bits(Bits(1) << (8 * sizeof(Bits) - 1));
  for (std::size_t i = 0; i < n; ++i) {
    Bits b;
    std::memcpy(&b, p + sizeof(Bits) * i, sizeof(Bits));
    if ((b & exponent_mask) == exponent_mask) bad_score(what, i, width, C, (b & mantissa_mask) ? "NaN" : "infinite");
    if ((b & sign_mask) && (b & Bits(~sign_mask))) bad_score(what, i, width, C, "negative");
  }
}

std::optional<Class_orientation> orientation_from_word(const std::string& value, const std::string& what)
{
  if (value == "up") return Class_orientation::up;
  if (value == "down") return Class_orientation::down;
  if (value == "horizontal") return Class_orientation::horizontal;
  if (value == "none") return Class_orientation::none;
  throw Input_error(what, "orientation '" + value + "', expected up, down, horizontal or none");
}

template <typename Enum>
Enum enum_keyword(py::handle value, Enum fallback, const std::string& key)
{
  const std::string text = py::str(value).cast<std::string>();
  for (const std::string& c : cli::choices(fallback))
    if (c == text) return cli::from_word(text, fallback);
  std::string list;
  for (const std::string& c : cli::choices(fallback)) list += (list.empty() ? "" : ", ") + c;
  throw Input_error(key, "'" + text + "', expected one of " + list);
}

double number_keyword(py::handle value, const std::string& key, double lo, double hi)
{
  double x;
  try {
    x = value.cast<double>();
  } catch (py::cast_error&) {
    throw Input_error(key, "expected a number, got " + py::repr(value).cast<std::string>());
  }
  if (!(x >= lo && x <= hi))
    throw Input_error(key, std::to_string(x) + " is out of range, expected [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return x;
}

int int_keyword(py::handle value, const std::string& key, int lo, int hi)
{
  const double x = number_keyword(value, key, lo, hi);
  if (x != std::floor(x)) throw Input_error(key, "expected an integer, got " + std::to_string(x));
  return int(x);
}

} // namespace

Mesh mesh_from_arrays(py::handle vertices_obj, py::handle faces_obj)
{
  const py::array vertices = as_array(vertices_obj, "vertices");
  if (vertices.ndim() != 2 || vertices.shape(1) != 3 || vertices.shape(0) == 0)
    throw Input_error("vertices", "shape " + shape_string(vertices) + ", expected (V, 3) with V > 0");
  if (vertices.dtype().kind() != 'f')
    throw Input_error("vertices", "dtype " + dtype_string(vertices) + ", expected float64 (or float32)");
  const py::array faces = as_array(faces_obj, "faces");
  if (faces.ndim() != 2 || faces.shape(1) != 3 || faces.shape(0) == 0)
    throw Input_error("faces", "shape " + shape_string(faces) + ", expected (F, 3) with F > 0: vertex indices");
  if (faces.dtype().kind() != 'i' && faces.dtype().kind() != 'u')
    throw Input_error("faces", "dtype " + dtype_string(faces) + ", expected an integer type (int32 or int64)");

  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles v = Doubles::ensure(vertices);  // no copy of a C-contiguous float64 array
  if (!v) throw py::error_already_set();
  internal::Triangle_soup soup;
  const std::size_t V = std::size_t(v.shape(0)), F = std::size_t(faces.shape(0));
  soup.points.reserve(V);
  const double* pv = v.data();
  for (std::size_t i = 0; i < V; ++i) {
    const double x = pv[3 * i], y = pv[3 * i + 1], z = pv[3 * i + 2];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw Input_error("vertices", "row " + std::to_string(i) + ": coordinate is not a finite number");
    soup.points.emplace_back(x, y, z);
  }
  soup.triangles.resize(F);
  // int32 and int64 arrays are read in place; other integer types through one int64 copy.
  auto read_faces = [&](const auto* pf) {
    for (std::size_t t = 0; t < F; ++t) {
      for (int k = 0; k < 3; ++k) {
        const long long index = static_cast<long long>(pf[3 * t + k]);
        if (index < 0 || std::size_t(index) >= V)
          throw Input_error("faces", "row " + std::to_string(t) + ": vertex index " + std::to_string(index) +
                                       " out of range, the mesh has " + std::to_string(V) + " vertices");
        soup.triangles[t][k] = std::size_t(index);
      }
      const auto& tri = soup.triangles[t];
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
        throw Input_error("faces", "row " + std::to_string(t) + ": a vertex index is repeated, expected three "
                                     "distinct vertices per face");
    }
  };
  if (faces.dtype().kind() == 'i' && faces.dtype().itemsize() == 4) {
    const auto f = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(faces);
    if (!f) throw py::error_already_set();
    read_faces(f.data());
  } else {
    const auto f = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(faces);
    if (!f) throw py::error_already_set();
    read_faces(f.data());
  }
  Mesh_read_report report;
  return internal::triangle_soup_to_mesh("faces", soup, report);
}

Mesh_arrays mesh_arrays_from_python(py::handle vertices, py::handle faces)
{
  const Mesh mesh = mesh_from_arrays(vertices, faces);
  Mesh_arrays out;
  out.triangles = make_triangle_arrays(mesh);
  out.adjacency = mesh_face_adjacency(mesh);
  return out;  // the mesh (about 70 bytes a face) is freed here, before any stage runs
}

std::vector<Class_info> classes_from_python(py::handle classes)
{
  std::vector<Class_info> out;
  if (py::isinstance<py::str>(classes)) throw Input_error("classes", "expected a list of classes, got a string");
  std::size_t i = 0;
  for (py::handle c : classes) {
    const std::string what = "classes[" + std::to_string(i) + "]";
    Class_info info;
    if (py::isinstance<Class_info>(c)) {
      info = c.cast<Class_info>();
    } else if (py::isinstance<py::str>(c)) {
      info.name = c.cast<std::string>();
    } else if (py::isinstance<py::dict>(c)) {
      py::dict d = py::reinterpret_borrow<py::dict>(c);
      if (!d.contains("name")) throw Input_error(what, "a dict needs the key 'name'");
      info.name = py::str(d["name"]).cast<std::string>();
      if (d.contains("rgb")) info.rgb = d["rgb"].cast<std::array<std::uint8_t, 3>>();
      if (d.contains("orientation") && !d["orientation"].is_none())
        info.orientation = orientation_from_word(py::str(d["orientation"]).cast<std::string>(), what);
    } else {
      throw Input_error(what, "expected an sml.ClassInfo, a name or a dict, got " +
                                py::repr(c).cast<std::string>());
    }
    info.index = int(i++);
    out.push_back(info);
  }
  if (out.empty()) throw Input_error("classes", "no classes");
  return out;
}

namespace {

View view_from_dict(const py::dict& d, const std::string& what)
{
  View view;
  py::dict camera = d;
  if (d.contains("camera")) camera = d["camera"].cast<py::dict>();
  auto need = [&](const py::dict& dict, const char* key) -> py::object {
    if (!dict.contains(key)) throw Input_error(what, std::string("missing the key '") + key + "'");
    return dict[key];
  };
  const std::string model = py::str(camera.contains("model") ? camera["model"] : need(camera, "model_name"))
                              .cast<std::string>();
  if (!parse_camera_model(model, view.camera.model))
    throw Input_error(what, "camera model '" + model + "', expected " + camera_model_list());
  view.camera.width = need(camera, "width").cast<int>();
  view.camera.height = need(camera, "height").cast<int>();
  if (view.camera.width <= 0 || view.camera.height <= 0)
    throw Input_error(what, "image size " + std::to_string(view.camera.width) + "x" +
                              std::to_string(view.camera.height) + ", expected positive width and height");
  view.camera.params = need(camera, "params").cast<std::vector<double>>();
  if (int(view.camera.params.size()) != camera_model_num_params(view.camera.model))
    throw Input_error(what, "camera model " + model + " has " +
                              std::to_string(camera_model_num_params(view.camera.model)) + " parameters, got " +
                              std::to_string(view.camera.params.size()));
  if (camera.contains("id")) view.camera.id = camera["id"].cast<int>();
  if (d.contains("R")) {
    view.pose.R = d["R"].cast<Eigen::Matrix3d>();
    view.pose.t = need(d, "t").cast<Eigen::Vector3d>();
  } else {
    const std::vector<double> q = need(d, "qvec").cast<std::vector<double>>();
    const std::vector<double> t = need(d, "tvec").cast<std::vector<double>>();
    if (q.size() != 4 || t.size() != 3) throw Input_error(what, "qvec needs 4 values (w, x, y, z), tvec 3");
    view.pose = pose_from_colmap(q[0], q[1], q[2], q[3], Eigen::Vector3d(t[0], t[1], t[2]));
  }
  if (!view.pose.R.allFinite() || !view.pose.t.allFinite()) throw Input_error(what, "pose is not finite");
  if (d.contains("name")) view.name = py::str(d["name"]).cast<std::string>();
  if (d.contains("image_id")) view.image_id = d["image_id"].cast<int>();
  view.stem = std::filesystem::path(view.name).replace_extension().string();
  return view;
}

} // namespace

std::vector<View> views_from_python(py::handle views)
{
  std::vector<View> out;
  std::size_t i = 0;
  for (py::handle v : views) {
    const std::string what = "views[" + std::to_string(i++) + "]";
    if (py::isinstance<View>(v)) {
      out.push_back(v.cast<View>());
      const Camera& c = out.back().camera;
      if (int(c.params.size()) != camera_model_num_params(c.model))
        throw Input_error(what, std::string("camera model ") + camera_model_name(c.model) + " has " +
                                  std::to_string(camera_model_num_params(c.model)) + " parameters, got " +
                                  std::to_string(c.params.size()));
    } else if (py::isinstance<py::dict>(v)) {
      out.push_back(view_from_dict(py::reinterpret_borrow<py::dict>(v), what));
    } else {
      throw Input_error(what, "expected an sml.View or a dict (model, width, height, params, qvec, tvec), got " +
                                py::repr(v).cast<std::string>());
    }
    if (out.back().name.empty()) out.back().name = out.back().stem = "view" + std::to_string(i - 1);
  }
  if (out.empty()) throw Input_error("views", "no views");
  return out;
}

Likelihood_image likelihood_from_array(py::handle obj, int num_classes, const std::string& what)
{
  py::array a = as_array(obj, what);
  const char kind = a.dtype().kind();
  const py::ssize_t item = a.dtype().itemsize();
  Likelihood_image::Storage storage;
  if (kind == 'f' && item == 4) storage = Likelihood_image::Storage::float32;
  else if (kind == 'f' && item == 2) storage = Likelihood_image::Storage::float16;
  else if (kind == 'u' && item == 1) storage = Likelihood_image::Storage::uint8;
  else
    throw Input_error(what, "dtype " + dtype_string(a) +
                              ", expected float32, float16 or uint8 scores (H, W, C), or uint8 labels (H, W)");
  if (big_endian(a)) throw Input_error(what, "dtype " + dtype_string(a) + " is big-endian, expected native order");
  const bool labels = a.ndim() == 2 && storage == Likelihood_image::Storage::uint8;
  if (labels) storage = Likelihood_image::Storage::hard_labels;
  if (!labels && (a.ndim() != 3 || a.shape(2) != num_classes))
    throw Input_error(what, "shape " + shape_string(a) + ", expected (H, W, " + std::to_string(num_classes) +
                              "): height, width, one score per class");
  if (a.shape(0) <= 0 || a.shape(1) <= 0 || a.shape(0) > (1 << 20) || a.shape(1) > (1 << 20))
    throw Input_error(what, "shape " + shape_string(a) + ", expected a height and a width in [1, 2^20]");
  if (!(a.flags() & py::array::c_style))
    a = py::module_::import("numpy").attr("ascontiguousarray")(a).cast<py::array>();
  const int height = int(a.shape(0)), width = int(a.shape(1));
  const std::size_t values = std::size_t(height) * std::size_t(width) * (labels ? 1 : std::size_t(num_classes));
  const std::size_t bytes = values * std::size_t(item);
  const auto* data = static_cast<const std::uint8_t*>(a.data());
  if (storage == Likelihood_image::Storage::float32)
    check_ieee<std::uint32_t>(what, data, values, std::size_t(width), num_classes, 0x7f800000u, 0x007fffffu);
  else if (storage == Likelihood_image::Storage::float16)
    check_ieee<std::uint16_t>(what, data, values, std::size_t(width), num_classes, 0x7c00u, 0x03ffu);
  else if (labels)
    for (std::size_t i = 0; i < values; ++i)
      if (data[i] != 255 && data[i] >= num_classes)
        throw Input_error(what, "label " + std::to_string(data[i]) + " at pixel (x=" + std::to_string(i % width) +
                                  ", y=" + std::to_string(i / width) + "), expected a class index < " +
                                  std::to_string(num_classes) + " or 255 (unknown)");
  // The image shares the array's buffer and keeps the array alive.
  auto* holder = new py::object(a);
  std::shared_ptr<const std::uint8_t> shared(data, [holder](const std::uint8_t*) {
    py::gil_scoped_acquire gil;
    delete holder;
  });
  return Likelihood_image::from_shared(width, height, num_classes, storage, std::move(shared), bytes);
}

std::shared_ptr<const Likelihood_source> likelihood_source_from_python(py::object likelihoods, std::size_t num_views,
                                                                         int num_classes,
                                                                         std::shared_ptr<Cancel_flag> cancel)
{
  if (likelihoods.is_none()) return nullptr;
  if (PyCallable_Check(likelihoods.ptr())) {
    std::shared_ptr<py::object> f = shared_object(likelihoods);
    return std::make_shared<const Memory_likelihood_source>(
      [f, num_classes, cancel](std::size_t index) -> std::optional<Likelihood_image> {
        cancel->check();
        py::gil_scoped_acquire gil;
        py::object scores = (*f)(index);
        if (scores.is_none()) return std::nullopt;
        return likelihood_from_array(scores, num_classes, "likelihoods(" + std::to_string(index) + ")");
      },
      "likelihoods callable");
  }
  if (py::isinstance<py::str>(likelihoods) || !py::isinstance<py::sequence>(likelihoods))
    throw Input_error("likelihoods", "expected a list of arrays (one per view) or a callable f(view_index), got " +
                                       py::repr(py::type::of(likelihoods)).cast<std::string>());
  const py::sequence list = likelihoods.cast<py::sequence>();
  if (std::size_t(py::len(list)) != num_views)
    throw Input_error("likelihoods", std::to_string(py::len(list)) + " arrays for " + std::to_string(num_views) +
                                       " views, expected one per view (None for a view without scores)");
  auto images = std::make_shared<std::vector<std::optional<Likelihood_image>>>();
  images->reserve(num_views);
  for (std::size_t i = 0; i < num_views; ++i) {
    py::object item = list[i];
    if (item.is_none()) images->emplace_back(std::nullopt);
    else images->emplace_back(likelihood_from_array(item, num_classes, "likelihoods[" + std::to_string(i) + "]"));
  }
  return std::make_shared<const Memory_likelihood_source>(
    [images, cancel](std::size_t index) -> std::optional<Likelihood_image> {
      cancel->check();
      return index < images->size() ? (*images)[index] : std::nullopt;
    },
    "likelihoods");
}

py::dict default_labeling_keywords()
{
  const Labeling_options o;
  py::dict d;
  d["method"] = cli::word(o.method);
  d["prior"] = o.prior.name();
  d["mu1"] = py::none();
  d["mu2"] = py::none();
  d["mu3"] = py::none();
  d["coarse_smoothness"] = o.coarse_smoothness;
  d["data_epsilon"] = o.data_epsilon;
  d["cell_size"] = py::none();
  d["cell_fraction"] = o.local.cell_fraction;
  d["azimuth_bins"] = o.local.azimuth_bins;
  d["inclination_bins"] = o.local.inclination_bins;
  d["normalization"] = cli::word(o.local.normalization);
  d["frequency_weight"] = o.local.frequency_weight;
  d["orientation_weight"] = o.local.orientation_weight;
  d["prior_rounds"] = o.prior_rounds;
  d["prior_rounds_settle"] = o.prior_rounds_settle;
  d["histograms_from"] = cli::word(o.histograms_from);
  d["orientation"] = py::none();
  d["up"] = py::make_tuple(o.up.x(), o.up.y(), o.up.z());
  d["robust_confidence"] = o.robust.confidence_exponent;
  d["robust_agreement"] = o.robust.require_agreement;
  d["robust_pseudo_count"] = o.robust.pseudo_count;
  d["robust_multiscale"] = o.robust.multiscale;
  d["solver"] = solver_or_default(o.solver_backend).name;
  d["max_sweeps"] = o.solver.max_sweeps;
  d["tolerance"] = o.solver.relative_tolerance;
  d["hard_confidence"] = o.data.hard_confidence;
  d["visibility"] = cli::word(o.data.visibility.backend);
  d["cull_back_faces"] = o.data.visibility.cull_back_faces;
  d["unseen"] = cli::word(o.unseen);
  d["face_visibility"] = o.face_visibility;
  d["visibility_cache"] = py::none();
  d["threads"] = py::none();
  d["progress"] = py::none();
  return d;
}

py::object apply_labeling_keywords(Labeling_options& o, py::dict keywords, int& threads,
                                   std::vector<Class_info>* classes, std::shared_ptr<Cancel_flag> cancel)
{
  const py::dict known = default_labeling_keywords();
  py::object progress = py::none();
  threads = 0;
  for (auto item : keywords) {
    const std::string key = py::str(item.first).cast<std::string>();
    const py::handle value = item.second;
    if (!known.contains(key.c_str())) {
      std::string list;
      for (auto k : known) list += (list.empty() ? "" : ", ") + py::str(k.first).cast<std::string>();
      throw py::type_error("unexpected keyword argument '" + key + "'; the options are: " + list);
    }
    if (value.is_none() && key != "progress" && key != "threads" && key != "mu1" && key != "mu2" && key != "mu3" &&
        key != "cell_size" && key != "orientation")
      continue;  // None: the default
    if (key == "method") o.method = enum_keyword(value, o.method, key);
    else if (key == "prior") {
      const std::string name = py::str(value).cast<std::string>();
      if (!find_prior(name)) {
        std::string list;
        for (const Prior_entry* e : registered_priors()) list += (list.empty() ? "" : ", ") + e->name;
        throw Input_error("prior", "'" + name + "' is not a registered prior, expected one of " + list);
      }
      o.prior = name;
    } else if (key == "mu1" || key == "mu2" || key == "mu3") {
      std::optional<double>& mu = key == "mu1" ? o.mu1 : key == "mu2" ? o.mu2 : o.mu3;
      if (value.is_none()) mu.reset();
      else mu = number_keyword(value, key, 0.0, 1e12);
    } else if (key == "coarse_smoothness") o.coarse_smoothness = number_keyword(value, key, 0.0, 1e12);
    else if (key == "data_epsilon") o.data_epsilon = float(number_keyword(value, key, 1e-30, 1.0));
    else if (key == "cell_size") o.local.cell_size = value.is_none() ? Labeling_options().local.cell_size
                                                                     : number_keyword(value, key, 1e-300, 1e300);
    else if (key == "cell_fraction") o.local.cell_fraction = number_keyword(value, key, 1e-6, 1.0);
    else if (key == "azimuth_bins") o.local.azimuth_bins = int_keyword(value, key, 1, 4096);
    else if (key == "inclination_bins") o.local.inclination_bins = int_keyword(value, key, 1, 4096);
    else if (key == "normalization") o.local.normalization = enum_keyword(value, o.local.normalization, key);
    else if (key == "frequency_weight") o.local.frequency_weight = number_keyword(value, key, 0.0, 1e12);
    else if (key == "orientation_weight") o.local.orientation_weight = number_keyword(value, key, 0.0, 1e12);
    else if (key == "prior_rounds") o.prior_rounds = int_keyword(value, key, 1, 1000);
    else if (key == "prior_rounds_settle") o.prior_rounds_settle = number_keyword(value, key, 0.0, 1.0);
    else if (key == "histograms_from") o.histograms_from = enum_keyword(value, o.histograms_from, key);
    else if (key == "orientation") {
      if (value.is_none()) continue;
      if (!classes) throw Input_error("orientation", "not an option of this function");
      for (auto kv : value.cast<py::dict>()) {
        const std::string name = py::str(kv.first).cast<std::string>();
        const auto orientation = orientation_from_word(py::str(kv.second).cast<std::string>(), "orientation");
        bool found = false;
        for (Class_info& c : *classes)
          if (c.name == name || std::to_string(c.index) == name) c.orientation = orientation, found = true;
        if (!found) throw Input_error("orientation", "no class named " + name);
      }
    } else if (key == "up") {
      const std::vector<double> up = value.cast<std::vector<double>>();
      if (up.size() != 3 || !std::isfinite(up[0]) || !std::isfinite(up[1]) || !std::isfinite(up[2]))
        throw Input_error("up", "expected three finite numbers");
      o.up = Eigen::Vector3d(up[0], up[1], up[2]);
    } else if (key == "robust_confidence") o.robust.confidence_exponent = number_keyword(value, key, 0.0, 16.0);
    else if (key == "robust_agreement") o.robust.require_agreement = value.cast<bool>();
    else if (key == "robust_pseudo_count") o.robust.pseudo_count = number_keyword(value, key, 0.0, 1e9);
    else if (key == "robust_multiscale") o.robust.multiscale = value.cast<bool>();
    else if (key == "solver") {
      const std::string name = py::str(value).cast<std::string>();
      if (name == potts_solver(Cgal_alpha_expansion_tag()).name) o.solver_backend = potts_solver(Cgal_alpha_expansion_tag());
      else if (name == potts_solver(Sml_alpha_expansion_tag()).name) o.solver_backend = Potts_solver();
      else
        throw Input_error("solver", "'" + name + "', expected " + potts_solver(Sml_alpha_expansion_tag()).name +
                                      " or " + potts_solver(Cgal_alpha_expansion_tag()).name);
    } else if (key == "max_sweeps") o.solver.max_sweeps = int_keyword(value, key, 1, 1000);
    else if (key == "tolerance") o.solver.relative_tolerance = number_keyword(value, key, 0.0, 1.0);
    else if (key == "hard_confidence") o.data.hard_confidence = float(number_keyword(value, key, 0.0, 1.0));
    else if (key == "visibility") o.data.visibility.backend = enum_keyword(value, o.data.visibility.backend, key);
    else if (key == "cull_back_faces") o.data.visibility.cull_back_faces = value.cast<bool>();
    else if (key == "unseen") o.unseen = enum_keyword(value, o.unseen, key);
    else if (key == "face_visibility") o.face_visibility = value.cast<bool>();
    else if (key == "visibility_cache")  // a folder (str or os.PathLike), created when missing
      o.data.visibility_cache = std::make_shared<const Visibility_cache>(
        py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>());
    else if (key == "threads") threads = value.is_none() ? 0 : int_keyword(value, key, 0, 4096);
    else if (key == "progress") progress = py::reinterpret_borrow<py::object>(value);
  }
  // Every callback checks for Ctrl-C; the progress callable also hears of each step.
  if (!progress.is_none()) {
    std::shared_ptr<py::object> f = shared_object(progress);
    o.data.progress = [f, cancel](std::size_t done, std::size_t total) {
      cancel->check();
      py::gil_scoped_acquire gil;
      (*f)("data term", done, total);
    };
    o.solver.sweep_done = [f, cancel](int sweep, int max_sweeps, double) {
      cancel->check();
      py::gil_scoped_acquire gil;
      (*f)("sweep", sweep, max_sweeps);
    };
    o.stage_done = [f, cancel](const char* stage) {
      cancel->check();
      py::gil_scoped_acquire gil;
      (*f)(stage, 1, 1);
    };
  } else {
    o.data.progress = [cancel](std::size_t, std::size_t) { cancel->check(); };
    o.solver.sweep_done = [cancel](int, int, double) { cancel->check(); };
    o.stage_done = [cancel](const char*) { cancel->check(); };
  }
  return progress;
}

py::object json_to_python(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

void run_without_gil(const std::function<void()>& work, int threads, Cancel_flag& cancel)
{
  std::exception_ptr error;
  std::optional<py::error_already_set> interrupt;
  std::mutex mutex;
  std::condition_variable done_cv;
  bool done = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        if (threads > 0) {
          tbb::task_arena arena(threads);
          arena.execute(work);
        } else {
          work();
        }
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
      done_cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!done) {
      if (done_cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
      if (interrupt) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          interrupt.emplace();  // fetches KeyboardInterrupt (or what the handler raised)
          cancel.requested = true;
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupt) throw *interrupt;
  if (error) std::rethrow_exception(error);
}

} // namespace sml::python
