#pragma once
// The particle fields the contact pass reads, packed per particle into the record of
// kernels/simd_lanes.hpp (position, velocity, angular velocity, orientation; 128 bytes,
// 64-byte aligned). Rewritten from the SoA arrays before every pass: the SoA stays the one
// state, this is scratch (not checkpointed, not copied with the Simulation).
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include "engine/domain.hpp"
#include "simd_lanes.hpp"
#include "state/particles.hpp"

namespace dustdem {

class PackedParticles {
 public:
  PackedParticles() = default;
  PackedParticles(const PackedParticles&) {}
  PackedParticles& operator=(const PackedParticles&) { return *this; }
  PackedParticles(PackedParticles&&) = default;
  PackedParticles& operator=(PackedParticles&&) = default;

  const double* data() const { return data_.get(); }

  void pack(const Particles& p, const Domain& dom) {
    const auto n = static_cast<std::int64_t>(p.size());
    reserve(static_cast<std::size_t>(n));
    double* __restrict out = data_.get();
    const double* const fields[lanes::kPackedFields] = {p.x.data(),  p.y.data(),  p.z.data(),  p.vx.data(), p.vy.data(),
                                                        p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data(), p.qw.data(),
                                                        p.qx.data(), p.qy.data(), p.qz.data()};
#pragma omp parallel for schedule(static) if (dom.parallel(n))
    for (std::int64_t k = 0; k < n; ++k)
      for (int f = 0; f < lanes::kPackedFields; ++f) out[k * lanes::kPackedStride + f] = fields[f][k];
  }

 private:
  void reserve(std::size_t n) {
    if (n <= capacity_ && data_) return;
    const std::size_t bytes = (n + 1) * lanes::kPackedStride * sizeof(double);  // a multiple of 64
    auto* d = static_cast<double*>(std::aligned_alloc(64, bytes));
    if (!d) throw std::bad_alloc();
    data_.reset(d);
    capacity_ = n;
    for (std::size_t k = 0; k < (n + 1) * lanes::kPackedStride; ++k) d[k] = 0;  // the padding too
  }
  struct Free {
    void operator()(double* d) const { std::free(d); }
  };
  std::unique_ptr<double[], Free> data_;
  std::size_t capacity_ = 0;
};

}  // namespace dustdem
