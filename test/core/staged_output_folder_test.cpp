// SPDX-License-Identifier: GPL-3.0-or-later
// Staged_output_folder: the set switch (linked layout), the migration from plain
// files, the plain layout, the removal of dead runs' leftovers, and a process
// killed at many points of its commits.
#include <sml/atomic_file.h>
#include <sml/error.h>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_staged_output_folder_test {

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& p, const std::string& text)
{
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::set<std::string> entries(const fs::path& dir)
{
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

/// The user-visible names (not sml's hidden ones).
std::set<std::string> visible(const fs::path& dir)
{
  std::set<std::string> names;
  for (const std::string& n : entries(dir))
    if (n.rfind(".sml-", 0) != 0) names.insert(n);
  return names;
}

/// The set folders in .sml-sets (not the lock files).
std::set<std::string> set_folders(const fs::path& out)
{
  std::set<std::string> names;
  if (!fs::exists(out / ".sml-sets")) return names;
  for (const std::string& n : entries(out / ".sml-sets"))
    if (n[0] != '.' && n.size() > 5 && n.substr(n.size() - 5) != ".lock") names.insert(n);
  return names;
}

class Staged_output_folder_test : public ::testing::Test
{
protected:
  void SetUp() override
  {
    m_dir = fs::temp_directory_path() /
            ("sml_staged_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(m_dir);
    fs::create_directories(m_dir / "out");
  }
  void TearDown() override { fs::remove_all(m_dir); }
  fs::path out() const { return m_dir / "out"; }
  fs::path m_dir;
};

/// Commits a set of `files` (name -> content; a name with '/' makes a folder).
void commit_set(const fs::path& out, const std::vector<std::pair<std::string, std::string>>& files,
                sml::Output_layout layout = sml::Output_layout::linked)
{
  sml::Staged_output_folder staged(out, layout);
  for (const auto& [name, content] : files) write_file(staged.path(name), content);
  staged.commit();
}

TEST_F(Staged_output_folder_test, LinkedCommitMakesStableLinksIntoOneVersionedSet)
{
  commit_set(out(), {{"labels.txt", "A labels"}, {"views/v0.png", "A v0"}});
  EXPECT_EQ(visible(out()), (std::set<std::string>{"labels.txt", "views"}));
  EXPECT_EQ(fs::read_symlink(out() / "labels.txt"), fs::path(".sml-current/labels.txt"));
  EXPECT_EQ(fs::read_symlink(out() / "views"), fs::path(".sml-current/views"));
  EXPECT_EQ(read_file(out() / "labels.txt"), "A labels");
  EXPECT_EQ(read_file(out() / "views" / "v0.png"), "A v0");
  const std::set<std::string> sets = set_folders(out());
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(fs::read_symlink(out() / ".sml-current"), fs::path(".sml-sets") / *sets.begin());
  // The set, its lock file (free now) and the commit lock; nothing else.
  EXPECT_EQ(entries(out() / ".sml-sets"),
            (std::set<std::string>{*sets.begin(), *sets.begin() + ".lock", ".lock"}));
  EXPECT_EQ(entries(out()), (std::set<std::string>{".sml-current", ".sml-sets", "labels.txt", "views"}));
}

TEST_F(Staged_output_folder_test, NextCommitSwitchesAndRemovesTheOldSetAndTheNamesItLacks)
{
  commit_set(out(), {{"labels.txt", "A labels"}, {"report.json", "A"}, {"views/v0.png", "A v0"}});
  const std::set<std::string> first = set_folders(out());
  commit_set(out(), {{"labels.txt", "B labels"}, {"report.json", "B"}, {"extra.txt", "B extra"}});
  EXPECT_EQ(visible(out()), (std::set<std::string>{"extra.txt", "labels.txt", "report.json"}));
  EXPECT_EQ(read_file(out() / "labels.txt"), "B labels");
  EXPECT_EQ(read_file(out() / "extra.txt"), "B extra");
  const std::set<std::string> second = set_folders(out());
  ASSERT_EQ(second.size(), 1u);
  EXPECT_NE(*second.begin(), *first.begin());
  EXPECT_EQ(entries(out() / ".sml-sets").size(), 3u);  // the set, its lock, the commit lock
}

TEST_F(Staged_output_folder_test, PlainFilesOfAnOlderRunAreReplacedByLinksAndOthersAreKept)
{
  write_file(out() / "labels.txt", "old labels");
  write_file(out() / "views" / "v0.png", "old v0");
  write_file(out() / "notes.txt", "the user's");
  fs::create_symlink("elsewhere/report.json", out() / "report.json");  // a user's link, replaced as a file
  commit_set(out(), {{"labels.txt", "B labels"}, {"views/v1.png", "B v1"}, {"report.json", "B"}});
  EXPECT_EQ(visible(out()), (std::set<std::string>{"labels.txt", "notes.txt", "report.json", "views"}));
  EXPECT_EQ(read_file(out() / "labels.txt"), "B labels");
  EXPECT_EQ(read_file(out() / "report.json"), "B");
  EXPECT_EQ(entries(out() / "views"), std::set<std::string>{"v1.png"});  // the folder as a whole
  EXPECT_EQ(read_file(out() / "notes.txt"), "the user's");
  EXPECT_FALSE(fs::is_symlink(out() / "notes.txt"));
  EXPECT_EQ(set_folders(out()).size(), 1u);  // no bridge left
  for (const std::string& n : entries(out())) EXPECT_EQ(n.rfind(".sml-tmp-", 0), std::string::npos) << n;
}

TEST_F(Staged_output_folder_test, AFileAndAFolderNeverReplaceEachOtherAndNothingChanges)
{
  commit_set(out(), {{"report.json", "A"}});
  const std::set<std::string> before = entries(out()), sets = set_folders(out());
  fs::create_directories(out() / "labels.txt" / "keep");
  {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("labels.txt"), "B labels");
    write_file(staged.path("report.json"), "B");
    try {
      staged.commit();
      ADD_FAILURE() << "a file replaced a folder";
    } catch (const sml::Output_error& e) {
      EXPECT_NE(std::string(e.what()).find("labels.txt: is a folder; expected a file (or nothing) to replace"),
                std::string::npos)
        << e.what();
    }
  }
  EXPECT_EQ(read_file(out() / "report.json"), "A");
  EXPECT_EQ(set_folders(out()), sets);
  fs::remove_all(out() / "labels.txt");
  EXPECT_EQ(entries(out()), before);

  write_file(out() / "views", "a file where a folder goes");
  {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("views/v0.png"), "B");
    EXPECT_THROW(staged.commit(), sml::Output_error);
  }
  EXPECT_EQ(read_file(out() / "views"), "a file where a folder goes");

  // A fresh folder that gets no set is left as it was: no hidden entry.
  fs::create_directories(m_dir / "fresh" / "labels.txt");
  {
    sml::Staged_output_folder staged(m_dir / "fresh");
    write_file(staged.path("labels.txt"), "B");
    EXPECT_THROW(staged.commit(), sml::Output_error);
  }
  EXPECT_EQ(entries(m_dir / "fresh"), std::set<std::string>{"labels.txt"});

  // sml's link to the current set is not a link: refused, nothing made.
  write_file(m_dir / "odd" / ".sml-current", "a file");
  {
    sml::Staged_output_folder staged(m_dir / "odd");
    write_file(staged.path("labels.txt"), "B");
    try {
      staged.commit();
      ADD_FAILURE() << "a file named .sml-current was replaced";
    } catch (const sml::Output_error& e) {
      EXPECT_NE(std::string(e.what()).find(".sml-current: is not sml's link to the current set"), std::string::npos)
        << e.what();
    }
  }
  EXPECT_EQ(entries(m_dir / "odd"), std::set<std::string>{".sml-current"});
}

TEST_F(Staged_output_folder_test, WithoutCommitTheFolderKeepsItsSet)
{
  commit_set(out(), {{"labels.txt", "A labels"}});
  const std::set<std::string> before = entries(out()), sets = set_folders(out());
  {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("labels.txt"), "B labels");
    EXPECT_EQ(set_folders(out()).size(), 2u);
  }
  EXPECT_EQ(entries(out()), before);
  EXPECT_EQ(set_folders(out()), sets);
  EXPECT_EQ(read_file(out() / "labels.txt"), "A labels");
}

