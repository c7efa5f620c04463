// Where the particle and contact-slot arrays lie (util/staggered_allocator.hpp): every array on a
// 64-byte line, and the arrays a particle pass reads together on different lines of a page, so
// element i of each does not fall into one L1 set. With std::vector<double> the arrays of a
// 2^14-particle state are 131072-byte blocks at page offset 16 (mapped) or 16 bytes apart (from
// the heap): the second test case fails for either placement.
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

// The line of its page an array starts on (0 … 63): arrays on the same line put element i in
// the same L1 set.
std::uintptr_t line_in_page(const double* p) { return reinterpret_cast<std::uintptr_t>(p) % 4096 / 64; }

template <class Record, class Table>
std::set<std::uintptr_t> lines_in_page(const Record& r, const Table& table) {
  std::set<std::uintptr_t> out;
  for (const auto& f : table) {
    const double* p = (r.*f.member).data();
    CHECK(reinterpret_cast<std::uintptr_t>(p) % 64 == 0);
    out.insert(line_in_page(p));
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
    offsets.insert(line_in_page(a.data()));
  }
  CHECK(offsets.size() == 63);
  CHECK(offsets.count(0) == 0);  // the word before each block holds the address to free
}

TEST_CASE("the fields of a 2^14-particle state, its contacts and slot outputs lie on different lines") {
  Particles p;
  p.resize(16384);
  CHECK(lines_in_page(p, kParticleFields).size() == std::size(kParticleFields));

  // Re-sorts with other arrays allocated in between (as a run allocates between re-sorts):
  // every field keeps its line. With the fields swapped against the scratch array, 40 re-sorts
  // with 20 allocations between them left the 19 fields of 0.5.x on 3 lines.
  const std::set<std::uintptr_t> before = lines_in_page(p, kParticleFields);
  for (std::size_t f = 0; f < std::size(kParticleFields); ++f)  // each field its own values
    for (std::size_t k = 0; k < p.size(); ++k) (p.*kParticleFields[f].member)[k] = static_cast<double>(f * p.size() + k);
  std::vector<std::int64_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), 0);
  for (int resort = 0; resort < 40; ++resort) {
    p.permute(order);
    std::vector<DoubleArray> others;
    for (int k = 0; k < 20; ++k) others.emplace_back(64);
  }
  CHECK(lines_in_page(p, kParticleFields) == before);
  CHECK(p.id[0] == 0);  // an even number of reversals: every value back in its place
  std::size_t misplaced = 0;
  for (std::size_t f = 0; f < std::size(kParticleFields); ++f)
    for (std::size_t k = 0; k < p.size(); ++k) misplaced += (p.*kParticleFields[f].member)[k] != static_cast<double>(f * p.size() + k);
  CHECK(misplaced == 0);
  p.permute(order);  // and one more reversal moves each field's values with the ids
  CHECK(p.id[0] == 16383);
  CHECK(p.vx[0] == static_cast<double>(3 * p.size() + 16383));

  ContactMap c;
  for (const auto& f : kContactFields) (c.*f.member).resize(32768);
  CHECK(lines_in_page(c, kContactFields).size() == std::size(kContactFields));
  SlotOutputs out;
  out.resize(32768);
  CHECK(lines_in_page(out, kSlotOutputFields).size() == std::size(kSlotOutputFields));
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
