// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/atomic_file.h>
#include <sml/error.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;

namespace sml {
namespace internal {
namespace {

// Names inside an output folder DIR (see Staged_output_folder):
//   DIR/.sml-current                -> .sml-sets/<set>   the current set (linked layout)
//   DIR/.sml-sets/<run>/            a run's set (staged, then current)
//   DIR/.sml-sets/<run>~bridge/     the bridge set of a run's first switch over plain files
//   DIR/.sml-sets/<run>.lock        held with flock() while the run lives
//   DIR/.sml-sets/.lock             held with flock() around a commit
//   DIR/.sml-tmp-<run>-<name>       a link being made by a commit
//   DIR/.sml-staging-<run>/, .lock  the plain layout's staging folder and its lock
//   DIR/.sml-staging-<pid>-<n>/     an older sml's staging folder (no lock)
const char* const current_name = ".sml-current";
const char* const sets_name = ".sml-sets";
const char* const tmp_prefix = ".sml-tmp-";
const char* const staging_prefix = ".sml-staging-";
const char* const bridge_suffix = "~bridge";

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }
bool ends_with(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string errno_text(int e) { return std::strerror(e); }

/// A name unique to this object: p<pid>n<counter>t<nanoseconds, hex> (no '-' or '~').
std::string new_run_id()
{
  static std::atomic<unsigned> counter{0};
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::system_clock::now().time_since_epoch()).count();
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%llx", static_cast<unsigned long long>(ns));
  return "p" + std::to_string(::getpid()) + "n" + std::to_string(counter++) + "t" + buffer;
}

/// The run a set folder's name belongs to ("<run>" or "<run>~bridge").
std::string run_of_set(const std::string& set)
{
  const std::size_t tilde = set.find('~');
  return tilde == std::string::npos ? set : set.substr(0, tilde);
}

std::string read_link(const fs::path& p)
{
  std::error_code ec;
  const fs::path target = fs::read_symlink(p, ec);
  return ec ? std::string() : target.string();
}

/// The folder name (in .sml-sets) of the current set, or "" when there is none.
std::string current_set(const fs::path& folder)
{
  const std::string target = read_link(folder / current_name);
  const std::string prefix = std::string(sets_name) + "/";
  if (!starts_with(target, prefix)) return std::string();
  return target.substr(prefix.size());
}

std::string link_text(const std::string& name) { return std::string(current_name) + "/" + name; }

/// DIR/name is sml's stable link `name -> .sml-current/name`.
bool is_our_link(const fs::path& folder, const std::string& name)
{
  return read_link(folder / name) == link_text(name);
}

void remove_quietly(const fs::path& p) noexcept
{
  // A writer thread may still add to a staging folder while it is removed.
  for (int attempt = 0; attempt < 4; ++attempt) {
    std::error_code ec;
    fs::remove_all(p, ec);
    if (!ec) {
      std::error_code ec2;
      if (!fs::exists(fs::symlink_status(p, ec2))) return;
    }
  }
}

/// Opens `lock` (creating it only if `create`) and locks it. Returns the file
/// descriptor, or -1 (errno set; EWOULDBLOCK when another process holds it).
/// A created lock that a cleaner removed before we held it is refused (ESTALE).
int open_lock(const fs::path& lock, bool create, bool wait)
{
  const int flags = O_RDWR | O_CLOEXEC | (create ? (O_CREAT | O_EXCL) : 0);
  const int fd = ::open(lock.c_str(), flags, 0644);
  if (fd < 0) return -1;
  int rc;
  do rc = ::flock(fd, wait ? LOCK_EX : (LOCK_EX | LOCK_NB));
  while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_nlink == 0) {
    ::close(fd);
    errno = ESTALE;
    return -1;
  }
  return fd;
}

/// Is the process of an older sml's `.sml-staging-<pid>-<n>` alive?
bool legacy_owner_alive(const std::string& rest)
{
  const std::size_t dash = rest.find('-');
  if (dash == std::string::npos || dash == 0) return false;
  for (std::size_t i = 0; i < dash; ++i)
    if (rest[i] < '0' || rest[i] > '9') return true;  // not ours to judge
  const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
  if (pid <= 0) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

/// `src` (file, folder or link) is copied to `dst` by hard links, folders made anew.
void link_tree(const fs::path& src, const fs::path& dst)
{
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(src, ec);
  if (ec) throw Output_error(src.string() + ": cannot be read: " + ec.message());
  if (fs::is_symlink(st)) {
    fs::copy_symlink(src, dst, ec);
  } else if (fs::is_directory(st)) {
    fs::create_directory(dst, ec);
    if (ec) throw Output_error(dst.string() + ": cannot be created: " + ec.message());
    for (const auto& e : fs::directory_iterator(src)) link_tree(e.path(), dst / e.path().filename());
    return;
  } else if (::link(src.c_str(), dst.c_str()) != 0) {
    fs::copy_file(src, dst, ec);  // a file system without hard links
  }
  if (ec) throw Output_error(dst.string() + ": cannot be made from " + src.string() + ": " + ec.message());
}

/// Makes `target` a link with `text`, atomically: a new link renamed over it.
void replace_by_link(const fs::path& folder, const std::string& run, const std::string& name, const std::string& text)
{
  const fs::path tmp = folder / (tmp_prefix + run + "-" + name);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_symlink(text, tmp, ec);
  if (ec) throw Output_error((folder / name).string() + ": cannot make its link: " + ec.message());
  const fs::path target = folder / name;
  if (fs::is_directory(fs::symlink_status(target, ec))) {
    // A folder cannot be replaced by rename(2): exchanged, then removed.
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
      remove_quietly(tmp);
      return;
    }
    const fs::path old = folder / (tmp_prefix + run + "-old-" + name);
    fs::rename(target, old, ec);
    if (ec) throw Output_error(target.string() + ": could not be moved away: " + ec.message());
    fs::rename(tmp, target, ec);
    if (ec) throw Output_error(target.string() + ": could not be replaced by its link: " + ec.message());
    remove_quietly(old);
    return;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(tmp, ec);
    throw Output_error(target.string() + ": could not be replaced by its link: " + reason);
  }
}

/// Removes the set folder `set` of .sml-sets (not the current one), if its run is not alive.
void remove_old_set(const fs::path& folder, const std::string& set) noexcept
{
  const fs::path sets = folder / sets_name;
  const std::string run = run_of_set(set);
  const fs::path lock = sets / (run + ".lock");
  std::error_code ec;
  const bool has_lock = fs::exists(fs::symlink_status(lock, ec));
  int fd = -1;
  if (has_lock) {
    fd = open_lock(lock, false, false);
    if (fd < 0) return;  // its run is alive (or a cleaner is at it)
  }
  if (current_set(folder) != set) remove_quietly(sets / set);
  const bool left = fs::exists(fs::symlink_status(sets / run, ec)) ||
                    fs::exists(fs::symlink_status(sets / (run + bridge_suffix), ec));
  if (fd >= 0) {
    if (!left) ::unlink(lock.c_str());
    ::close(fd);
  }
}

/// `.sml-current` -> .sml-sets/<set>, by one rename(2) of a new link over it.
void switch_current(const fs::path& folder, const std::string& run, const std::string& set)
{
  const fs::path tmp = folder / (tmp_prefix + run + "-current");
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_symlink(fs::path(sets_name) / set, tmp, ec);
  if (!ec) fs::rename(tmp, folder / current_name, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(tmp, ec);
    throw Output_error((folder / current_name).string() + ": could not be switched to the new set: " + reason);
  }
}

struct Staged_record
{
  fs::path folder;
  Output_layout layout = Output_layout::linked;
  std::string run;
  fs::path staging;
  fs::path lock;
  int fd = -1;
};

/// Removes a run's staging folder (never a current set), its temporaries and its lock.
void discard_record(const Staged_record& r) noexcept
{
  std::error_code ec;
  if (r.layout == Output_layout::linked) {
    const std::string cur = current_set(r.folder);
    bool left = false;
    for (const std::string& set : {r.run, r.run + bridge_suffix}) {
      if (set == cur) left = true;
      else remove_quietly(r.folder / sets_name / set);
    }
    for (fs::directory_iterator it(r.folder, ec), end; !ec && it != end; it.increment(ec))
      if (starts_with(it->path().filename().string(), tmp_prefix + r.run + "-")) remove_quietly(it->path());
    if (!left) ::unlink(r.lock.c_str());
    if (r.fd >= 0) ::close(r.fd);
    ::rmdir((r.folder / sets_name).c_str());  // only when empty: a folder that never got a set stays as it was
  } else {
    remove_quietly(r.staging);
    ::unlink(r.lock.c_str());
    if (r.fd >= 0) ::close(r.fd);
  }
}

struct Registry
{
  std::mutex mutex;
  std::map<const void*, Staged_record> staged;
  std::set<std::string> temporaries;
};

Registry& registry()
{
  static Registry* r = new Registry;  // never destroyed: a signal thread may use it while the process exits
  return *r;
}

} // namespace

