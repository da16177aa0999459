// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_ATOMIC_FILE_H
#define SML_ATOMIC_FILE_H

/// \file atomic_file.h
/// Outputs are written to a temporary file beside the target and renamed when
/// complete, so a failed or interrupted run never leaves a half-written file.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

/// How a Staged_output_folder puts its set into the folder.
enum class Output_layout
{
  /// Each run's complete set is a versioned folder `DIR/.sml-sets/<run>/`;
  /// `DIR/.sml-current` is a symbolic link to the current one, switched by one
  /// rename(2); each output name is a stable link `DIR/NAME -> .sml-current/NAME`.
  /// At every instant every name resolves into exactly one run's complete set
  /// (a name the current set lacks dangles: it is absent). For `label`,
  /// `evaluate` and `segment`. On a file system without symbolic links (FAT,
  /// some network shares) commit() falls back to the plain layout's renames.
  linked,
  /// The staged entries are renamed into `DIR` one by one (plain files and
  /// folders, no links). A SIGKILL or power loss between two of these renames
  /// can leave a mix; SIGINT and SIGTERM wait for the renames (see
  /// abandon_outputs_in_progress()). For `synth`, whose folder is a scene that
  /// other commands write into and users copy and archive.
  plain
};

/// Outputs that appear together or not at all: a run that fails or is
/// interrupted after writing some of its files (labeled.ply written, labels.txt
/// not) must not leave a mixed set in the output folder, old files beside new ones.
///
/// Usage: `Staged_output_folder out(dir); write(out.path("a.ply")); ...; out.commit();`
///
/// Everything is written into a staging folder inside `dir` (on the same file
/// system): `.sml-sets/<run>/` (linked layout) or `.sml-staging-<run>/` (plain),
/// where `<run>` is unique to this object. Beside it, `<run>.lock` is held
/// locked with flock(2) for the object's life, so a later run can tell a live
/// run's staging folder from a dead one's (the kernel frees the lock of a
/// killed process): the constructor removes the staging folders (and the
/// unfinished sets) of runs that are no longer alive, and of older versions of
/// sml (`.sml-staging-<pid>-<n>` whose process is gone).
///
/// commit() first checks that every staged entry can replace what `dir` holds
/// under its name (a file may replace a file or a link that is not sml's, a
/// folder a folder; never a file by a folder or the reverse), and only then
/// changes anything.
///
/// Linked layout, commit(): (1) if `dir` holds some of the names as plain files or
/// folders (outputs of an older sml, or a set written in the plain layout), a
/// bridge set is made first: a copy of the current set plus those entries, by
/// hard links (a copy where the file system refuses them), made current; then
/// each such entry is replaced by its link in one rename (for a folder, one
/// renameat2(RENAME_EXCHANGE); where the file system lacks it, two renames, and
/// the folder's name is absent between them): at every instant the name reads
/// the old bytes. (2) A link is made for each name `dir` lacks (it dangles or reads
/// the current set). (3) `.sml-current` is switched to the new set: one rename
/// of a new link over it. (4) Links whose name the new set lacks, and the old
/// set, are removed. Commits into one folder are serialised by a flock on
/// `.sml-sets/.lock`.
///
/// Without commit() (an exception, an early return) the destructor removes the
/// staging folder and everything in it; `dir` keeps what it had.
class Staged_output_folder
{
public:
  /// Creates the staging folder inside `folder`, which must exist.
  /// \throws Output_error when it cannot be created.
  explicit Staged_output_folder(const std::filesystem::path& folder, Output_layout layout = Output_layout::linked);
  ~Staged_output_folder();
  Staged_output_folder(const Staged_output_folder&) = delete;
  Staged_output_folder& operator=(const Staged_output_folder&) = delete;

  /// Where to write the output `name` (a file or folder name, possibly with subfolders).
  std::filesystem::path path(const std::filesystem::path& name) const { return m_staging / name; }
  /// The staging folder itself, for writers that take an output folder.
  const std::filesystem::path& staging() const { return m_staging; }
  /// Where a staged path will be read after commit() (`dir/NAME...`).
  std::filesystem::path final_path(const std::filesystem::path& staged) const;
  /// Output names that the command writes in some runs and not in others
  /// (`label`'s `overlays`). When this run's set lacks one and the folder holds it
  /// as a plain file or folder (an older sml's output), it goes at the switch too,
  /// as a link of a name the new set lacks does; otherwise an older run's
  /// `overlays/` would stay beside the new set. Linked layout only.
  void also_replaces(std::vector<std::string> names) { m_also_replaces = std::move(names); }
  /// Puts the staged set in place (see the class).
  /// \throws Output_error naming the first target that cannot be replaced,
  ///         before anything was changed; or when a rename fails.
  void commit();

private:
  void discard() noexcept;

  std::filesystem::path m_folder;
  Output_layout m_layout;
  std::string m_run;
  std::filesystem::path m_staging;
  std::filesystem::path m_lock_path;
  int m_lock_fd = -1;
  bool m_done = false;
  std::vector<std::string> m_also_replaces;
};

/// Removes, inside `folder`, the staging folders, unfinished sets and
/// temporary links of sml runs that are no longer alive (their flock is free),
/// and `.sml-staging-<pid>-<n>` folders of older versions whose process is
/// gone. The current set is never removed. Returns how many entries were removed.
/// Called by Staged_output_folder's constructor; never throws.
std::size_t remove_abandoned_outputs(const std::filesystem::path& folder) noexcept;

/// For a handler of SIGINT or SIGTERM, just before the process exits: waits for
/// a commit in progress (of any thread) to end, then removes every staging folder
/// and unfinished set of this process and every temporary file that an
/// Atomic_output_file or write_through_temporary() has not renamed yet.
/// From then on no commit can start and no temporary file can be created (the
/// threads that try wait forever), so the caller must end the process
/// (std::_Exit). Returns how many staging folders were removed.
std::size_t abandon_outputs_in_progress() noexcept;

/// Creates the folder `path` and its missing parents (std::filesystem::create_directories)
/// for outputs inside a staging folder. Once abandon_outputs_in_progress() has run it
/// waits forever instead, as the creation of a temporary file does: a writer thread
/// that is still running must not make anew the staging folder that the signal
/// handler has just removed (it would stay behind as an unfinished set).
/// \throws Output_error naming `path` when it cannot be created.
void create_output_folders(const std::filesystem::path& path);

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
/// A hidden temporary name beside `path`, registered for abandon_outputs_in_progress().
std::filesystem::path temporary_sibling(const std::filesystem::path& path);
/// The temporary is renamed or removed: no longer to be removed on a signal.
void forget_temporary(const std::filesystem::path& tmp) noexcept;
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
    internal::forget_temporary(tmp);
    throw;
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    internal::forget_temporary(tmp);
    throw Output_error(path.string() + ": could not be written");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string reason = ec.message();  // before remove() overwrites ec
    std::filesystem::remove(tmp, ec);
    internal::forget_temporary(tmp);
    throw Output_error(path.string() + ": could not be renamed into place: " + reason);
  }
  internal::forget_temporary(tmp);
}

} // namespace sml

#endif // SML_ATOMIC_FILE_H
