// SPDX-License-Identifier: GPL-3.0-or-later
// Atomic_output_file: a failed write says why (the system's reason), and
// leaves neither the target nor a temporary file.
#include <sml/atomic_file.h>
#include <sml/error.h>

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_atomic_output_file_test {

namespace fs = std::filesystem;

TEST(Atomic_output_file, AFailedWriteNamesTheSystemsReason)
{
  const fs::path dir = fs::temp_directory_path() / ("sml_atomic_write_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "labels.txt", message = dir / "message.txt";
  // In a child: a file size limit of 4 KiB makes the write fail with EFBIG, as a full disk would with ENOSPC.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::string what = "no error";
    try {
      sml::Atomic_output_file out(target);
      for (int i = 0; i < 100000; ++i) out.stream() << i << '\n';
      out.commit();
    } catch (const sml::Output_error& e) {
      what = e.what();
    }
    const rlimit unlimited{RLIM_INFINITY, RLIM_INFINITY};
    ::setrlimit(RLIMIT_FSIZE, &unlimited);
    std::ofstream(message) << what;
    std::_Exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  std::ifstream in(message);
  const std::string what((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(what.find("labels.txt: write failed (File too large)"), std::string::npos) << what;
  EXPECT_FALSE(fs::exists(target));
  std::size_t left = 0;
  for (const auto& e : fs::directory_iterator(dir)) left += e.path() != message ? 1 : 0;
  EXPECT_EQ(left, 0u) << "a temporary file was left";
  fs::remove_all(dir);
}

} // namespace sml_atomic_output_file_test