fs::path temporary_sibling(const fs::path& path)
{
  static std::atomic<unsigned> counter{0};
  fs::path tmp = path;
  // Keep the extension last: OpenCV chooses the format from it.
  tmp.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                       std::to_string(counter++) + path.extension().string());
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);  // waits forever once the process is abandoned
  r.temporaries.insert(tmp.string());
  return tmp;
}

void forget_temporary(const fs::path& tmp) noexcept
{
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.temporaries.erase(tmp.string());
}

} // namespace internal

Atomic_output_file::Atomic_output_file(const std::filesystem::path& path, bool binary)
  : m_path(path), m_tmp(internal::temporary_sibling(path))
{
  m_stream.open(m_tmp, binary ? (std::ios::out | std::ios::binary | std::ios::trunc) : (std::ios::out | std::ios::trunc));
  if (!m_stream) {
    const int e = errno;
    internal::forget_temporary(m_tmp);
    throw Output_error(path.string() + ": cannot be created (" + std::strerror(e) + ")");
  }
}

Atomic_output_file::~Atomic_output_file()
{
  if (!m_committed) {
    m_stream.close();
    std::error_code ec;
    std::filesystem::remove(m_tmp, ec);
    internal::forget_temporary(m_tmp);
  }
}

void Atomic_output_file::commit()
{
  // The stream keeps no reason for a failure; the write(2) or close(2) that
  // failed left it in errno (a full disk, a file size limit, an I/O error).
  // A write that failed earlier, while the caller streamed, was the last
  // system call to set it.
  int e = m_stream ? 0 : errno;
  if (m_stream) {
    errno = 0;
    m_stream.flush();
    if (!m_stream) e = errno;
  }
  bool good = static_cast<bool>(m_stream);
  m_stream.close();
  if (good && !m_stream) {
    good = false;
    e = errno;
  }
  std::error_code ec;
  if (!good) {
    std::filesystem::remove(m_tmp, ec);
    internal::forget_temporary(m_tmp);
    m_committed = true;
    throw Output_error(m_path.string() + ": write failed" + (e != 0 ? std::string(" (") + std::strerror(e) + ")" : ""));
  }
  std::filesystem::rename(m_tmp, m_path, ec);
  m_committed = true;
  if (ec) {
    const std::string reason = ec.message();  // before remove() overwrites ec
    std::filesystem::remove(m_tmp, ec);
    internal::forget_temporary(m_tmp);
    throw Output_error(m_path.string() + ": could not be renamed into place: " + reason);
  }
  internal::forget_temporary(m_tmp);
}