TEST_F(Staged_output_folder_test, PlainLayoutMovesFilesAndFoldersIn)
{
  write_file(out() / "sparse" / "old.txt", "old");
  commit_set(out(), {{"mesh.ply", "mesh"}, {"sparse/cameras.txt", "cams"}}, sml::Output_layout::plain);
  EXPECT_EQ(entries(out()), (std::set<std::string>{"mesh.ply", "sparse"}));
  EXPECT_FALSE(fs::is_symlink(out() / "mesh.ply"));
  EXPECT_EQ(entries(out() / "sparse"), std::set<std::string>{"cameras.txt"});
  EXPECT_EQ(read_file(out() / "mesh.ply"), "mesh");
}

/// Runs `body` in a child process; returns its pid. The child ends with _exit(0) after it.
template <typename Body>
pid_t in_child(Body body)
{
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  return pid;
}

TEST_F(Staged_output_folder_test, LeftoversOfDeadRunsAreRemovedThoseOfLiveRunsKept)
{
  commit_set(out(), {{"labels.txt", "A labels"}});
  const std::string current = *set_folders(out()).begin();
  // A live run in another process: its staged set stays.
  int ready[2], go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t live = in_child([&] {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("labels.txt"), "live");
    char c = 'r';
    (void)!::write(ready[1], &c, 1);
    (void)!::read(go[0], &c, 1);  // until the parent says
    ::_exit(0);                   // like a kill: no destructor
  });
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(set_folders(out()).size(), 2u);
  // Leftovers: an older sml's staging folder of a dead and of a live process, an
  // orphan set without its lock, a temporary link of a dead run, a plain staging
  // folder whose lock is free.
  fs::create_directories(out() / ".sml-staging-2147483646-0" / "x");
  const std::string live_legacy = ".sml-staging-" + std::to_string(::getpid()) + "-7";
  fs::create_directories(out() / live_legacy);
  fs::create_directories(out() / ".sml-sets" / "p1n0t1" / "views");
  fs::create_symlink(".sml-current/x", out() / ".sml-tmp-p1n0t1-x");
  fs::create_directories(out() / ".sml-staging-p2n0t2");
  write_file(out() / ".sml-staging-p2n0t2.lock", "");
  EXPECT_EQ(sml::remove_abandoned_outputs(out()), 4u);
  EXPECT_EQ(set_folders(out()).size(), 2u);  // the current one and the live one
  EXPECT_TRUE(fs::exists(out() / live_legacy));
  EXPECT_FALSE(fs::exists(out() / ".sml-staging-2147483646-0"));
  EXPECT_FALSE(fs::exists(fs::symlink_status(out() / ".sml-tmp-p1n0t1-x")));
  EXPECT_FALSE(fs::exists(out() / ".sml-staging-p2n0t2.lock"));
  fs::remove(out() / live_legacy);

  (void)!::write(go[1], &c, 1);
  int status = 0;
  ASSERT_EQ(::waitpid(live, &status, 0), live);
  // Now dead: the next run's constructor removes its set and lock.
  {
    sml::Staged_output_folder staged(out());
    EXPECT_EQ(set_folders(out()).size(), 2u);  // the current one and ours
  }
  EXPECT_EQ(set_folders(out()), std::set<std::string>{current});
  EXPECT_EQ(entries(out() / ".sml-sets"), (std::set<std::string>{current, current + ".lock", ".lock"}));
  EXPECT_EQ(read_file(out() / "labels.txt"), "A labels");
  for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
}

