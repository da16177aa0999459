// SPDX-License-Identifier: GPL-3.0-or-later
// COLMAP binary model: sparse/cameras.bin and sparse/images.bin.
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/colmap_binary.h>
#include <sml/io/scene_io.h>

#include "io/colmap_cameras.h"
#include "io/image_names.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <unordered_set>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "sml reads COLMAP's little-endian binary models by copying memory: a little-endian host is required"
#endif

namespace sml {

namespace {

// Sequential little-endian reads that know where they are, so that an error
// names the record, the field and the byte offset. The 2D points of
// images.bin (most of its bytes) are skipped with a seek, never read.
class Binary_reader
{
public:
  explicit Binary_reader(const std::filesystem::path& path) : m_path(path)
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, "missing");
    m_size = std::filesystem::file_size(path, ec);
    if (ec) throw Input_error(path, "cannot be read: " + ec.message());
    m_in.open(path, std::ios::binary);
    if (!m_in) throw Input_error(path, "cannot be opened");
  }

  const std::filesystem::path& path() const { return m_path; }
  std::uint64_t remaining() const { return m_size - m_offset; }
  bool at_end() const { return m_offset == m_size; }

  template <typename T>
  T read(const std::string& where)
  {
    T value;
    if (remaining() < sizeof(T) || !m_in.read(reinterpret_cast<char*>(&value), sizeof(T)))
      throw fail(where + ": the file ends at byte " + std::to_string(m_size) + " (truncated)");
    m_offset += sizeof(T);
    return value;
  }

  std::string read_string(const std::string& where)
  {
    std::string s;
    for (;;) {
      const char c = read<char>(where);
      if (c == '\0') return s;
      s.push_back(c);
    }
  }

  void skip(std::uint64_t bytes, const std::string& where)
  {
    if (remaining() < bytes)
      throw fail(where + ": " + std::to_string(bytes) + " bytes announced, only " + std::to_string(remaining()) +
                 " left (truncated)");
    m_in.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    m_offset += bytes;
  }

  Input_error fail(const std::string& message) const
  {
    return Input_error(m_path, "byte " + std::to_string(m_offset) + ": " + message);
  }

private:
  std::filesystem::path m_path;
  std::ifstream m_in;
  std::uint64_t m_size = 0, m_offset = 0;
};

std::string record(const char* what, std::uint64_t i) { return std::string(what) + " record " + std::to_string(i + 1); }

std::map<int, Camera> read_cameras_bin(const std::filesystem::path& path)
{
  Binary_reader in(path);
  const std::uint64_t n = in.read<std::uint64_t>("num_cameras");
  // A camera record is at least 24 bytes plus its parameters: a count that
  // cannot fit is a corrupt header, not a reason to allocate.
  if (n > in.remaining() / 24) throw in.fail("num_cameras = " + std::to_string(n) + " does not fit in the file");
  std::map<int, Camera> cameras;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string rec = record("camera", i);
    Camera cam;
    cam.id = in.read<std::int32_t>(rec + ", field camera_id");
    const std::int32_t model_id = in.read<std::int32_t>(rec + ", field model_id");
    if (!camera_model_from_id(model_id, cam.model))
      throw in.fail(rec + " (camera_id " + std::to_string(cam.id) + "), field model_id: unsupported model id " +
                    std::to_string(model_id) + ", expected " + camera_model_list(true));
    const std::uint64_t width = in.read<std::uint64_t>(rec + ", field width");
    const std::uint64_t height = in.read<std::uint64_t>(rec + ", field height");
    if (width == 0 || width > 1u << 20 || height == 0 || height > 1u << 20)
      throw in.fail(rec + " (camera_id " + std::to_string(cam.id) + "): size " + std::to_string(width) + "x" +
                    std::to_string(height) + ", expected 1..1048576 pixels each way");
    cam.width = static_cast<int>(width);
    cam.height = static_cast<int>(height);
    const int k = camera_model_num_params(cam.model);
    cam.params.resize(k);
    for (int p = 0; p < k; ++p) {
      cam.params[p] = in.read<double>(rec + ", field params[" + std::to_string(p) + "]");
      if (!std::isfinite(cam.params[p]))
        throw in.fail(rec + " (camera_id " + std::to_string(cam.id) + "), field params[" + std::to_string(p) +
                      "]: not a finite number");
    }
    if (!(cam.fx() > 0.0) || !(cam.fy() > 0.0))
      throw in.fail(rec + " (camera_id " + std::to_string(cam.id) + "): focal length must be positive");
    int at = 0;
    if (const std::string problem = camera_params_problem(cam.model, cam.params, &at); !problem.empty())
      throw in.fail(rec + " (camera_id " + std::to_string(cam.id) + "), field params[" + std::to_string(at) +
                    "]: " + problem);
    if (!cameras.emplace(cam.id, cam).second)
      throw in.fail(rec + ", field camera_id: duplicate camera " + std::to_string(cam.id));
  }
  if (!in.at_end())
    throw in.fail(std::to_string(in.remaining()) + " bytes after the " + std::to_string(n) +
                  " cameras announced (not a cameras.bin?)");
  return cameras;
}

template <typename T>
void put(std::string& out, const T& value)
{
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

} // namespace

