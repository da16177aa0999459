// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_SYNTH_TEST_UTIL_H
#define SML_TEST_SYNTH_TEST_UTIL_H

// Scratch folders and folder snapshots for the synthesizer's tests.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

namespace sml_test {

/// An empty folder `name` under the build's test_synth_tmp.
inline std::filesystem::path synth_scratch(const std::string& name)
{
  const std::filesystem::path p = std::filesystem::path(SML_BINARY_DIR) / "test_synth_tmp" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// The bytes of a file.
inline std::string file_bytes(const std::filesystem::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Every regular file under `root`: relative path -> content.
inline std::map<std::string, std::string> folder_contents(const std::filesystem::path& root)
{
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), root).string()] = file_bytes(e.path());
  return out;
}

} // namespace sml_test

#endif // SML_TEST_SYNTH_TEST_UTIL_H
