// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/atomic_file.h>
#include <sml/error.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace sml {
namespace internal {

std::filesystem::path temporary_sibling(const std::filesystem::path& path)
{
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  // Keep the extension last: OpenCV chooses the format from it.
  tmp.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                       std::to_string(counter++) + path.extension().string());
  return tmp;
}

} // namespace internal

Atomic_output_file::Atomic_output_file(const std::filesystem::path& path, bool binary)
  : m_path(path), m_tmp(internal::temporary_sibling(path))
{
  m_stream.open(m_tmp, binary ? (std::ios::out | std::ios::binary | std::ios::trunc) : (std::ios::out | std::ios::trunc));
  if (!m_stream)
    throw Output_error(path.string() + ": cannot be created (" + std::strerror(errno) + ")");
}

Atomic_output_file::~Atomic_output_file()
{
  if (!m_committed) {
    m_stream.close();
    std::error_code ec;
    std::filesystem::remove(m_tmp, ec);
  }
}

void Atomic_output_file::commit()
{
  m_stream.flush();
  const bool good = static_cast<bool>(m_stream);
  m_stream.close();
  std::error_code ec;
  if (!good) {
    std::filesystem::remove(m_tmp, ec);
    m_committed = true;
    throw Output_error(m_path.string() + ": write failed");
  }
  std::filesystem::rename(m_tmp, m_path, ec);
  m_committed = true;
  if (ec) {
    const std::string reason = ec.message();  // before remove() overwrites ec
    std::filesystem::remove(m_tmp, ec);
    throw Output_error(m_path.string() + ": could not be renamed into place: " + reason);
  }
}

Staged_output_folder::Staged_output_folder(const std::filesystem::path& folder) : m_folder(folder)
{
  static std::atomic<unsigned> counter{0};
  m_staging = folder / (".sml-staging-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  std::filesystem::remove_all(m_staging, ec); // a leftover of a killed run with the same pid
  if (!std::filesystem::create_directory(m_staging, ec) || ec)
    throw Output_error(folder.string() + ": cannot create a staging folder for the outputs" +
                       (ec ? " (" + ec.message() + ")" : ""));
}

Staged_output_folder::~Staged_output_folder()
{
  std::error_code ec;
  std::filesystem::remove_all(m_staging, ec);
}

std::filesystem::path Staged_output_folder::final_path(const std::filesystem::path& staged) const
{
  return m_folder / staged.lexically_relative(m_staging);
}

void Staged_output_folder::commit()
{
  if (m_done) throw std::logic_error("Staged_output_folder::commit: called twice");
  std::vector<std::filesystem::path> entries;
  for (const auto& e : std::filesystem::directory_iterator(m_staging)) entries.push_back(e.path().filename());
  std::sort(entries.begin(), entries.end());
  // Check every target before moving anything.
  for (const std::filesystem::path& name : entries) {
    const std::filesystem::path target = m_folder / name;
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::symlink_status(target, ec);
    if (!std::filesystem::exists(st)) continue;
    const bool staged_dir = std::filesystem::is_directory(m_staging / name);
    if (staged_dir && !std::filesystem::is_directory(st))
      throw Output_error(target.string() + ": is not a folder; expected a folder (or nothing) to replace");
    if (!staged_dir && std::filesystem::is_directory(st))
      throw Output_error(target.string() + ": is a folder; expected a file (or nothing) to replace");
  }
  for (const std::filesystem::path& name : entries) {
    const std::filesystem::path target = m_folder / name;
    std::error_code ec;
    if (std::filesystem::is_directory(m_staging / name)) std::filesystem::remove_all(target, ec);
    std::filesystem::rename(m_staging / name, target, ec);
    if (ec) throw Output_error(target.string() + ": could not be moved into place: " + ec.message());
  }
  m_done = true;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes)
{
  Atomic_output_file out(path, true);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

} // namespace sml