std::vector<View> read_colmap_binary(const std::filesystem::path& cameras_bin, const std::filesystem::path& images_bin)
{
  const std::map<int, Camera> cameras = read_cameras_bin(cameras_bin);
  Binary_reader in(images_bin);
  const std::uint64_t n = in.read<std::uint64_t>("num_images");
  // 4 + 56 + 4 + 1 + 8 bytes at least per image.
  if (n > in.remaining() / 73) throw in.fail("num_images = " + std::to_string(n) + " does not fit in the file");
  std::vector<View> views;
  views.reserve(n);
  std::unordered_set<int> ids;
  std::set<std::string> names;
  internal::Image_stems stems;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string rec = record("image", i);
    View view;
    view.image_id = in.read<std::int32_t>(rec + ", field image_id");
    const std::string where = rec + " (image_id " + std::to_string(view.image_id) + ")";
    if (!ids.insert(view.image_id).second) throw in.fail(rec + ", field image_id: duplicate image " + std::to_string(view.image_id));
    static const char* field[7] = {"qw", "qx", "qy", "qz", "tx", "ty", "tz"};
    double v[7];
    for (int k = 0; k < 7; ++k) {
      v[k] = in.read<double>(where + ", field " + field[k]);
      if (!std::isfinite(v[k])) throw in.fail(where + ", field " + field[k] + ": not a finite number");
    }
    const double qnorm = internal::quaternion_norm(v);
    if (!(qnorm > 1e-9)) throw in.fail(where + ", fields qw qx qy qz: the quaternion has zero norm, expected a rotation");
    const std::int32_t camera_id = in.read<std::int32_t>(where + ", field camera_id");
    const auto cam = cameras.find(camera_id);
    if (cam == cameras.end())
      throw in.fail(where + ", field camera_id: unknown camera " + std::to_string(camera_id) + " (not in " +
                    cameras_bin.filename().string() + ")");
    view.name = in.read_string(where + ", field name");
    if (!names.insert(view.name).second) throw in.fail(where + ", field name: duplicate image name '" + view.name + "'");
    if (const std::string problem = internal::image_name_problem(view.name); !problem.empty())
      throw in.fail(where + ", field name: " + problem);
    view.stem = internal::image_stem(view.name);
    if (view.stem.empty()) throw in.fail(where + ", field name: '" + view.name + "' has no stem");
    if (const std::string clash = stems.add(view.stem, view.name, where); !clash.empty())
      throw in.fail(where + ", field name: " + clash);
    const std::uint64_t points = in.read<std::uint64_t>(where + ", field num_points2D");
    if (points > in.remaining() / 24)
      throw in.fail(where + ", field num_points2D: " + std::to_string(points) + " points do not fit in the file");
    in.skip(points * 24, where + ", points2D");
    view.camera = cam->second;
    view.pose = pose_from_colmap(v[0] / qnorm, v[1] / qnorm, v[2] / qnorm, v[3] / qnorm,
                                 Eigen::Vector3d(v[4], v[5], v[6]));
    views.push_back(std::move(view));
  }
  if (!in.at_end())
    throw in.fail(std::to_string(in.remaining()) + " bytes after the " + std::to_string(n) +
                  " images announced (not an images.bin?)");
  return views;
}

void write_colmap_binary(const std::filesystem::path& sparse_dir, const std::vector<View>& views)
{
  internal::make_sparse_dir(sparse_dir);
  const std::map<int, const Camera*> cameras = internal::distinct_cameras(views, "write_colmap_binary");
  std::string cam_out;
  put(cam_out, std::uint64_t(cameras.size()));
  for (const auto& [id, cam] : cameras) {
    if (static_cast<int>(cam->params.size()) != camera_model_num_params(cam->model))
      throw std::invalid_argument("write_colmap_binary: camera " + std::to_string(id) + " has a wrong parameter count");
    put(cam_out, std::int32_t(id));
    put(cam_out, std::int32_t(camera_model_id(cam->model)));
    put(cam_out, std::uint64_t(cam->width));
    put(cam_out, std::uint64_t(cam->height));
    for (double p : cam->params) put(cam_out, p);
  }
  std::string img_out;
  put(img_out, std::uint64_t(views.size()));
  for (const View& v : views) {
    Eigen::Quaterniond q(v.pose.R);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs(); // the same rotation; COLMAP's convention qw >= 0
    put(img_out, std::int32_t(v.image_id));
    for (double x : {q.w(), q.x(), q.y(), q.z(), v.pose.t.x(), v.pose.t.y(), v.pose.t.z()}) put(img_out, x);
    put(img_out, std::int32_t(v.camera.id));
    img_out.append(v.name);
    img_out.push_back('\0');
    put(img_out, std::uint64_t(0));
  }
  write_file_atomically(sparse_dir / "cameras.bin", cam_out);
  write_file_atomically(sparse_dir / "images.bin", img_out);
}

std::vector<View> read_colmap_model(const std::filesystem::path& sparse_dir)
{
  std::error_code ec;
  const auto exists = [&](const char* name) { return std::filesystem::is_regular_file(sparse_dir / name, ec); };
  if (exists("cameras.txt") && exists("images.txt"))
    return read_colmap_text(sparse_dir / "cameras.txt", sparse_dir / "images.txt");
  if (exists("cameras.bin") && exists("images.bin"))
    return read_colmap_binary(sparse_dir / "cameras.bin", sparse_dir / "images.bin");
  throw Input_error(sparse_dir, "no COLMAP model: expected cameras.txt and images.txt, or cameras.bin and images.bin");
}

} // namespace sml
