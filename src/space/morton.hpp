#pragma once
// Morton (Z-order) keys of 3-D cell coordinates, 21 bits per axis.
#include <cstdint>

namespace dustdem {

constexpr std::uint64_t spread_bits_21(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

constexpr std::uint64_t morton_key(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits_21(x) | spread_bits_21(y) << 1 | spread_bits_21(z) << 2;
}

}  // namespace dustdem
