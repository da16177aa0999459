// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_CLI_HUGE_PAGES_H
#define SML_CLI_HUGE_PAGES_H

/// \file huge_pages.h
/// The program asks the kernel to back its large blocks with transparent huge
/// pages (Linux; elsewhere, and in sanitizer builds, nothing changes).
///
/// Why: a labeling touches about 550 bytes a face of fresh memory (the flow
/// graphs, the cost tables, the buffers), and the kernel faults it in 4 KiB at
/// a time, zeroing each page: 125k page faults on the 1M-face street, 15% of
/// the run's CPU time (doc/scale_out.md, "Huge pages").
///
/// How: the program's `operator new` (huge_pages.cpp) marks the 2 MiB-aligned
/// inside of every block of at least 2 MiB MADV_HUGEPAGE, so the kernel
/// serves it in 2 MiB pages when its THP mode is `madvise` or `always` (as on
/// Debian 12). Only this program does it; the library and the Python module
/// leave allocation to their host.
///
/// Why not glibc's own tunable (`glibc.malloc.hugetlb=1`, which marks the
/// whole heap): a tunable is read when the process starts, so the program had
/// to set it and execute itself again, and a start costs 0.15 s here (the
/// dynamic loader relocating Debian's OpenCV and GDAL, 150 libraries). Paired
/// whole-process runs at 1M faces, 10 views, `--threads 2 --tile-size auto
/// --halo 0`: 2.78 s with this, 3.30-3.56 s with the second start, 3.75-4.18 s
/// with neither; 36k page faults, 22k, 125k; the same bytes out, the same peak
/// memory within 1%.
///
/// `GLIBC_TUNABLES=glibc.malloc.hugetlb=0` in the environment turns it off
/// (the switch users already had); `=1` adds glibc's marking of the whole
/// heap, at no cost since nothing starts twice.
namespace sml::cli {

/// Called first in main, before any thread starts: from then on, blocks of at
/// least 2 MiB are marked for huge pages unless the environment turns it off.
void use_transparent_huge_pages();

} // namespace sml::cli

#endif // SML_CLI_HUGE_PAGES_H
