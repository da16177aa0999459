// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_CLI_KEEP_FREED_MEMORY_H
#define SML_CLI_KEEP_FREED_MEMORY_H

/// \file keep_freed_memory.h
/// The program keeps the memory it frees for its next allocations instead of
/// giving it back to the kernel (glibc only; elsewhere nothing changes).
///
/// Why: every MRF solve builds its flow graph (about 300 bytes a face: the
/// arcs' reverse map, residual capacities, edge indices, the CSR rows) and
/// frees it, and max-flow allocates per-node arrays for every expansion move.
/// glibc serves blocks above its mmap threshold (at most 32 MiB) with mmap
/// and unmaps them on free, and trims the heap's top, so the next solve
/// page-faults all of it in again and the kernel zeroes every page. On the
/// 1M-face street of doc/results.md ("Issue 13: re-estimation's cost at 1M
/// faces") that was 302k page faults for the default labeling and 622k with
/// `--prior-rounds 5`; with freed memory kept, 161k and 164k (the peak's own),
/// the default's wall time 6.05 s -> 4.36 s and `--prior-rounds 5`'s
/// 11.75 s -> 7.14 s, the labels byte for byte the same; the peak resident
/// memory 1-4 % higher (freed blocks are reused, not returned).
///
/// No mmap for allocations (a large block that the heap cannot grow to still
/// gets one: glibc falls back to mmap when brk fails), and no trimming.
/// Called first in main, before any thread starts.

#include <climits>  // first: it defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sml::cli {

inline void keep_freed_memory()
{
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
#endif
}

} // namespace sml::cli

#endif // SML_CLI_KEEP_FREED_MEMORY_H
