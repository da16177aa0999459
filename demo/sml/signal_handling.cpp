// SPDX-License-Identifier: GPL-3.0-or-later
#include "signal_handling.h"

#include <sml/atomic_file.h>

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace sml::cli {

namespace {

std::atomic<bool>& interrupted()
{
  static std::atomic<bool> flag{false};
  return flag;
}

/// main() may return (or exit after an error caused by the removal) while the
/// signal is handled: the handling thread ends the process, with its exit code.
void wait_for_the_signal_handling()
{
  if (interrupted().load())
    for (;;) ::pause();
}

} // namespace

void install_signal_handling()
{
  std::atexit(&wait_for_the_signal_handling);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  // Threads inherit the mask: only the waiting thread below ever takes them.
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;  // keep the default actions
  std::thread([set]() {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    interrupted().store(true);
    // The other threads run on while the outputs are removed and may fail on
    // them ("cannot be renamed"): their messages are not the user's concern.
    const int err = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (err >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    const std::size_t removed = sml::abandon_outputs_in_progress();
    const std::string line = std::string("sml: interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                             ": removed " + std::to_string(removed) +
                             " unfinished output set(s); each output folder keeps its last complete set\n";
    // write(2), not a stream: another thread may hold std::cerr's lock.
    const ssize_t ignored = ::write(err >= 0 ? err : STDERR_FILENO, line.data(), line.size());
    (void)ignored;
    std::_Exit(sig == SIGINT ? 130 : 143);
  }).detach();
}

} // namespace sml::cli
