// SPDX-License-Identifier: GPL-3.0-or-later
#include "huge_pages.h"

#include <climits>  // first: it defines __GLIBC__ on glibc
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

// The sanitizers replace operator new themselves, and AddressSanitizer checks
// that what it returns is freed by operator delete, not by free(): no
// replacement under them (GCC says so with __SANITIZE_*__, clang with
// __has_feature).
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SML_SANITIZED_NEW 1
#endif
#endif
#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && !defined(SML_SANITIZED_NEW)
#define SML_HUGE_PAGE_NEW 1
#include <sys/mman.h>
#endif

namespace sml::cli {

namespace {

// Written once, in main, before any thread starts; read by operator new.
bool mark_large_blocks = false;

} // namespace

void use_transparent_huge_pages()
{
#if defined(SML_HUGE_PAGE_NEW)
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  mark_large_blocks = !(tunables && std::strstr(tunables, "glibc.malloc.hugetlb=0"));
#endif
}

} // namespace sml::cli

#if defined(SML_HUGE_PAGE_NEW)
// The replaceable global allocation function ([new.delete.single]): what the
// standard library's does (malloc, the new-handler loop, bad_alloc), plus the
// mark. operator new[] and the nothrow forms call this one (libstdc++), and
// the default operator delete is free(), which takes what malloc gave.
void* operator new(std::size_t size)
{
  constexpr std::uintptr_t huge_page = std::uintptr_t(2) << 20;
  for (;;) {
    if (void* p = std::malloc(size ? size : 1)) {
      if (sml::cli::mark_large_blocks && size >= huge_page) {
        const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + huge_page - 1) & ~(huge_page - 1);
        const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + size) & ~(huge_page - 1);
        // A hint: when the kernel refuses (no THP), the block is as malloc gave it.
        if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
      }
      return p;
    }
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}
#endif
