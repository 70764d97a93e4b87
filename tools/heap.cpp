#include "heap.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace sdofid::cli {

void prepare_heap() noexcept {
#if defined(__GLIBC__) && defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  constexpr std::size_t kHugePage = 2 * kMiB;
  constexpr std::size_t kReserve = 64 * kMiB;
  // glibc's largest mmap threshold: blocks up to it come from the heap.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(32 * kMiB)) == 0) return;
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(1024 * kMiB));
  mallopt(M_TOP_PAD, static_cast<int>(kReserve));
  mallopt(M_ARENA_MAX, 1);
  // Grow the heap by the reserve now (address space only: nothing is touched but a block
  // header), then mark it for huge pages from where the block began (the heap's free top).
  void* const before = sbrk(0);
  void* volatile block = std::malloc(kMiB);  // volatile: the pair must not be optimised away
  const auto begin = reinterpret_cast<std::uintptr_t>(static_cast<void*>(block));
  std::free(block);
  void* const after = sbrk(0);
  if (before == reinterpret_cast<void*>(-1) || after == reinterpret_cast<void*>(-1)) return;
  const auto end = reinterpret_cast<std::uintptr_t>(after);
  // The heap did not grow (no brk heap, or no reserve needed): nothing to mark.
  if (!(end > reinterpret_cast<std::uintptr_t>(before) && begin < end)) return;
  std::uintptr_t from = (begin + kHugePage - 1) & ~(kHugePage - 1);
  // malloc wrote the header of the free top just after the block (its size field, within two
  // words), before the madvise: the 2 MiB that hold it have a 4 KiB page already and can no
  // longer become one huge page. When that is the first huge page (half the time: where the
  // heap begins is random), start at the next (measured: 320-330 faults a run instead of 780).
  if (begin + kMiB + 2 * sizeof(std::size_t) > from) from += kHugePage;
  const std::uintptr_t to = end & ~(kHugePage - 1);
  if (!(to > from)) return;
  madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
  // The heap's free top starts below the first huge page, and every allocation is cut from
  // it in turn: the first (up to 2 MiB) would take 4 KiB faults, several hundred of them. A
  // spacer block, held for the life of the process and never touched, moves the top up to
  // the huge pages (it costs address space only).
  [[maybe_unused]] static void* volatile spacer = nullptr;  // volatile: not to be elided
  if (from - begin >= 4096) spacer = std::malloc(from - begin);
#endif
}

}  // namespace sdofid::cli