std::size_t remove_abandoned_outputs(const std::filesystem::path& folder) noexcept
{
  using namespace internal;
  struct Run_entries
  {
    fs::path lock;
    std::vector<fs::path> paths;
  };
  std::map<std::string, Run_entries> runs;
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (starts_with(name, tmp_prefix)) {
      const std::string rest = name.substr(std::strlen(tmp_prefix));
      runs[rest.substr(0, rest.find('-'))].paths.push_back(it->path());
    } else if (starts_with(name, staging_prefix)) {
      const std::string rest = name.substr(std::strlen(staging_prefix));
      if (rest.empty() || rest[0] != 'p') {
        // An older sml's `.sml-staging-<pid>-<n>`: no lock, judged by its pid.
        if (!legacy_owner_alive(rest)) {
          remove_quietly(it->path());
          ++removed;
        }
      } else if (ends_with(rest, ".lock")) {
        runs[rest.substr(0, rest.size() - 5)].lock = it->path();
      } else {
        runs[rest].paths.push_back(it->path());
      }
    }
  }
  const fs::path sets = folder / sets_name;
  for (fs::directory_iterator it(sets, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name == ".lock" || name.empty() || name[0] == '.') continue;
    if (ends_with(name, ".lock")) runs[name.substr(0, name.size() - 5)].lock = it->path();
    else runs[run_of_set(name)].paths.push_back(it->path());
  }
  for (const auto& [run, entries] : runs) {
    int fd = -1;
    if (!entries.lock.empty()) {
      fd = open_lock(entries.lock, false, false);
      if (fd < 0) continue;  // alive, or another cleaner holds it
    }
    // Read after taking the lock: a set becomes current only while its run holds it.
    const std::string cur = current_set(folder);
    bool left = false;
    for (const fs::path& p : entries.paths) {
      if (p.parent_path() == sets && p.filename().string() == cur) {
        left = true;
        continue;
      }
      remove_quietly(p);
      ++removed;
    }
    if (fd >= 0) {
      if (!left) ::unlink(entries.lock.c_str());
      ::close(fd);
    }
  }
  return removed;
}

