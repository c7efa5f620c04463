// Where the particle and contact-slot arrays lie (util/staggered_allocator.hpp): every array on a
// 64-byte line, and the arrays a particle pass reads together on different lines of a page, so
// element i of each does not fall into one L1 set. With std::vector<double> every array of a
// 2^14-particle state is a 131072-byte block that glibc maps on its own pages, all at the same
// page offset: the second test case fails for that placement.
#include <doctest/doctest.h>

#include <cstdint>
#include <numeric>
#include <set>
#include <vector>

#include "state/contact_map.hpp"
#include "state/particles.hpp"
#include "state/slot_outputs.hpp"
#include "util/staggered_allocator.hpp"

using namespace dustdem;

namespace {

std::uintptr_t page_offset(const double* p) { return reinterpret_cast<std::uintptr_t>(p) % 4096; }

template <class Record, class Table>
std::set<std::uintptr_t> page_offsets(const Record& r, const Table& table) {
  std::set<std::uintptr_t> out;
  for (const auto& f : table) {
    const double* p = (r.*f.member).data();
    CHECK(reinterpret_cast<std::uintptr_t>(p) % 64 == 0);
    out.insert(page_offset(p));
  }
  return out;
}

}  // namespace

TEST_CASE("63 blocks allocated one after the other start on 63 different lines of a page") {
  std::vector<DoubleArray> arrays(63);
  std::set<std::uintptr_t> offsets;
  for (auto& a : arrays) {
    a.resize(16384);
    CHECK(reinterpret_cast<std::uintptr_t>(a.data()) % 64 == 0);
    offsets.insert(page_offset(a.data()));
  }
  CHECK(offsets.size() == 63);
  CHECK(offsets.count(0) == 0);  // the line before each block holds the address to free
}

TEST_CASE("the fields of a 2^14-particle state, its contacts and slot outputs lie on different lines") {
  Particles p;
  p.resize(16384);
  CHECK(page_offsets(p, kParticleFields).size() == std::size(kParticleFields));

  // A permutation swaps each field with the scratch array in turn: still all different.
  std::vector<std::int64_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), 0);
  p.permute(order);
  CHECK(page_offsets(p, kParticleFields).size() == std::size(kParticleFields));

  ContactMap c;
  for (const auto& f : kContactFields) (c.*f.member).resize(32768);
  CHECK(page_offsets(c, kContactFields).size() == std::size(kContactFields));
  SlotOutputs out;
  out.resize(32768);
  CHECK(page_offsets(out, kSlotOutputFields).size() == std::size(kSlotOutputFields));
}

TEST_CASE("the arrays behave as vectors: growth, copies and values kept") {
  DoubleArray a;
  for (int k = 0; k < 100000; ++k) a.push_back(0.5 * k);  // many reallocations
  const DoubleArray b = a;
  REQUIRE(b.size() == 100000);
  for (int k = 0; k < 100000; k += 997) CHECK(b[static_cast<std::size_t>(k)] == 0.5 * k);
  CHECK(b.data() != a.data());
  CHECK(reinterpret_cast<std::uintptr_t>(b.data()) % 64 == 0);
  a.clear();
  a.shrink_to_fit();
  CHECK(a.empty());
}

TEST_CASE("a request too large for the address space is refused, not wrapped") {
  StaggeredAllocator<double> alloc;
  CHECK_THROWS_AS(static_cast<void>(alloc.allocate(SIZE_MAX / 4)), std::bad_array_new_length);
}
