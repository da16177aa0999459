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

/// Outputs that appear together or not at all: a run that fails after writing
/// some of its files (labeled.ply written, labels.txt not) must not leave a
/// mixed set in the output folder, old files beside new ones.
///
/// Usage: `Staged_output_folder out(dir); write(out.path("a.ply")); ...; out.commit();`
/// Everything is written into a hidden staging folder inside `dir`
/// (`.sml-staging-<pid>-<n>`, on the same file system, so moving an entry out of
/// it is a rename). commit() first checks that every staged entry can replace
/// its target (a file may replace a file, a folder a folder; nothing may replace
/// a file by a folder or the reverse), and only then renames the entries into
/// `dir` in name order. Without commit() (an exception, an early return) the
/// destructor removes the staging folder and everything in it; `dir` keeps what
/// it had. Only a failure of rename() itself, between two renames of commit(),
/// could leave a mixed set: on one file system that is a disk fault.
class Staged_output_folder
{
public:
  /// Creates the staging folder inside `folder`, which must exist.
  /// \throws Output_error when it cannot be created.
  explicit Staged_output_folder(const std::filesystem::path& folder);
  ~Staged_output_folder();
  Staged_output_folder(const Staged_output_folder&) = delete;
  Staged_output_folder& operator=(const Staged_output_folder&) = delete;

  /// Where to write the output `name` (a file or folder name, possibly with subfolders).
  std::filesystem::path path(const std::filesystem::path& name) const { return m_staging / name; }
  /// The staging folder itself, for writers that take an output folder.
  const std::filesystem::path& staging() const { return m_staging; }
  /// Where a staged path will be after commit().
  std::filesystem::path final_path(const std::filesystem::path& staged) const;
  /// Moves every staged entry into the folder (see the class).
  /// \throws Output_error naming the first target that cannot be replaced,
  ///         before anything was moved; or when a rename fails.
  void commit();

private:
  std::filesystem::path m_folder;
  std::filesystem::path m_staging;
  bool m_done = false;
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