Staged_output_folder::Staged_output_folder(const std::filesystem::path& folder, Output_layout layout)
  : m_folder(folder), m_layout(layout)
{
  using namespace internal;
  remove_abandoned_outputs(folder);
  const fs::path sets = folder / sets_name;
  auto cannot = [&](const std::string& reason) {
    return Output_error(folder.string() + ": cannot create a staging folder for the outputs (" + reason + ")");
  };
  Registry& reg = registry();
  std::lock_guard<std::mutex> guard(reg.mutex);  // an abandoned process waits here forever
  for (int attempt = 0;; ++attempt) {
    std::error_code ec;
    if (layout == Output_layout::linked) {
      fs::create_directory(sets, ec);
      if (!fs::is_directory(fs::symlink_status(sets, ec)))
        throw cannot(sets.string() + " is not a folder");
    }
    m_run = new_run_id();
    m_lock_path = layout == Output_layout::linked ? sets / (m_run + ".lock")
                                                  : folder / (staging_prefix + m_run + ".lock");
    m_lock_fd = open_lock(m_lock_path, true, true);
    if (m_lock_fd < 0) {
      const int e = errno;
      // EEXIST: a name taken; ESTALE: a cleaner removed it; ENOENT: .sml-sets was just removed.
      if ((e == EEXIST || e == ESTALE || e == ENOENT) && attempt < 100) continue;
      throw cannot(errno_text(e));
    }
    m_staging = layout == Output_layout::linked ? sets / m_run : folder / (staging_prefix + m_run);
    if (::mkdir(m_staging.c_str(), 0777) != 0) {
      const int e = errno;
      ::unlink(m_lock_path.c_str());
      ::close(m_lock_fd);
      throw cannot(errno_text(e));
    }
    break;
  }
  reg.staged[this] = Staged_record{m_folder, m_layout, m_run, m_staging, m_lock_path, m_lock_fd};
}

