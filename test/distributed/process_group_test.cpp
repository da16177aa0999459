// SPDX-License-Identifier: GPL-3.0-or-later
// The serial process group, the job balance and the message encoding (process_group.h).
#include <sml/internal/process_group.h>
#include <sml/internal/process_group_launch.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace sml_process_group_test {

namespace {

using namespace sml::internal;

TEST(Process_group, SerialGroupIsOneProcess)
{
  Serial_process_group g;
  EXPECT_EQ(g.rank(), 0);
  EXPECT_EQ(g.size(), 1);
  Message m{1, 2, 3};
  g.broadcast(m, 0);
  EXPECT_EQ(m, (Message{1, 2, 3}));
  EXPECT_EQ(g.all_gather(m), std::vector<Message>{m});
  std::vector<std::uint64_t> counts{7, 0, ~std::uint64_t(0)};
  g.sum_over_processes(counts);  // the sum over one process: the values
  EXPECT_EQ(counts, (std::vector<std::uint64_t>{7, 0, ~std::uint64_t(0)}));
  EXPECT_THROW(g.send(1, Message_tag::view_contribution, m), std::logic_error);
  EXPECT_THROW(g.receive(1, Message_tag::view_contribution), std::logic_error);
  EXPECT_THROW(g.broadcast(m, 1), std::logic_error);
}

TEST(Process_group, BroadcastOfBytesGoesInPlace)
{
  // The serial group: the root's bytes stay; no other root.
  Serial_process_group g;
  std::vector<double> values{1.5, -2.0, 3.25};
  g.broadcast_bytes(values.data(), values.size() * sizeof(double), 0);
  EXPECT_EQ(values, (std::vector<double>{1.5, -2.0, 3.25}));
  EXPECT_THROW(g.broadcast_bytes(values.data(), sizeof(double), 1), std::logic_error);

  // The default through broadcast(), seen from a process that is not the
  // root: the root's bytes land in place; another size is refused.
  struct Second_of_two final : Process_group
  {
    Message root_bytes;
    int rank() const override { return 1; }
    int size() const override { return 2; }
    std::string engine() const override { return "test"; }
    void send(int, Message_tag, const Message&) override {}
    Message receive(int, Message_tag) override { return {}; }
    void broadcast(Message& m, int root) override
    {
      if (root == 0) m = root_bytes;
    }
    std::vector<Message> all_gather(const Message& m) override { return {root_bytes, m}; }
    void sum_over_processes(std::vector<std::uint64_t>&) override {}
    void barrier() override {}
  } second;
  const std::vector<float> sent{0.5f, 7.f};
  second.root_bytes.assign(reinterpret_cast<const std::uint8_t*>(sent.data()),
                           reinterpret_cast<const std::uint8_t*>(sent.data() + sent.size()));
  std::vector<float> got(2, -1.f);
  second.broadcast_bytes(got.data(), got.size() * sizeof(float), 0);
  EXPECT_EQ(got, sent);
  std::vector<float> three(3, -1.f);
  EXPECT_THROW(second.broadcast_bytes(three.data(), three.size() * sizeof(float), 0), std::logic_error);
  std::vector<float> mine{9.f, 9.f};
  second.broadcast_bytes(mine.data(), mine.size() * sizeof(float), 1);  // its own broadcast: its bytes stay
  EXPECT_EQ(mine, (std::vector<float>{9.f, 9.f}));
}

TEST(Process_group, CurrentGroupIsSerialUnlessSet)
{
  // This test program is not started by mpirun: nothing joined, the serial group.
  if (!started_by_mpi_launcher()) {
    EXPECT_EQ(current_process_group().size(), 1);
    EXPECT_EQ(current_process_group().engine(), "serial");
  }
  struct Fake final : Process_group
  {
    int rank() const override { return 2; }
    int size() const override { return 3; }
    std::string engine() const override { return "fake"; }
    void send(int, Message_tag, const Message&) override {}
    Message receive(int, Message_tag) override { return {}; }
    void broadcast(Message&, int) override {}
    std::vector<Message> all_gather(const Message& m) override { return {m, m, m}; }
    void sum_over_processes(std::vector<std::uint64_t>& values) override
    {
      for (std::uint64_t& v : values) v *= 3;
    }
    void barrier() override {}
  };
  set_current_process_group(std::make_shared<Fake>());
  EXPECT_EQ(current_process_group().rank(), 2);
  EXPECT_EQ(current_process_group().engine(), "fake");
  set_current_process_group(nullptr);
  EXPECT_EQ(current_process_group().engine(), "serial");
}

TEST(Process_group, ViewOwnerIsTheViewModuloTheProcesses)
{
  EXPECT_EQ(view_owner(7, 1), 0);
  EXPECT_EQ(view_owner(7, 0), 0);
  EXPECT_EQ(view_owner(7, 4), 3);
  EXPECT_EQ(view_owner(8, 4), 0);
}

TEST(Process_group, FaceRangesCoverEveryFaceOnceInOrder)
{
  EXPECT_EQ(faces_begin(0, 10, 1), 0u);
  EXPECT_EQ(faces_begin(1, 10, 1), 10u);
  EXPECT_EQ(face_owner(9, 10, 1), 0);
  for (const std::size_t faces : {std::size_t(0), std::size_t(1), std::size_t(3), std::size_t(10), std::size_t(1001)})
    for (const int processes : {2, 3, 4, 7}) {
      EXPECT_EQ(faces_begin(0, faces, processes), 0u);
      EXPECT_EQ(faces_begin(processes, faces, processes), faces);
      for (int p = 0; p < processes; ++p) {
        const std::size_t b = faces_begin(p, faces, processes), e = faces_begin(p + 1, faces, processes);
        EXPECT_LE(b, e);
        EXPECT_LE(e - b, faces / std::size_t(processes) + 1) << faces << " faces, " << processes << " processes";
        for (std::size_t f = b; f < e; ++f) ASSERT_EQ(face_owner(f, faces, processes), p) << f;
      }
    }
  // Beyond 32 bits of faces times processes.
  const std::size_t many = std::size_t(3) << 32;
  EXPECT_EQ(face_owner(many - 1, many, 1000), 999);
  EXPECT_EQ(face_owner(faces_begin(500, many, 1000), many, 1000), 500);
  EXPECT_EQ(face_owner(faces_begin(500, many, 1000) - 1, many, 1000), 499);
}

TEST(Process_group, ReaderRefusesAnotherCountOfValues)
{
  const std::vector<double> three{1.0, 2.0, 3.0};
  Message_writer w;
  w.values(three.data(), three.size());
  const Message m = w.take();
  std::vector<double> back(3);
  Message_reader ok(m);
  ok.values(back.data(), back.size());
  EXPECT_TRUE(ok.at_end());
  EXPECT_EQ(back, three);
  std::vector<double> two(2);
  Message_reader wrong(m);
  EXPECT_THROW(wrong.values(two.data(), two.size()), std::runtime_error);
}

TEST(Process_group, BalanceJobsGivesTheLargestToTheLeastLoaded)
{
  // Sizes 5 1 4 3 2 on 2 processes: 5 -> p0, 4 -> p1, 3 -> p1 (4 < 5), 2 -> p0 (5 < 7), 1 -> p0 (7 = 7: lower rank).
  EXPECT_EQ(balance_jobs({5, 1, 4, 3, 2}, 2), (std::vector<int>{0, 0, 1, 1, 0}));
  EXPECT_EQ(balance_jobs({5, 1, 4}, 1), (std::vector<int>{0, 0, 0}));
  // Ties keep the index order; empty jobs still count as work, so they spread.
  EXPECT_EQ(balance_jobs({0, 0, 0, 0}, 4), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(balance_jobs({}, 3).empty());
}

TEST(Process_group, MessagesReadBackWhatWasWritten)
{
  Message_writer w;
  w.value(std::uint64_t(42)).vector(std::vector<double>{0.1, -2.5}).string("view_01").vector(std::vector<int>{});
  const Message m = w.take();
  Message_reader r(m);
  EXPECT_EQ(r.value<std::uint64_t>(), 42u);
  EXPECT_EQ(r.vector<double>(), (std::vector<double>{0.1, -2.5}));
  EXPECT_EQ(r.string(), "view_01");
  EXPECT_TRUE(r.vector<int>().empty());
  EXPECT_TRUE(r.at_end());
  EXPECT_THROW(r.value<std::uint8_t>(), std::runtime_error);
  // A count larger than the bytes left is refused, not allocated.
  Message_writer big;
  big.value(std::uint64_t(1) << 60);
  const Message lie = big.take();
  Message_reader lr(lie);
  EXPECT_THROW(lr.vector<double>(), std::runtime_error);
}

} // namespace

} // namespace sml_process_group_test
