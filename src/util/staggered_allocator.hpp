#pragma once
// The allocator of the particle and contact-slot arrays: each block starts on a 64-byte line,
// and successive blocks start at different offsets within a 4096-byte page.
//
// Why: a particle pass reads or writes up to 19 arrays at the same index. Same-sized arrays from
// malloc land at (nearly) the same offset within a page: in a fresh process glibc maps each block
// from its 128 KiB mmap threshold up (every array of a 2^14-particle state) at page offset 16;
// once a mapped block has been freed the threshold rises and such blocks come from the heap,
// 16 bytes apart. Either way element i of every array falls in the same or a neighbouring L1 set
// (the set is bits 6..11 of the address), more streams than the set has ways, the arrays are not
// 64-byte aligned, and loads and stores alias on their low 12 bits. Session 11 measured the
// particle passes 20-36 % slower from such a placement change alone (bench/RESULTS.md). Here the
// k-th block starts 64 * (1 + (11 k mod 63)) bytes into a page of its own, so any 63 consecutively
// allocated blocks start on 63 different lines of a page (11 and 63 are coprime). A record's
// fields allocated together therefore get different lines, and they keep them as long as each
// field keeps its block (Particles::permute copies back rather than swapping for that reason).
//
// Placement never changes a result: only addresses differ. Under AddressSanitizer the padding
// around each block is poisoned, so an overrun is still reported.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define DUSTDEM_STAGGER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DUSTDEM_STAGGER_ASAN 1
#endif
#endif
#ifdef DUSTDEM_STAGGER_ASAN
#include <sanitizer/asan_interface.h>
#endif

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

  [[nodiscard]] T* allocate(std::size_t n) {
    using namespace staggered_detail;
    if (n > (SIZE_MAX - 2 * kPage) / sizeof(T)) throw std::bad_array_new_length();
    auto* raw = static_cast<std::byte*>(::operator new(n * sizeof(T) + kPage, std::align_val_t{kPage}));
    const std::size_t offset = next_offset();
    std::memcpy(raw + offset - sizeof(void*), &raw, sizeof(void*));  // the address to free
    poison(raw, offset, n);
    return reinterpret_cast<T*>(raw + offset);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    using namespace staggered_detail;
    auto* block = reinterpret_cast<std::byte*>(p);
    std::byte* raw = nullptr;
    unpoison(block - sizeof(void*), sizeof(void*));
    std::memcpy(&raw, block - sizeof(void*), sizeof(void*));
    unpoison(raw, n * sizeof(T) + kPage);
    ::operator delete(raw, std::align_val_t{kPage});
  }

  template <class U>
  bool operator==(const StaggeredAllocator<U>&) const noexcept { return true; }

 private:
  // The padding before and after the block, for AddressSanitizer (no-ops otherwise).
  static void poison([[maybe_unused]] std::byte* raw, [[maybe_unused]] std::size_t offset, [[maybe_unused]] std::size_t n) {
#ifdef DUSTDEM_STAGGER_ASAN
    ASAN_POISON_MEMORY_REGION(raw, offset);
    ASAN_POISON_MEMORY_REGION(raw + offset + n * sizeof(T), staggered_detail::kPage - offset);
#endif
  }
  static void unpoison([[maybe_unused]] std::byte* from, [[maybe_unused]] std::size_t bytes) {
#ifdef DUSTDEM_STAGGER_ASAN
    ASAN_UNPOISON_MEMORY_REGION(from, bytes);
#endif
  }
};

// The array type of every floating-point particle and contact-slot field.
using DoubleArray = std::vector<double, StaggeredAllocator<double>>;

}  // namespace dustdem
