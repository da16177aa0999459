// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_CLI_HUGE_PAGES_H
#define SML_CLI_HUGE_PAGES_H

/// \file huge_pages.h
/// The program asks glibc to back its heap with transparent huge pages (glibc
/// 2.35 and later, Linux; elsewhere nothing changes).
///
/// Why: a labeling touches about 550 bytes a face of fresh memory (the flow
/// graphs, the cost tables, the buffers), and the kernel faults it in 4 KiB at
/// a time, zeroing each page: 125k page faults on the 1M-face street
/// (doc/scale_out.md, "Huge pages"). With glibc's tunable
/// `glibc.malloc.hugetlb=1` malloc marks its heap MADV_HUGEPAGE, the kernel
/// serves it in 2 MiB pages (when its THP mode is `madvise` or `always`, as
/// on Debian 12), and the same run takes 19k page faults, 0.86x the wall time
/// (5 paired whole-process runs, load 4), with the same bytes out and 0.6% more peak
/// memory.
///
/// A tunable is read when the process starts, so the program adds it to the
/// environment and executes itself again (same process id, arguments and
/// environment otherwise) before anything else runs; if that fails it goes on
/// as it is. A second start costs what the first does, about 0.2 s here
/// (relocating OpenCV's and GDAL's 150 libraries, most of them linked with
/// BIND_NOW by Debian), so only the jobs that gain more do it: `sml label`
/// on a scene whose mesh file has at least 8 MiB (about 300k faces in binary
/// PLY: there the 15% of the run's time that huge pages save is worth more
/// than 0.2 s) and `sml tiles merge`. The environment's own
/// `glibc.malloc.hugetlb` wins (`GLIBC_TUNABLES=glibc.malloc.hugetlb=0`
/// turns this off, `=1` asks for it on any job without a second start); a
/// glibc that does not know the tunable ignores it, and the marker in the
/// environment stops a second attempt.

#include <climits>  // first: it defines __GLIBC__ on glibc

#if defined(__GLIBC__) && defined(__linux__)
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <unistd.h>
#endif

namespace sml::cli {

namespace internal_huge_pages {

#if defined(__GLIBC__) && defined(__linux__)
/// Whether the command line is a job that gains from huge pages (see above).
inline bool gains(int argc, char** argv)
{
  bool label = false;
  std::filesystem::path scene;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "merge" && i > 1 && std::string(argv[i - 1]) == "tiles") return true;
    if (a == "label") label = true;
    if (a == "--scene" && i + 1 < argc) scene = argv[i + 1];
    if (a.rfind("--scene=", 0) == 0) scene = a.substr(8);
  }
  if (!label || scene.empty()) return false;
  for (const char* name : {"mesh.ply", "mesh.off", "mesh.obj"}) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(scene / name, ec);
    if (!ec) return size >= (std::uintmax_t(8) << 20);
  }
  return false;
}
#endif

} // namespace internal_huge_pages

/// Called first in main, with main's arguments.
inline void use_transparent_huge_pages(int argc, char** argv)
{
#if defined(__GLIBC__) && defined(__linux__)
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (current && std::strstr(current, "glibc.malloc.hugetlb")) return;  // already asked for, or turned off
  if (!internal_huge_pages::gains(argc, argv)) return;
  std::string tunables = current && *current ? std::string(current) + ":" : std::string();
  tunables += "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not executed (no /proc, ...): go on without; the environment keeps the
  // marker, which only says that the attempt was made.
#else
  (void)argc;
  (void)argv;
#endif
}

} // namespace sml::cli

#endif // SML_CLI_HUGE_PAGES_H
