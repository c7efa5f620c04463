#pragma once
// FNV-1a (64 bit) over the bytes of the datasets of a file, in the order they are written:
// the checksum that checkpoints and snapshots carry, so one flipped bit is detected on read.
#include <cstdint>
#include <cstring>
#include <vector>

namespace dustdem {

class Fnv1a {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) { h_ ^= p[k]; h_ *= 0x100000001b3ull; }
  }
  template <class T, class A>
  void add(const std::vector<T, A>& v) { add(v.data(), v.size() * sizeof(T)); }
  // As stored in an int64 attribute (same bits).
  std::int64_t value() const {
    std::int64_t stored;
    std::memcpy(&stored, &h_, sizeof stored);
    return stored;
  }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace dustdem
