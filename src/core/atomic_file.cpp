// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/atomic_file.h>
#include <sml/error.h>

#include <atomic>
#include <cstring>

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

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes)
{
  Atomic_output_file out(path, true);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

} // namespace sml
