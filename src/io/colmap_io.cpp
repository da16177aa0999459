// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP text model: sparse/cameras.txt and sparse/images.txt.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>

#include "io/colmap_cameras.h"
#include "io/image_names.h"
#include "io/text_parsing.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_set>

namespace sml {

namespace {

std::map<int, Camera> read_cameras(const std::filesystem::path& path)
{
  internal::Text_lines lines(path);
  std::map<int, Camera> cameras;
  std::vector<std::string_view> tok;
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view content = internal::trim(line);
    if (content.empty() || content.front() == '#') continue;
    internal::split_whitespace(content, tok);
    const std::size_t ln = lines.line_number();
    if (tok.size() < 4)
      throw Input_error(path, ln, "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS...', found " +
                                    std::to_string(tok.size()) + " fields");
    Camera cam;
    if (!internal::parse_int(tok[0], cam.id))
      throw Input_error(path, ln, "field CAMERA_ID: expected an integer, found " + internal::quoted(tok[0]));
    if (cameras.count(cam.id)) throw Input_error(path, ln, "field CAMERA_ID: duplicate camera " + std::to_string(cam.id));
    if (!parse_camera_model(std::string(tok[1]), cam.model))
      throw Input_error(path, ln, "field MODEL: unknown camera model " + internal::quoted(tok[1]) + ", expected " +
                                    camera_model_list());
    if (!internal::parse_int(tok[2], cam.width) || cam.width <= 0)
      throw Input_error(path, ln, "field WIDTH: expected a positive integer, found " + internal::quoted(tok[2]));
    if (!internal::parse_int(tok[3], cam.height) || cam.height <= 0)
      throw Input_error(path, ln, "field HEIGHT: expected a positive integer, found " + internal::quoted(tok[3]));
    const int expected = camera_model_num_params(cam.model);
    if (static_cast<int>(tok.size()) - 4 != expected)
      throw Input_error(path, ln, std::string("field PARAMS: model ") + camera_model_name(cam.model) + " has " +
                                    std::to_string(expected) + " parameters, found " +
                                    std::to_string(tok.size() - 4) + "; expected " +
                                    camera_model_params_info(cam.model));
    cam.params.resize(expected);
    for (int k = 0; k < expected; ++k)
      if (!internal::parse_double(tok[4 + k], cam.params[k]))
        throw Input_error(path, ln, "field PARAMS[" + std::to_string(k) + "]: expected a finite number, found " +
                                      internal::quoted(tok[4 + k]));
    if (!(cam.fx() > 0.0) || !(cam.fy() > 0.0))
      throw Input_error(path, ln, "field PARAMS: focal length must be positive");
    int at = 0;
    if (const std::string problem = camera_params_problem(cam.model, cam.params, &at); !problem.empty())
      throw Input_error(path, ln, "field PARAMS[" + std::to_string(at) + "]: " + problem);
    cameras.emplace(cam.id, std::move(cam));
  }
  return cameras;
}

// A POINTS2D line is a sequence of "X Y POINT3D_ID" triplets. Only its shape
// is checked: sml does not use the points, and a wrong shape means the file
// lost its two-lines-per-image structure.
bool looks_like_points2d(std::string_view line, std::vector<std::string_view>& tok)
{
  internal::split_whitespace(line, tok);
  if (tok.size() % 3 != 0) return false;
  for (std::size_t i = 0; i < tok.size(); i += 3) {
    double v;
    long long id;
    if (!internal::parse_double(tok[i], v) || !internal::parse_double(tok[i + 1], v) ||
        !internal::parse_long(tok[i + 2], id))
      return false;
  }
  return true;
}

} // namespace

