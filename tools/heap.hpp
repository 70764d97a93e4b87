#pragma once

namespace sdofid::cli {

/// Sets glibc's allocator up for a short process that allocates a few large arrays: large
/// blocks come from the heap and stay there after they are freed (no unmapping and fresh page
/// faults at every FFT buffer or result vector), the heap grows in large steps, every thread
/// allocates from it, and its first 64 MiB are marked for transparent huge pages (a 2 MiB page
/// per fault instead of 4 KiB; on this kind of VM a 4 KiB fault costs about 4 us), from the
/// first huge-page boundary on (the next one when malloc has written into the first), where
/// an untouched spacer block moves the heap's top. Only the
/// CLI does this: a library must not change its host process's allocator. Best effort: any
/// step the system refuses is skipped.
void prepare_heap() noexcept;

}  // namespace sdofid::cli