TEST_F(Staged_output_folder_test, AbandonRemovesThisProcesssStagingAndTemporaries)
{
  commit_set(out(), {{"labels.txt", "A labels"}});
  const std::set<std::string> before = entries(out());
  write_file(m_dir / "elsewhere" / "keep.txt", "x");
  const pid_t child = in_child([&] {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("labels.txt"), "B labels");
    sml::Atomic_output_file half(m_dir / "elsewhere" / "half.txt");
    half.stream() << "half-written";
    half.stream().flush();
    const std::size_t n = sml::abandon_outputs_in_progress();
    ::_exit(n == 1 ? 0 : 1);
  });
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(entries(out()), before);
  EXPECT_EQ(set_folders(out()).size(), 1u);
  EXPECT_EQ(entries(m_dir / "elsewhere"), std::set<std::string>{"keep.txt"});
  EXPECT_EQ(read_file(out() / "labels.txt"), "A labels");
}

// The race behind a rare leftover set after SIGTERM (run A's overlays/): a writer
// thread still running after the signal handler removed the staging folder made
// it anew with create_directories(staging/overlays). create_output_folders()
// waits forever once the process is abandoned, so nothing comes back.
TEST_F(Staged_output_folder_test, AfterAbandonAWriterCannotMakeTheStagingFolderAnew)
{
  commit_set(out(), {{"labels.txt", "A labels"}});
  const std::set<std::string> before = entries(out());
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = in_child([&] {
    sml::Staged_output_folder staged(out());
    write_file(staged.path("labels.txt"), "B labels");
    const fs::path overlays = staged.path("overlays");
    sml::abandon_outputs_in_progress();
    // What a writer thread does next: make its folder, then its file.
    std::thread writer([&] {
      try {
        sml::create_output_folders(overlays);
      } catch (...) {
      }
      const char done = 'w';
      ssize_t ignored = ::write(pipe_fds[1], &done, 1);  // never reached when it waits
      (void)ignored;
    });
    writer.detach();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const char done = 'e';
    ssize_t ignored = ::write(pipe_fds[1], &done, 1);
    (void)ignored;
    ::_exit(0);
  });
  ::close(pipe_fds[1]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  std::string seen;
  char c;
  while (::read(pipe_fds[0], &c, 1) == 1) seen += c;
  ::close(pipe_fds[0]);
  EXPECT_EQ(seen, "e") << "the writer went on after the abandon";
  EXPECT_EQ(entries(out()), before);
  EXPECT_EQ(set_folders(out()).size(), 1u);
  EXPECT_EQ(read_file(out() / "labels.txt"), "A labels");
}

// The property the layout exists for, under SIGKILL at many points: a child
// commits sets A and B in turn as fast as it can (A: labels.txt, report.json,
// views/, a0..a5; B: labels.txt, report.json, extra.txt, b0..b5: six links made
// and six removed by each commit; the folder starts with an older
// sml's plain files), and is killed after a varying delay. After each kill every
// name resolves into the current set, the names that resolve are exactly that
// set's, and labels.txt and report.json (in both sets) are present. The next
// run removes what the killed one left.
TEST_F(Staged_output_folder_test, KilledAtAnyPointOfItsCommitsTheFolderHoldsOneCompleteSet)
{
  std::mt19937 random(16);
  int kills_mid_commit = 0, kills_mid_writing = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    if (trial % 25 == 0) {  // an older sml's outputs, in the way of the first switch
      fs::remove_all(out());
      write_file(out() / "labels.txt", "old");
      write_file(out() / "report.json", "old");
      write_file(out() / "views" / "v0.png", "old v0");
    }
    const pid_t child = in_child([&] {
      for (long k = 0;; ++k) {
        const std::string run = (k % 2 ? "B" : "A") + std::to_string(k);
        sml::Staged_output_folder staged(out());
        write_file(staged.path("labels.txt"), run);
        write_file(staged.path("report.json"), run);
        for (int i = 0; i < 6; ++i) write_file(staged.path((k % 2 ? "b" : "a") + std::to_string(i)), run);
        if (k % 2) {
          write_file(staged.path("extra.txt"), run);
        } else {
          write_file(staged.path("views/v0.png"), run);
          write_file(staged.path("views/v1.png"), run);
        }
        staged.commit();
      }
    });
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 20000)(random)));
    ::kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    bool in_commit = false;
    for (const std::string& n : entries(out())) in_commit |= n.rfind(".sml-tmp-", 0) == 0;
    for (const std::string& n : set_folders(out())) in_commit |= n.find("~bridge") != std::string::npos;
    for (const std::string& n : visible(out())) in_commit |= !fs::exists(out() / n);  // a link made before the switch, or one not yet removed after it
    kills_mid_commit += in_commit;
    kills_mid_writing += !in_commit && set_folders(out()).size() > 1;

    const std::string run = read_file(out() / "labels.txt");
    ASSERT_FALSE(run.empty()) << "labels.txt absent after kill " << trial;
    EXPECT_EQ(read_file(out() / "report.json"), run) << trial;
    std::set<std::string> expected{"labels.txt", "report.json"};
    if (run == "old") {
      expected.insert("views");
    } else if (run[0] == 'B') {
      expected.insert("extra.txt");
      for (int i = 0; i < 6; ++i) expected.insert("b" + std::to_string(i));
      EXPECT_EQ(read_file(out() / "extra.txt"), run);
    } else {
      expected.insert("views");
      for (int i = 0; i < 6; ++i) expected.insert("a" + std::to_string(i));
      EXPECT_EQ(read_file(out() / "views" / "v1.png"), run);
    }
    std::set<std::string> resolving;
    for (const std::string& n : visible(out()))
      if (fs::exists(out() / n)) resolving.insert(n);  // a dangling link is an absent name
    EXPECT_EQ(resolving, expected) << "after kill " << trial << ", run " << run;
  }
  // A following normal run leaves no leftover. (When every child since the
  // last reset was killed before its first commit, as on a slow, instrumented
  // build, the folder still holds the older sml's plain files: the ones this
  // run does not write are a user's files to it, and stay.)
  const bool old_plain_files = !fs::is_symlink(out() / "labels.txt");
  commit_set(out(), {{"labels.txt", "last"}});
  std::set<std::string> expected_last{"labels.txt"};
  if (old_plain_files) expected_last.insert({"report.json", "views"});
  EXPECT_EQ(visible(out()), expected_last);
  EXPECT_EQ(set_folders(out()).size(), 1u);
  EXPECT_EQ(entries(out() / ".sml-sets").size(), 3u);
  for (const std::string& n : entries(out())) EXPECT_EQ(n.rfind(".sml-tmp-", 0), std::string::npos) << n;
  std::cout << "[ figures  ] " << trials << " kills: " << kills_mid_writing << " left a second set (being written, or the old one not yet removed), "
            << kills_mid_commit << " in a commit (a temporary link, a bridge set or a dangling link left)\n";
}

} // namespace

} // namespace sml_staged_output_folder_test
