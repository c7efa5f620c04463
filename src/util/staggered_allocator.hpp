#pragma once
// The allocator of the particle and contact-slot arrays: each block starts on a 64-byte line,
// and successive blocks start at different offsets within a 4096-byte page.
//
// Why: a particle pass reads or writes up to 19 arrays at the same index. Same-sized arrays from
// malloc land at (nearly) the same offset within a page: page offset 16 when glibc maps them
// (sizes from its 128 KiB mmap threshold up, e.g. every array at 2^14 particles), or 16 bytes
// apart when they come one after the other from the heap. Then element i of every array falls in
// the same L1 set (the set is bits 6..11 of the address), more streams than the set has ways,
// and loads and stores alias on their low 12 bits. Session 11 measured the particle passes 20-36 %
// slower from such a placement change alone (bench/RESULTS.md). Here the k-th block starts
// 64 * (1 + (11 k mod 63)) bytes into a page of its own, so any 63 consecutively allocated blocks
// start on 63 different lines of a page (11 and 63 are coprime).
//
// Placement never changes a result: only addresses differ.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace dustdem {

namespace staggered_detail {
inline constexpr std::size_t kPage = 4096, kLine = 64;
inline std::atomic<std::uint32_t> next_block{0};
// Where in its page the next block starts: a multiple of kLine, at least kLine (the word before
// the block holds the address to free).
inline std::size_t next_offset() {
  const std::uint32_t k = next_block.fetch_add(1, std::memory_order_relaxed);
  return kLine * (1 + (static_cast<std::size_t>(k) * 11) % (kPage / kLine - 1));
}
}  // namespace staggered_detail

template <class T>
struct StaggeredAllocator {
  using value_type = T;
  static_assert(alignof(T) <= staggered_detail::kLine);

  StaggeredAllocator() = default;
  template <class U>
  StaggeredAllocator(const StaggeredAllocator<U>&) noexcept {}  // NOLINT(google-explicit-constructor)

  T* allocate(std::size_t n) {
    using namespace staggered_detail;
    if (n > (SIZE_MAX - 2 * kPage) / sizeof(T)) throw std::bad_array_new_length();
    void* raw = ::operator new(n * sizeof(T) + kPage, std::align_val_t{kPage});
    auto* block = static_cast<std::byte*>(raw) + next_offset();
    reinterpret_cast<void**>(block)[-1] = raw;
    return reinterpret_cast<T*>(block);
  }
  void deallocate(T* p, std::size_t) noexcept {
    ::operator delete(reinterpret_cast<void**>(p)[-1], std::align_val_t{staggered_detail::kPage});
  }

  template <class U>
  bool operator==(const StaggeredAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const StaggeredAllocator<U>&) const noexcept { return false; }
};

// The array type of every floating-point particle and contact-slot field.
using DoubleArray = std::vector<double, StaggeredAllocator<double>>;

}  // namespace dustdem
