// SPDX-License-Identifier: GPL-3.0-or-later
// read_scene: a scene folder (doc/scene_format.md) into a Scene.
#include <sml/error.h>
#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include "io/input_mesh_order.h"
#include "io/mesh_soup.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sml {

namespace {

std::filesystem::path first_existing_mesh(const std::filesystem::path& folder)
{
  for (const char* name : {"mesh.ply", "mesh.off", "mesh.obj"}) {
    const std::filesystem::path p = folder / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  throw Input_error(folder, "no mesh: expected mesh.ply, mesh.off or mesh.obj");
}

// The recentring origin: per coordinate, the median of the vertices that faces
// use (the lower middle one, an input value), rounded to integers. X - origin
// is then exact in doubles when |X - origin| < |X| (both are multiples of the
// ulp of X), as for UTM-scale meshes, so adding the origin back restores the
// file's coordinates bit for bit. A median, not the centre of the bounding
// box: vertices no face uses (a stray 0,0,0 in a UTM-scale mesh) do not count,
// and a small component far away (1e7 off) moves it by a vertex or two, not by
// half the distance, which would leave the scene's coordinates and the views'
// translations at 1e7 and their differences, the camera-space coordinates,
// with 1e-9 of rounding. No face: the median of every vertex.
Eigen::Vector3d recentring_origin(const internal::Triangle_soup& soup)
{
  std::vector<std::uint8_t> used(soup.points.size(), soup.triangles.empty() ? 1 : 0);
  for (const auto& t : soup.triangles)
    for (const std::size_t v : t) used[v] = 1;
  std::vector<double> values;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t v = 0; v < soup.points.size(); ++v)
      if (used[v]) values.push_back(soup.points[v][axis]);
    if (values.empty()) break;
    const auto middle = values.begin() + std::ptrdiff_t((values.size() - 1) / 2);
    std::nth_element(values.begin(), middle, values.end());
    origin[axis] = std::round(*middle);
  }
  return origin;
}

/// What is at `path`: nothing (an empty string and false), a regular file
/// (true), or something a likelihood or ground-truth file cannot be, named in
/// `what` (a directory, a FIFO, a symbolic link loop or to nothing), which
/// is bad input, not a missing file.
bool regular_file_at(const std::filesystem::path& path, std::string& what)
{
  namespace fs = std::filesystem;
  what.clear();
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (ec || link.type() == fs::file_type::not_found) return false;
  const fs::file_status target = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    what = ec == std::errc::too_many_symbolic_link_levels ? "a symbolic link loop"
                                                         : "not readable (" + ec.message() + ")";
    return false;
  }
  switch (target.type()) {
  case fs::file_type::regular: return true;
  case fs::file_type::not_found: what = "a symbolic link to nothing"; break;
  case fs::file_type::directory: what = "a directory"; break;
  case fs::file_type::fifo: what = "a FIFO (named pipe)"; break;
  case fs::file_type::socket: what = "a socket"; break;
  default: what = "a special file"; break;
  }
  return false;
}

} // namespace

Scene read_scene(const std::filesystem::path& folder, const Scene_read_options& options)
{
  return read_scene(folder, options, nullptr);
}

Scene read_scene(const std::filesystem::path& folder, const Scene_read_options& options, Mesh_read_report* mesh_report)
{
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw Input_error(folder, "not a scene folder (no such directory)");
  Scene scene;
  scene.root = folder;

  // Classes first: they are cheap, and a broken classes.txt should not wait for a 5M-face mesh.
  scene.classes = read_classes(options.classes_file.empty() ? folder / "classes.txt" : options.classes_file);

  const std::filesystem::path sparse = options.sparse_dir.empty() ? folder / "sparse" : options.sparse_dir;
  scene.views = read_colmap_model(sparse);
  if (scene.views.empty()) {
    const bool text = std::filesystem::is_regular_file(sparse / "images.txt", ec);
    throw Input_error(sparse / (text ? "images.txt" : "images.bin"), "no image: expected at least one calibrated view");
  }

  scene.mesh_path = first_existing_mesh(folder);
  Mesh_read_report local_report;
  Mesh_read_report& report = mesh_report ? *mesh_report : local_report;
  report = Mesh_read_report();
  internal::Triangle_soup soup;
  internal::read_triangle_soup(scene.mesh_path, soup, report);
  scene.origin = recentring_origin(soup);
  const Vector_3 shift(scene.origin.x(), scene.origin.y(), scene.origin.z());
  // The writers give the file's coordinates back as (X - origin) + origin;
  // where that is not X bit for bit (small coordinates next to an integer
  // origin), the file's points are kept for them (input_mesh_order.h): 24 bytes
  // a vertex, only for such scenes.
  std::vector<Point_3> file_points;
  for (const Point_3& p : soup.points)
    if ((p - shift) + shift != p) {
      file_points = soup.points;
      break;
    }
  for (Point_3& p : soup.points) p = p - shift;
  scene.mesh = internal::triangle_soup_to_mesh(scene.mesh_path, soup, report, options.strict);
  if (!file_points.empty()) internal::attach_input_points(scene.mesh, file_points);

  for (View& view : scene.views) {
    view.pose = view.pose.recentred(scene.origin);
    const std::filesystem::path npy = folder / "likelihoods" / (view.stem + ".npy");
    const std::filesystem::path png = folder / "likelihoods" / (view.stem + ".png");
    const std::string of_image =
      "likelihoods of image " + std::to_string(view.image_id) + " '" + view.name + "' of " + sparse.string();
    std::string what;
    if (regular_file_at(npy, what)) view.likelihood_path = npy;
    else if (!what.empty()) throw Input_error(npy, "is " + what + ", expected the " + of_image);
    else if (regular_file_at(png, what)) view.likelihood_path = png;
    else if (!what.empty()) throw Input_error(png, "is " + what + ", expected the " + of_image);
    else if (options.require_likelihoods)
      throw Input_error(npy, "missing (and no " + png.filename().string() + "): " + of_image);
    if (options.read_ground_truth) {
      const std::filesystem::path gt = folder / "gt" / (view.stem + ".png");
      if (regular_file_at(gt, what)) view.gt_path = gt;
      else if (!what.empty())
        throw Input_error(gt, "is " + what + ", expected the ground-truth labels of image '" + view.name + "'");
    }
  }

  if (options.read_ground_truth) {
    const std::filesystem::path gt_faces = folder / "gt_faces.txt";
    if (std::filesystem::is_regular_file(gt_faces, ec))
      scene.gt_faces = read_face_labels(gt_faces, scene.mesh.number_of_faces(), scene.num_classes());
  }
  return scene;
}

} // namespace sml
