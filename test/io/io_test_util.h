// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_IO_IO_TEST_UTIL_H
#define SML_TEST_IO_IO_TEST_UTIL_H

// Scratch folders and expectations on Input_error messages for the IO tests.

#include <sml/error.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

namespace sml_test {

/// A fresh folder under the build tree, removed at the end of the test.
class Scratch_dir
{
public:
  Scratch_dir()
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    m_path = std::filesystem::path(SML_BINARY_DIR) / "test_io_scratch" /
             (std::string(info->test_suite_name()) + "." + info->name() + "." + std::to_string(::getpid()));
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
  }
  ~Scratch_dir()
  {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  const std::filesystem::path& path() const { return m_path; }
  std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

private:
  std::filesystem::path m_path;
};

inline void write_text(const std::filesystem::path& path, const std::string& text)
{
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_text(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline std::filesystem::path tiny_scene() { return std::filesystem::path(SML_TEST_DATA_DIR) / "tiny_scene"; }

/// Copies the committed tiny scene into `dir` (to be modified by a test).
inline void copy_tiny_scene(const std::filesystem::path& dir)
{
  std::filesystem::copy(tiny_scene(), dir, std::filesystem::copy_options::recursive |
                                             std::filesystem::copy_options::overwrite_existing);
}

/// Runs `f`, expects an Input_error whose message contains every one of `parts`.
inline void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& parts)
{
  try {
    f();
    ADD_FAILURE() << "no Input_error thrown; expected one mentioning '" << parts.front() << "'";
  } catch (const sml::Input_error& e) {
    const std::string what = e.what();
    for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

} // namespace sml_test

#endif // SML_TEST_IO_IO_TEST_UTIL_H
