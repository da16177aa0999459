// SPDX-License-Identifier: GPL-3.0-or-later
// The processes of MPI_COMM_WORLD as a process group (process_group.h); built with SML_MPI only.
#ifdef SML_WITH_MPI

#include <sml/internal/process_group.h>

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

namespace sml::internal {

namespace {

/// MPI counts are ints: messages go in pieces of at most 1 GiB.
constexpr std::size_t piece_bytes = std::size_t(1) << 30;

/// Broadcasts above this size send their body with blocking calls, once every
/// process has joined (broadcast()).
constexpr std::size_t large_message_bytes = std::size_t(1) << 20;

void check(int code, const char* what)
{
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, std::size_t(length)));
}

/// Waits for `request` without spinning: MPI_Test, then sleeps from 50 us
/// growing to 2 ms. OpenMPI's blocking calls poll at full speed, so a process
/// waiting for another (in a broadcast while process 0 solves, say) would take
/// a core from the processes working beside it on the same machine.
void wait_politely(MPI_Request& request, const char* what)
{
  std::chrono::microseconds pause(50);
  for (;;) {
    int done = 0;
    check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), what);
    if (done) return;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(2000));
  }
}

class Mpi_world_group final : public Process_group
{
public:
  Mpi_world_group()
  {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &m_rank), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &m_size), "MPI_Comm_size");
  }
  int rank() const override { return m_rank; }
  int size() const override { return m_size; }
  std::string engine() const override { return "MPI"; }

  void send(int to, Message_tag tag, const Message& message) override
  {
    const std::uint64_t n = message.size();
    MPI_Request request;
    check(MPI_Isend(&n, 1, MPI_UINT64_T, to, int(tag), MPI_COMM_WORLD, &request), "MPI_Isend");
    wait_politely(request, "MPI_Isend");
    for (std::size_t at = 0; at < message.size(); at += piece_bytes) {
      const int count = int(std::min(piece_bytes, message.size() - at));
      check(MPI_Isend(message.data() + at, count, MPI_BYTE, to, int(tag), MPI_COMM_WORLD, &request), "MPI_Isend");
      wait_politely(request, "MPI_Isend");
    }
  }

  Message receive(int from, Message_tag tag) override
  {
    std::uint64_t n = 0;
    MPI_Request request;
    check(MPI_Irecv(&n, 1, MPI_UINT64_T, from, int(tag), MPI_COMM_WORLD, &request), "MPI_Irecv");
    wait_politely(request, "MPI_Irecv");
    Message message(n);
    // The sender sends the body right after the size: a blocking receive
    // waits for the transfer only (sleeps between tests slowed it).
    for (std::size_t at = 0; at < message.size(); at += piece_bytes) {
      const int count = int(std::min(piece_bytes, message.size() - at));
      check(MPI_Recv(message.data() + at, count, MPI_BYTE, from, int(tag), MPI_COMM_WORLD, MPI_STATUS_IGNORE),
            "MPI_Recv");
    }
    return message;
  }

  void broadcast(Message& message, int root) override
  {
    std::uint64_t n = message.size();
    MPI_Request request;
    check(MPI_Ibcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD, &request), "MPI_Ibcast");
    wait_politely(request, "MPI_Ibcast");
    message.resize(n);
    if (n > large_message_bytes) {
      // A large body with blocking calls: a nonblocking collective advances
      // only inside MPI_Test, so the sleeps between tests made it crawl (a
      // 36 MB all_gather took 80 ms on one machine). The root has not waited
      // for the others yet: a polite barrier first, so that the blocking calls
      // wait for the transfer only.
      barrier();
      for (std::size_t at = 0; at < message.size(); at += piece_bytes) {
        const int count = int(std::min(piece_bytes, message.size() - at));
        check(MPI_Bcast(message.data() + at, count, MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
      }
      return;
    }
    for (std::size_t at = 0; at < message.size(); at += piece_bytes) {
      const int count = int(std::min(piece_bytes, message.size() - at));
      check(MPI_Ibcast(message.data() + at, count, MPI_BYTE, root, MPI_COMM_WORLD, &request), "MPI_Ibcast");
      wait_politely(request, "MPI_Ibcast");
    }
  }

  std::vector<Message> all_gather(const Message& message) override
  {
    std::vector<Message> all(static_cast<std::size_t>(m_size));
    for (int r = 0; r < m_size; ++r) {
      if (r == m_rank) all[std::size_t(r)] = message;
      broadcast(all[std::size_t(r)], r);
    }
    return all;
  }

  void broadcast_bytes(void* data, std::size_t bytes, int root) override
  {
    same_count_everywhere(bytes, "broadcast of bytes");
    auto* p = static_cast<std::uint8_t*>(data);
    for (std::size_t at = 0; at < bytes; at += piece_bytes) {
      const int count = int(std::min(piece_bytes, bytes - at));
      check(MPI_Bcast(p + at, count, MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
    }
  }

  void sum_over_processes(std::vector<std::uint64_t>& values) override
  {
    same_count_everywhere(values.size(), "sum over processes");
    constexpr std::size_t piece = piece_bytes / sizeof(std::uint64_t);
    for (std::size_t at = 0; at < values.size(); at += piece) {
      const int count = int(std::min(piece, values.size() - at));
      // Every process has joined (the sizes' reductions completed): blocking.
      check(MPI_Allreduce(MPI_IN_PLACE, values.data() + at, count, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD),
            "MPI_Allreduce");
    }
  }

  void barrier() override
  {
    MPI_Request request;
    check(MPI_Ibarrier(MPI_COMM_WORLD, &request), "MPI_Ibarrier");
    wait_politely(request, "MPI_Ibarrier");
  }

private:
  /// Checks that every process passed `n` (a mismatch is an error rather than
  /// a hang, a torn buffer or a sum of unrelated elements). Two reductions,
  /// waited for politely: when they end every process has joined, so that the
  /// blocking calls after them wait for the transfer only.
  void same_count_everywhere(std::uint64_t n, const char* what)
  {
    std::uint64_t largest = 0, smallest = 0;
    MPI_Request request;
    check(MPI_Iallreduce(&n, &largest, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD, &request), "MPI_Iallreduce");
    wait_politely(request, "MPI_Iallreduce");
    check(MPI_Iallreduce(&n, &smallest, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD, &request), "MPI_Iallreduce");
    wait_politely(request, "MPI_Iallreduce");
    if (smallest != largest)
      throw std::logic_error(std::string("process group: ") + what + " of " + std::to_string(n) +
                             " where another process has " + std::to_string(n == smallest ? largest : smallest));
  }

  int m_rank = 0, m_size = 1;
};

std::shared_ptr<Mpi_world_group>& world()
{
  static std::shared_ptr<Mpi_world_group> group;
  return group;
}

} // namespace

std::shared_ptr<Process_group> start_mpi_world_group(int& argc, char**& argv)
{
  if (world()) return world();
  int provided = MPI_THREAD_SINGLE;
  // The data term sends and receives from its exchange thread while the
  // main thread renders, and the other stages call from the main thread, one
  // call at a time: MPI_THREAD_SERIALIZED.
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_SERIALIZED)
    throw std::runtime_error("MPI: this MPI library gives thread level " + std::to_string(provided) +
                             ", the data term needs MPI_THREAD_SERIALIZED");
  // Errors are returned (and thrown by check()) rather than aborting the job silently.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  world() = std::make_shared<Mpi_world_group>();
  return world();
}

void end_mpi_world_group(bool finalize)
{
  if (!world()) return;
  world().reset();
  if (finalize) MPI_Finalize();
}

} // namespace sml::internal

#endif // SML_WITH_MPI
