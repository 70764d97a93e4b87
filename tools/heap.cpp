#include "heap.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace sdofid::cli {

void prepare_heap() noexcept {
#if defined(__GLIBC__) && defined(__linux__)
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  constexpr std::size_t kHugePage = 2 * kMiB;
  constexpr std::size_t kReserve = 64 * kMiB;
  // glibc's largest mmap threshold: blocks up to it come from the heap.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(32 * kMiB)) == 0) return;
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(1024 * kMiB));
  mallopt(M_TOP_PAD, static_cast<int>(kReserve));
  mallopt(M_ARENA_MAX, 1);
  // Grow the heap by the reserve now (address space only: nothing is touched but the block's
  // header), then mark it for huge pages.
  void* block = std::malloc(kMiB);
  if (block == nullptr) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(block);
  std::free(block);
  void* top = sbrk(0);
  if (top == reinterpret_cast<void*>(-1)) return;
  const std::uintptr_t from = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t to = reinterpret_cast<std::uintptr_t>(top) & ~(kHugePage - 1);
  if (to > from) madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
#endif
}

}  // namespace sdofid::cli
