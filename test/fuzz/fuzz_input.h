// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_FUZZ_FUZZ_INPUT_H
#define SML_TEST_FUZZ_FUZZ_INPUT_H

// The readers take paths: each input is written to a per-process file (in
// /dev/shm when it exists, so that a fuzzer does not wear a disk).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace sml_fuzz {

inline std::filesystem::path input_file(const std::string& name)
{
  const std::filesystem::path dir = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  return dir / ("sml_fuzz_" + std::to_string(::getpid()) + "_" + name);
}

inline void write_input(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size)
{
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

} // namespace sml_fuzz

#endif // SML_TEST_FUZZ_FUZZ_INPUT_H