void Staged_output_folder::discard() noexcept
{
  internal::Registry& reg = internal::registry();
  std::lock_guard<std::mutex> guard(reg.mutex);
  const auto it = reg.staged.find(this);
  if (it == reg.staged.end()) return;
  internal::discard_record(it->second);
  reg.staged.erase(it);
}

Staged_output_folder::~Staged_output_folder()
{
  if (!m_done) discard();
}

std::filesystem::path Staged_output_folder::final_path(const std::filesystem::path& staged) const
{
  return m_folder / staged.lexically_relative(m_staging);
}

void Staged_output_folder::commit()
{
  using namespace internal;
  if (m_done) throw std::logic_error("Staged_output_folder::commit: called twice");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(m_staging)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());

  // Check every target before changing anything.
  std::vector<std::string> to_link, to_replace;
  for (const std::string& name : names) {
    const fs::path target = m_folder / name;
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(target, ec);
    if (!fs::exists(st)) {
      to_link.push_back(name);
      continue;
    }
    if (m_layout == Output_layout::linked && is_our_link(m_folder, name)) continue;
    const bool staged_dir = fs::is_directory(m_staging / name);
    if (staged_dir && !fs::is_directory(st))
      throw Output_error(target.string() + ": is not a folder; expected a folder (or nothing) to replace");
    if (!staged_dir && fs::is_directory(st))
      throw Output_error(target.string() + ": is a folder; expected a file (or nothing) to replace");
    to_replace.push_back(name);
  }
  if (m_layout == Output_layout::linked) {
    // An older sml's output under a name this set lacks: bridged, then its link dangles.
    for (const std::string& name : m_also_replaces) {
      std::error_code ec;
      if (!std::binary_search(names.begin(), names.end(), name) &&
          fs::exists(fs::symlink_status(m_folder / name, ec)) && !is_our_link(m_folder, name))
        to_replace.push_back(name);
    }
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(m_folder / current_name, ec);
    if (fs::exists(st) && !fs::is_symlink(st))
      throw Output_error((m_folder / current_name).string() +
                         ": is not sml's link to the current set; expected a symbolic link (or nothing)");
  }

  Registry& reg = registry();
  std::lock_guard<std::mutex> guard(reg.mutex);  // a signal waits for the commit to end
  // A file system without symbolic links (FAT, some network shares): the plain layout's renames.
  bool plain = m_layout == Output_layout::plain;
  if (!plain) {
    const fs::path probe = m_folder / (tmp_prefix + m_run + "-probe");
    if (::symlink("probe", probe.c_str()) != 0) {
      const int e = errno;
      plain = e == EPERM || e == EOPNOTSUPP || e == ENOTSUP || e == ENOSYS;
      if (!plain) throw Output_error(m_folder.string() + ": cannot make a link in it (" + errno_text(e) + ")");
    }
    ::unlink(probe.c_str());
  }
  if (plain) {
    for (const std::string& name : names) {
      const fs::path target = m_folder / name;
      std::error_code ec;
      if (fs::is_directory(m_staging / name)) fs::remove_all(target, ec);
      fs::rename(m_staging / name, target, ec);
      if (ec) throw Output_error(target.string() + ": could not be moved into place: " + ec.message());
    }
  } else {
    // Commits into one folder, one at a time.
    const fs::path commit_lock = m_folder / sets_name / ".lock";
    const int commit_fd = ::open(commit_lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (commit_fd < 0)
      throw Output_error(commit_lock.string() + ": cannot be created (" + errno_text(errno) + ")");
    struct Closer
    {
      int fd;
      ~Closer() { ::close(fd); }
    } closer{commit_fd};
    while (::flock(commit_fd, LOCK_EX) != 0)
      if (errno != EINTR) throw Output_error(commit_lock.string() + ": cannot be locked (" + errno_text(errno) + ")");

    std::string old = current_set(m_folder);
    if (!to_replace.empty()) {
      // Plain files and folders in the way (an older sml's outputs): a bridge set
      // that reads as they do is made current, then each is replaced by its link.
      const std::string bridge = m_run + bridge_suffix;
      const fs::path b = m_folder / sets_name / bridge;
      remove_quietly(b);
      if (old.empty()) {
        std::error_code ec;
        fs::create_directory(b, ec);
        if (ec) throw Output_error(b.string() + ": cannot be created: " + ec.message());
      } else {
        link_tree(m_folder / sets_name / old, b);
      }
      for (const std::string& name : to_replace) {
        const fs::path src = m_folder / name, dst = b / name;
        remove_quietly(dst);
        const std::string text = read_link(src);
        std::error_code ec;
        if (!text.empty() && fs::path(text).is_relative())
          fs::create_symlink(fs::path("..") / ".." / text, dst, ec);  // a user's link, seen from the bridge
        else
          link_tree(src, dst);
        if (ec) throw Output_error(dst.string() + ": cannot be made: " + ec.message());
      }
      switch_current(m_folder, m_run, bridge);
      if (!old.empty()) remove_old_set(m_folder, old);
      old = bridge;
      for (const std::string& name : to_replace) replace_by_link(m_folder, m_run, name, link_text(name));
    }
    for (const std::string& name : to_link) {
      std::error_code ec;
      fs::create_symlink(link_text(name), m_folder / name, ec);
      if (ec && !is_our_link(m_folder, name))
        throw Output_error((m_folder / name).string() + ": cannot make its link: " + ec.message());
    }
    switch_current(m_folder, m_run, m_run);  // the one step that changes which run every name reads
    // Links of names the new set lacks dangle now; they go, and so does the old set.
    std::error_code ec;
    for (fs::directory_iterator it(m_folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (!std::binary_search(names.begin(), names.end(), name) && is_our_link(m_folder, name))
        fs::remove(it->path(), ec);
    }
    if (!old.empty()) {
      if (old == m_run + bridge_suffix) {
        remove_quietly(m_folder / sets_name / old);  // ours, under our lock
      } else {
        remove_old_set(m_folder, old);
      }
    }
  }
  // Done: the staging folder (plain) is empty; the set (linked) is current and
  // keeps its lock file, which the commit that replaces it removes.
  const auto it = reg.staged.find(this);
  if (it != reg.staged.end()) {
    if (plain) {
      remove_quietly(m_staging);
      ::unlink(m_lock_path.c_str());
      if (m_layout == Output_layout::linked) ::rmdir((m_folder / sets_name).c_str());
    }
    ::close(m_lock_fd);
    reg.staged.erase(it);
  }
  m_done = true;
}

std::size_t abandon_outputs_in_progress() noexcept
{
  internal::Registry& reg = internal::registry();
  reg.mutex.lock();  // never unlocked: the process is about to end
  for (const std::string& tmp : reg.temporaries) ::unlink(tmp.c_str());
  reg.temporaries.clear();
  const std::size_t n = reg.staged.size();
  // Other threads may still be writing. sml's writers create their folders
  // through create_output_folders(), which now waits on the mutex held above;
  // a folder created by other code (create_directories before a temporary
  // file) would make a staging folder anew once removed. So each is first
  // removed and replaced by a file, which such a creation fails on while the
  // records are discarded; then the file goes too.
  for (const auto& entry : reg.staged) {
    internal::remove_quietly(entry.second.staging);
    const int fd = ::open(entry.second.staging.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd >= 0) ::close(fd);
  }
  for (const auto& entry : reg.staged) internal::discard_record(entry.second);
  reg.staged.clear();
  return n;
}

void create_output_folders(const std::filesystem::path& path)
{
  internal::Registry& reg = internal::registry();
  std::lock_guard<std::mutex> guard(reg.mutex);  // waits forever once the process is abandoned
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw Output_error(path.string() + ": cannot be created: " + ec.message());
}

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes)
{
  Atomic_output_file out(path, true);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

} // namespace sml
