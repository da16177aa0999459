// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PYTHON_CONVERT_H
#define SML_PYTHON_CONVERT_H

// The Python module's conversions between NumPy arrays / Python objects and
// the library's types, the checks of bad input (raised as sml::Input_error,
// which the module maps to sml.InputError), and the running of library work
// with the GIL released, interruptible by Ctrl-C.

#include <sml/labeling_options.h>
#include <sml/likelihood_source.h>
#include <sml/mesh.h>
#include <sml/scene.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace sml::python {

namespace py = pybind11;

/// Thrown from the library's callbacks when the user interrupted the run.
struct Interrupted : std::exception
{
  const char* what() const noexcept override { return "interrupted"; }
};

/// Shared between the thread that waits for Ctrl-C and the library's callbacks.
struct Cancel_flag
{
  std::atomic<bool> requested{false};
  /// Throws Interrupted when the run was interrupted.
  void check() const
  {
    if (requested.load(std::memory_order_relaxed)) throw Interrupted();
  }
};

/// A mesh from (V, 3) float vertices and (F, 3) integer faces: the Surface_mesh
/// read_scene would build from the same arrays (vertex i is row i, face f is row
/// f, repaired as read_mesh repairs a soup that is not a polygon mesh).
/// \throws Input_error naming the array, the row and what was expected
Mesh mesh_from_arrays(py::handle vertices, py::handle faces);

/// What the pipeline needs of a mesh given as arrays: the triangles and the
/// face adjacency of the Surface_mesh mesh_from_arrays builds (so the labels are
/// the program's), without keeping that mesh through the run.
struct Mesh_arrays
{
  Triangle_arrays triangles;
  std::vector<std::array<std::uint32_t, 2>> adjacency;
  std::size_t num_faces() const { return triangles.num_faces(); }
};
/// \throws Input_error as mesh_from_arrays
Mesh_arrays mesh_arrays_from_python(py::handle vertices, py::handle faces);

/// The classes from a list of sml.ClassInfo, names, or dicts (name, rgb, orientation).
std::vector<Class_info> classes_from_python(py::handle classes);

/// The views from a list of sml.View or pycolmap-like dicts.
std::vector<View> views_from_python(py::handle views);

/// The scores of one view from a NumPy array: (H, W, C) float32, float16 or
/// uint8 scores, or (H, W) uint8 hard labels (255 = unknown). The image shares
/// the array's storage (a C-contiguous copy is made only for a non-contiguous
/// array) and keeps it alive. Floats are checked (finite, >= 0), labels too.
/// \param what names the array in errors ("likelihoods[3]")
/// \pre the GIL is held
Likelihood_image likelihood_from_array(py::handle array, int num_classes, const std::string& what);

/// The likelihood source for `likelihoods`: None (the views' files), a list
/// of arrays (one per view, None = no scores), or a callable f(view_index)
/// called once per view from the library's worker threads (with the GIL).
std::shared_ptr<const Likelihood_source> likelihood_source_from_python(py::object likelihoods,
                                                                         std::size_t num_views, int num_classes,
                                                                         std::shared_ptr<Cancel_flag> cancel);

/// Applies the keyword options of the program's flags (sml label --help) to
/// `options`; every key not given keeps the library's default. Also sets
/// `threads` (0 = all cores) and returns the progress callable (or None).
/// \throws py::type_error for an unknown keyword, Input_error for a bad value
py::object apply_labeling_keywords(Labeling_options& options, py::dict keywords, int& threads,
                                   std::vector<Class_info>* classes, std::shared_ptr<Cancel_flag> cancel);

/// The defaults of every keyword, from a default Labeling_options.
py::dict default_labeling_keywords();

/// JSON text -> Python object (json.loads).
py::object json_to_python(const std::string& text);

/// Runs `work` on a thread of its own inside a TBB arena of `threads` workers
/// (0: all cores) with the GIL released; the calling thread checks for
/// Ctrl-C every 50 ms and, when it comes, asks the callbacks to stop through
/// `cancel`, waits for the work to unwind, and raises KeyboardInterrupt.
void run_without_gil(const std::function<void()>& work, int threads, Cancel_flag& cancel);

} // namespace sml::python

#endif // SML_PYTHON_CONVERT_H
