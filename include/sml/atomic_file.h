// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_ATOMIC_FILE_H
#define SML_ATOMIC_FILE_H

/// \file atomic_file.h
/// Outputs are written to a temporary file beside the target and renamed when
/// complete, so a failed or interrupted run never leaves a half-written file.

#include <filesystem>
#include <fstream>
#include <string>

namespace sml {

/// Usage: `Atomic_output_file out(path); out.stream() << ...; out.commit();`
/// If `commit()` is not called (an exception, an early return), the temporary
/// file is removed by the destructor and `path` is untouched.
/// \throws Output_error when the file cannot be created, written or renamed.
class Atomic_output_file
{
public:
  explicit Atomic_output_file(const std::filesystem::path& path, bool binary = false);
  ~Atomic_output_file();
  Atomic_output_file(const Atomic_output_file&) = delete;
  Atomic_output_file& operator=(const Atomic_output_file&) = delete;

  std::ofstream& stream() { return m_stream; }
  const std::filesystem::path& temporary_path() const { return m_tmp; }
  /// Flushes, closes and renames the temporary file onto the target.
  void commit();

private:
  std::filesystem::path m_path;
  std::filesystem::path m_tmp;
  std::ofstream m_stream;
  bool m_committed = false;
};

/// Writes `bytes` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// For writers that produce a file through another library (OpenCV's imwrite):
/// calls `write(tmp)` with a temporary path that has the same extension, then
/// renames it onto `path`.
template <typename Writer>
void write_through_temporary(const std::filesystem::path& path, Writer&& write);

} // namespace sml

#include <sml/error.h>
#include <unistd.h>

namespace sml {
namespace internal {
std::filesystem::path temporary_sibling(const std::filesystem::path& path);
} // namespace internal

template <typename Writer>
void write_through_temporary(const std::filesystem::path& path, Writer&& write)
{
  const std::filesystem::path tmp = internal::temporary_sibling(path);
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw Output_error(path.string() + ": could not be written");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string reason = ec.message();  // before remove() overwrites ec
    std::filesystem::remove(tmp, ec);
    throw Output_error(path.string() + ": could not be renamed into place: " + reason);
  }
}

} // namespace sml

#endif // SML_ATOMIC_FILE_H
