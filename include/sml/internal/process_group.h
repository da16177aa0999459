// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_PROCESS_GROUP_H
#define SML_INTERNAL_PROCESS_GROUP_H

/// \file process_group.h
/// Internal: the processes one labeling runs on (doc/scale_out.md, "MPI").
/// Not part of the stable API.
///
/// The pipeline (run_labeling and the stages it calls) never calls MPI: it
/// asks current_process_group() for its rank and size and for the few
/// collective operations it needs. Without `mpirun` the group is the serial
/// one (one process, rank 0), and every stage runs as it always did. The `sml`
/// program installs an MPI group (src/distributed/mpi_process_group.cpp) when
/// it was started by `mpirun`; a library user may install their own
/// implementation (any message-passing layer) with set_current_process_group().
///
/// Every member is called from one thread at a time (the MPI implementation
/// asks for MPI_THREAD_SERIALIZED), in the same order on every process for the
/// collective ones (broadcast, broadcast_bytes, all_gather, sum_over_processes, barrier).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sml::internal {

/// A contiguous buffer of bytes, the unit every operation moves.
using Message = std::vector<std::uint8_t>;

/// Tags of the point-to-point messages, one per job that sends them.
enum class Message_tag : int
{
  view_contribution = 1  ///< one view's per-facet sums, to the process that adds them (data term)
};

/// The processes of one labeling.
class Process_group
{
public:
  virtual ~Process_group() = default;
  /// This process's index, 0 <= rank() < size().
  virtual int rank() const = 0;
  /// The number of processes; 1 for the serial group.
  virtual int size() const = 0;
  /// A name for report.json and the logs: "serial", "MPI".
  virtual std::string engine() const = 0;
  /// Sends `message` to process `to` (blocking until it may be reused; the
  /// messages from one process to another with one tag arrive in the order sent).
  virtual void send(int to, Message_tag tag, const Message& message) = 0;
  /// The next message from process `from` with `tag` (blocking).
  virtual Message receive(int from, Message_tag tag) = 0;
  /// Collective: `message` of process `root` in every process.
  virtual void broadcast(Message& message, int root) = 0;
  /// Collective: every process's `message`, indexed by rank, in every process.
  virtual std::vector<Message> all_gather(const Message& message) = 0;
  /// Collective: the `bytes` bytes at `data` of process `root` into the same
  /// place of every process, which passes the same `bytes`; no copy is made
  /// where the implementation can help it (the MPI group's goes in place).
  /// The default goes through broadcast(), with two copies.
  virtual void broadcast_bytes(void* data, std::size_t bytes, int root)
  {
    Message m;
    if (rank() == root) m.assign(static_cast<const std::uint8_t*>(data), static_cast<const std::uint8_t*>(data) + bytes);
    broadcast(m, root);
    if (m.size() != bytes)
      throw std::logic_error("process group: a broadcast of " + std::to_string(m.size()) + " bytes where " +
                             std::to_string(bytes) + " were expected");
    if (rank() != root && bytes > 0) std::memcpy(data, m.data(), bytes);
  }
  /// Collective: every process passes a vector of the same size and gets
  /// back, in it, the element-wise sums over the processes. Integer sums are
  /// exact, so the result does not depend on how the processes are combined
  /// (unsigned: they wrap modulo 2^64, as in one process).
  virtual void sum_over_processes(std::vector<std::uint64_t>& values) = 0;
  /// Collective: returns when every process has called it.
  virtual void barrier() = 0;
};

/// The group of one process (rank 0, size 1): collectives return their input;
/// a point-to-point message has no other process to go to (std::logic_error).
class Serial_process_group final : public Process_group
{
public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::string engine() const override { return "serial"; }
  void send(int to, Message_tag tag, const Message& message) override;
  Message receive(int from, Message_tag tag) override;
  void broadcast(Message& message, int root) override;
  std::vector<Message> all_gather(const Message& message) override;
  void sum_over_processes(std::vector<std::uint64_t>&) override {}
  void barrier() override {}
};

/// The group the pipeline runs on: the one set by set_current_process_group(),
/// else a Serial_process_group.
Process_group& current_process_group();

/// Installs `group` as the current group (null: back to the serial one).
/// Call it before any labeling starts, from the main thread.
void set_current_process_group(std::shared_ptr<Process_group> group);

/// Says that the exception about to be thrown is thrown by every process
/// alike (it came to all of them through a collective), so that a program
/// reports it once, from process 0 (failure_is_shared()).
void mark_failure_shared();
/// Whether mark_failure_shared() was called in this process.
bool failure_is_shared();

