// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_ROBUSTNESS_ROBUSTNESS_UTIL_H
#define SML_TEST_ROBUSTNESS_ROBUSTNESS_UTIL_H

// Runs the real `sml` program on synthesized scenes: the robustness tests check
// what a user sees (exit code, stderr, files left behind), not a library call.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace sml_test {

namespace fs = std::filesystem;

inline fs::path sml_program() { return fs::path(SML_BINARY_DIR) / "demo" / "sml"; }

/// A fresh folder under the build tree, removed at the end.
inline fs::path scratch_root()
{
  static const fs::path root = fs::path(SML_BINARY_DIR) / "test_robustness_scratch" / std::to_string(::getpid());
  return root;
}

inline std::string read_file(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_file(const fs::path& path, const std::string& bytes)
{
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

struct Run_result
{
  int exit_code = -1;
  std::string err;
};

/// Runs `sml <arguments>` (already shell-quoted), capturing stderr.
inline Run_result run_sml(const std::string& arguments, const fs::path& stderr_file)
{
  const std::string command = "'" + sml_program().string() + "' " + arguments + " >/dev/null 2>'" +
                              stderr_file.string() + "'";
  const int status = std::system(command.c_str());
  Run_result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = read_file(stderr_file);
  return r;
}

inline std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

/// A scene of the synthesizer: 5k faces, 2 views of 160x120 (street preset).
/// Made once per test program and copied for every case.
inline const fs::path& base_scene()
{
  static const fs::path scene = [] {
    const fs::path dir = scratch_root() / "base_scene";
    fs::remove_all(dir);
    fs::create_directories(scratch_root());
    const Run_result r = run_sml("--quiet synth --preset street --faces 5000 --views 2 --width 160 --height 120 "
                                 "--dtype uint8 --out " + quote(dir),
                                 scratch_root() / "synth.err");
    if (r.exit_code != 0) throw std::runtime_error("sml synth failed: " + r.err);
    return dir;
  }();
  return scene;
}

/// Copies the base scene into `dir`.
inline void copy_base_scene(const fs::path& dir)
{
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  fs::copy(base_scene(), dir, fs::copy_options::recursive);
}

/// Every regular file under `dir` (recursively), for "nothing was left" checks.
inline std::vector<std::string> files_under(const fs::path& dir)
{
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (!e.is_directory()) names.push_back(fs::relative(e.path(), dir).string());
  return names;
}

/// The binary PLY that the synthesizer writes: `element vertex` with double
/// x y z, `element face` with `list uchar int vertex_indices`; byte offsets of
/// the body so that tests can corrupt a coordinate or an index in place.
struct Ply_layout
{
  std::size_t body = 0, vertices = 0, faces = 0;
  std::size_t vertex_offset(std::size_t v, int coordinate) const { return body + 24 * v + 8 * coordinate; }
  std::size_t face_offset(std::size_t f) const { return body + 24 * vertices + 13 * f; }
};

inline Ply_layout ply_layout(const std::string& bytes)
{
  Ply_layout l;
  const std::size_t end = bytes.find("end_header\n");
  if (end == std::string::npos) throw std::runtime_error("not a PLY written by sml");
  l.body = end + std::strlen("end_header\n");
  const std::size_t v = bytes.find("element vertex ");
  const std::size_t f = bytes.find("element face ");
  l.vertices = std::stoul(bytes.substr(v + 15));
  l.faces = std::stoul(bytes.substr(f + 13));
  return l;
}

inline void poke_double(std::string& bytes, std::size_t offset, double value)
{
  std::memcpy(&bytes[offset], &value, sizeof value);
}

inline void poke_int(std::string& bytes, std::size_t offset, std::int32_t value)
{
  std::memcpy(&bytes[offset], &value, sizeof value);
}

inline std::int32_t peek_int(const std::string& bytes, std::size_t offset)
{
  std::int32_t v;
  std::memcpy(&v, &bytes[offset], sizeof v);
  return v;
}

/// A NumPy .npy v1.0 file with any descr, shape and raw body.
inline std::string make_npy(const std::string& descr, const std::string& shape, const std::string& body)
{
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  std::string header = std::string("\x93NUMPY\x01\x00", 8);
  const std::size_t unpadded = header.size() + 2 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  const std::uint16_t len = static_cast<std::uint16_t>(dict.size());
  header.push_back(static_cast<char>(len & 0xff));
  header.push_back(static_cast<char>(len >> 8));
  return header + dict + body;
}

/// float32 likelihoods H x W x C, all 1/C.
inline std::vector<float> uniform_scores(int height, int width, int classes)
{
  return std::vector<float>(static_cast<std::size_t>(height) * width * classes, 1.0f / classes);
}

inline std::string float_bytes(const std::vector<float>& v)
{
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

/// Replaces the first occurrence of `from` by `to` in the file; fails the test if absent.
inline void replace_in_file(const fs::path& path, const std::string& from, const std::string& to)
{
  std::string text = read_file(path);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  write_file(path, text);
}

} // namespace sml_test

#endif // SML_TEST_ROBUSTNESS_ROBUSTNESS_UTIL_H
