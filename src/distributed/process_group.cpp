// SPDX-License-Identifier: GPL-3.0-or-later
// The serial process group and the current group of the pipeline (process_group.h).
#include <sml/internal/process_group.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>

namespace sml::internal {

void Serial_process_group::send(int to, Message_tag, const Message&)
{
  throw std::logic_error("process group: a message to process " + std::to_string(to) +
                         " in a group of one process");
}

Message Serial_process_group::receive(int from, Message_tag)
{
  throw std::logic_error("process group: a message from process " + std::to_string(from) +
                         " in a group of one process");
}

void Serial_process_group::broadcast(Message&, int root)
{
  if (root != 0) throw std::logic_error("process group: broadcast from process " + std::to_string(root) + " of 1");
}

std::vector<Message> Serial_process_group::all_gather(const Message& message) { return {message}; }

namespace {

struct Current_group
{
  std::mutex mutex;
  std::shared_ptr<Process_group> group;
  Serial_process_group serial;
};

Current_group& current_group()
{
  static Current_group c;
  return c;
}

std::atomic<bool>& shared_failure()
{
  static std::atomic<bool> flag{false};
  return flag;
}

} // namespace

void mark_failure_shared() { shared_failure().store(true); }

bool failure_is_shared() { return shared_failure().load(); }

Process_group& current_process_group()
{
  Current_group& c = current_group();
  std::lock_guard<std::mutex> lock(c.mutex);
  return c.group ? *c.group : static_cast<Process_group&>(c.serial);
}

void set_current_process_group(std::shared_ptr<Process_group> group)
{
  Current_group& c = current_group();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.group = std::move(group);
}

} // namespace sml::internal
