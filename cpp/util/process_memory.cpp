// keep_freed_memory (see process_memory.h).
#include "util/process_memory.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace plenillum {

namespace {

constexpr size_t kHugePage = size_t(2) << 20;
constexpr size_t kHeapReserve = size_t(512) << 20;  // address space only; below the trim threshold
constexpr int kDefaultTopPad = 128 * 1024;         // glibc's M_TOP_PAD

// Grows the heap by kHeapReserve of untouched address space now and marks its whole 2 MiB pages
// for transparent huge pages (the kernel's "madvise" policy gives them only to regions that ask).
// A relight's buffers, carved from there, then fault in 2 MiB at a time instead of 4 KiB: page
// faults and zeroing were 44 % of a 512×256 `plenillum relight`'s CPU time. Where the kernel
// offers no huge pages, madvise fails and nothing changes.
void reserve_heap_in_huge_pages() {
  ::mallopt(M_TOP_PAD, int(kHeapReserve));
  // Larger than the top chunk: the heap grows by the pad. Kept in a volatile so that the
  // compiler does not drop the malloc/free pair.
  static void* volatile grow;
  grow = std::malloc(kHugePage);
  ::mallopt(M_TOP_PAD, kDefaultTopPad);
  if (!grow) return;
  const uintptr_t top = reinterpret_cast<uintptr_t>(::sbrk(0));
  const uintptr_t from = (reinterpret_cast<uintptr_t>(grow) + kHugePage - 1) & ~(kHugePage - 1);
  std::free(grow);  // it stays in the heap: the trim threshold is above it
  const uintptr_t to = top & ~(kHugePage - 1);
  if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
}

}  // namespace

void keep_freed_memory() {
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's cap on 64-bit
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // One arena for every thread: a worker thread's first malloc would otherwise open an arena
  // of its own, mapped apart from the reserve below and faulted in 4 KiB at a time.
  ::mallopt(M_ARENA_MAX, 1);
  static const bool reserved = (reserve_heap_in_huge_pages(), true);
  (void)reserved;
}

}  // namespace plenillum