/// The process that handles view `view` of a scene's views when `processes`
/// processes share them: `view mod processes`. A function of the view's index
/// and the process count only, so every process computes the same assignment.
inline int view_owner(std::size_t view, int processes)
{
  return processes <= 1 ? 0 : int(view % std::size_t(processes));
}

/// The first of the faces whose data term process `process` adds when
/// `processes` processes share `faces` faces: process p adds the faces
/// [faces_begin(p), faces_begin(p + 1)), contiguous ranges of the face index
/// that differ in size by one at most (faces_begin(processes) == faces).
inline std::size_t faces_begin(int process, std::size_t faces, int processes)
{
  return processes <= 1 ? (process <= 0 ? 0 : faces)
                        : std::size_t((std::uint64_t(faces) * std::uint64_t(process)) / std::uint64_t(processes));
}

/// The process whose range (faces_begin) holds face `face`.
inline int face_owner(std::size_t face, std::size_t faces, int processes)
{
  if (processes <= 1) return 0;
  int p = int((std::uint64_t(face) * std::uint64_t(processes)) / std::uint64_t(faces));
  while (p + 1 < processes && face >= faces_begin(p + 1, faces, processes)) ++p;
  while (p > 0 && face < faces_begin(p, faces, processes)) --p;
  return p;
}

/// Deterministic assignment of `sizes.size()` jobs of the given sizes to
/// `processes` processes: the largest first (ties: the lower index), each to
/// the process with the least work so far (ties: the lower rank). Returns the
/// process of every job.
std::vector<int> balance_jobs(const std::vector<std::size_t>& sizes, int processes);

/// Appends trivially copyable values and vectors of them to a Message.
class Message_writer
{
public:
  template <class T>
  Message_writer& value(const T& v)
  {
    static_assert(std::is_trivially_copyable<T>::value, "a plain value");
    const std::size_t n = m_bytes.size();
    m_bytes.resize(n + sizeof(T));
    std::memcpy(m_bytes.data() + n, &v, sizeof(T));
    return *this;
  }
  template <class T>
  Message_writer& values(const T* data, std::size_t count)
  {
    static_assert(std::is_trivially_copyable<T>::value, "plain values");
    value(std::uint64_t(count));
    const std::size_t n = m_bytes.size();
    m_bytes.resize(n + count * sizeof(T));
    if (count > 0) std::memcpy(m_bytes.data() + n, data, count * sizeof(T));
    return *this;
  }
  template <class T>
  Message_writer& vector(const std::vector<T>& v)
  {
    return values(v.data(), v.size());
  }
  Message_writer& string(const std::string& s) { return values(s.data(), s.size()); }
  Message take() { return std::move(m_bytes); }

private:
  Message m_bytes;
};

/// Reads what a Message_writer wrote, in the same order.
/// \throws std::runtime_error when the message is shorter than what is read
class Message_reader
{
public:
  explicit Message_reader(const Message& bytes) : m_bytes(bytes) {}
  template <class T>
  T value()
  {
    static_assert(std::is_trivially_copyable<T>::value, "a plain value");
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  template <class T>
  std::vector<T> vector()
  {
    const std::uint64_t n = value<std::uint64_t>();
    if (n > (m_bytes.size() - m_at) / sizeof(T)) short_message();
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), take(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  /// Reads what values(data, count) wrote into `data`, which has room for
  /// `count`: a message of another count is malformed (std::runtime_error).
  template <class T>
  Message_reader& values(T* data, std::size_t count)
  {
    static_assert(std::is_trivially_copyable<T>::value, "plain values");
    if (value<std::uint64_t>() != count)
      throw std::runtime_error("process group: a message holds another number of values than expected");
    if (count > 0) std::memcpy(data, take(count * sizeof(T)), count * sizeof(T));
    return *this;
  }
  std::string string()
  {
    const std::vector<char> c = vector<char>();
    return std::string(c.begin(), c.end());
  }
  bool at_end() const { return m_at == m_bytes.size(); }

private:
  const std::uint8_t* take(std::size_t n)
  {
    if (n > m_bytes.size() - m_at) short_message();
    const std::uint8_t* p = m_bytes.data() + m_at;
    m_at += n;
    return p;
  }
  [[noreturn]] static void short_message()
  {
    throw std::runtime_error("process group: a message is shorter than its contents say");
  }
  const Message& m_bytes;
  std::size_t m_at = 0;
};

} // namespace sml::internal

#endif // SML_INTERNAL_PROCESS_GROUP_H
