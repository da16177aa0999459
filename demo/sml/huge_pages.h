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
/// (farm-bench pairs, load 4), with the same bytes out and 0.6% more peak
/// memory.
///
/// A tunable is read when the process starts, so the program, when the
/// environment does not already name `glibc.malloc.hugetlb` (a user's
/// `GLIBC_TUNABLES=glibc.malloc.hugetlb=0` turns this off), adds it and
/// executes itself again (same process id, arguments and environment
/// otherwise) before anything else runs; if that fails it goes on as it is.
/// A glibc that does not know the tunable ignores it, and the marker in the
/// environment stops a second attempt.

#include <climits>  // first: it defines __GLIBC__ on glibc

#if defined(__GLIBC__) && defined(__linux__)
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>
#endif

namespace sml::cli {

/// Called first in main, with main's arguments.
inline void use_transparent_huge_pages(char** argv)
{
#if defined(__GLIBC__) && defined(__linux__)
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (current && std::strstr(current, "glibc.malloc.hugetlb")) return;  // already asked for, or turned off
  std::string tunables = current && *current ? std::string(current) + ":" : std::string();
  tunables += "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not executed (no /proc, ...): go on without; the environment keeps the
  // marker, which only says that the attempt was made.
#else
  (void)argv;
#endif
}

} // namespace sml::cli

#endif // SML_CLI_HUGE_PAGES_H