std::vector<View> read_colmap_text(const std::filesystem::path& cameras_txt, const std::filesystem::path& images_txt)
{
  const std::map<int, Camera> cameras = read_cameras(cameras_txt);
  const std::filesystem::path& path = images_txt;
  internal::Text_lines lines(path);
  std::vector<View> views;
  std::unordered_set<int> ids;
  std::set<std::string, std::less<>> names;
  internal::Image_stems stems;
  std::vector<std::string_view> tok;
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view content = internal::trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::size_t ln = lines.line_number();
    internal::split_whitespace(content, tok);
    if (tok.size() < 10)
      throw Input_error(path, ln, "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', found " +
                                    std::to_string(tok.size()) + " fields");
    View view;
    if (!internal::parse_int(tok[0], view.image_id))
      throw Input_error(path, ln, "field IMAGE_ID: expected an integer, found " + internal::quoted(tok[0]));
    if (!ids.insert(view.image_id).second)
      throw Input_error(path, ln, "field IMAGE_ID: duplicate image " + std::to_string(view.image_id));
    static const char* field[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    double v[7];
    for (int k = 0; k < 7; ++k)
      if (!internal::parse_double(tok[1 + k], v[k]))
        throw Input_error(path, ln, std::string("field ") + field[k] + ": expected a finite number, found " +
                                      internal::quoted(tok[1 + k]));
    const double qnorm = internal::quaternion_norm(v);
    if (!(qnorm > 1e-9))
      throw Input_error(path, ln, "fields QW QX QY QZ: the quaternion has zero norm, expected a rotation");
    int camera_id = 0;
    if (!internal::parse_int(tok[8], camera_id))
      throw Input_error(path, ln, "field CAMERA_ID: expected an integer, found " + internal::quoted(tok[8]));
    const auto cam = cameras.find(camera_id);
    if (cam == cameras.end())
      throw Input_error(path, ln, "field CAMERA_ID: unknown camera " + std::to_string(camera_id) + " (not in " +
                                    cameras_txt.filename().string() + ")");
    // NAME is the rest of the line, so that names with blanks survive.
    const std::size_t name_begin = static_cast<std::size_t>(tok[9].data() - content.data());
    view.name = std::string(internal::trim(content.substr(name_begin)));
    if (!names.insert(view.name).second)
      throw Input_error(path, ln, "field NAME: duplicate image name " + internal::quoted(view.name));
    if (const std::string problem = internal::image_name_problem(view.name); !problem.empty())
      throw Input_error(path, ln, "field NAME: " + problem);
    view.stem = internal::image_stem(view.name);
    if (view.stem.empty()) throw Input_error(path, ln, "field NAME: " + internal::quoted(view.name) + " has no stem");
    if (const std::string clash = stems.add(view.stem, view.name, "line " + std::to_string(ln)); !clash.empty())
      throw Input_error(path, ln, "field NAME: " + clash);
    view.camera = cam->second;
    view.pose = pose_from_colmap(v[0] / qnorm, v[1] / qnorm, v[2] / qnorm, v[3] / qnorm,
                                 Eigen::Vector3d(v[4], v[5], v[6]));
    // The POINTS2D line follows, possibly empty (or missing at the end of the file).
    std::string_view points;
    if (lines.next(points) && !looks_like_points2d(points, tok))
      throw Input_error(path, lines.line_number(),
                        "expected the POINTS2D line of image " + std::to_string(view.image_id) +
                          " (X Y POINT3D_ID triplets, may be empty): images.txt has two lines per image");
    views.push_back(std::move(view));
  }
  return views;
}

void write_colmap_text(const std::filesystem::path& sparse_dir, const std::vector<View>& views)
{
  internal::make_sparse_dir(sparse_dir);
  const std::map<int, const Camera*> cameras = internal::distinct_cameras(views, "write_colmap_text");

  std::ostringstream cam_out;
  cam_out << std::setprecision(std::numeric_limits<double>::max_digits10);
  cam_out << "# Camera list with one line of data per camera:\n"
          << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << cameras.size() << "\n";
  for (const auto& [id, cam] : cameras) {
    if (static_cast<int>(cam->params.size()) != camera_model_num_params(cam->model))
      throw std::invalid_argument("write_colmap_text: camera " + std::to_string(id) + " has a wrong parameter count");
    cam_out << id << ' ' << camera_model_name(cam->model) << ' ' << cam->width << ' ' << cam->height;
    for (double p : cam->params) cam_out << ' ' << p;
    cam_out << '\n';
  }

  std::ostringstream img_out;
  img_out << std::setprecision(std::numeric_limits<double>::max_digits10);
  img_out << "# Image list with two lines of data per image:\n"
          << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
          << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
          << "# Number of images: " << views.size() << "\n";
  for (const View& v : views) {
    Eigen::Quaterniond q(v.pose.R);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs(); // the same rotation; COLMAP's convention QW >= 0
    img_out << v.image_id << ' ' << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << v.pose.t.x()
            << ' ' << v.pose.t.y() << ' ' << v.pose.t.z() << ' ' << v.camera.id << ' ' << v.name << "\n\n";
  }
  write_file_atomically(sparse_dir / "cameras.txt", cam_out.str());
  write_file_atomically(sparse_dir / "images.txt", img_out.str());
}

} // namespace sml
