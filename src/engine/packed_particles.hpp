#pragma once
// The particle fields the contact detection and the contact pass read, packed per particle into the record of
// kernels/simd_lanes.hpp (position, velocity, angular velocity, orientation; 128 bytes,
// 64-byte aligned). Rewritten from the SoA arrays once a step, after the neighbour update: the SoA stays the one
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
  // Particles in the last pack (0 before the first): the readers check it against p.size().
  std::size_t size() const { return packed_; }

  void pack(const Particles& p, const Domain& dom) {
    const auto n = static_cast<std::int64_t>(p.size());
    reserve(static_cast<std::size_t>(n));
    packed_ = static_cast<std::size_t>(n);
    double* __restrict out = data_.get();
    const double* __restrict x = p.x.data();
    const double* __restrict y = p.y.data();
    const double* __restrict z = p.z.data();
    const double* __restrict vx = p.vx.data();
    const double* __restrict vy = p.vy.data();
    const double* __restrict vz = p.vz.data();
    const double* __restrict wx = p.wx.data();
    const double* __restrict wy = p.wy.data();
    const double* __restrict wz = p.wz.data();
    const double* __restrict qw = p.qw.data();
    const double* __restrict qx = p.qx.data();
    const double* __restrict qy = p.qy.data();
    const double* __restrict qz = p.qz.data();
    // A stream over 13 arrays into 2 MB of records at 2^14, paid back by the vector pass's
    // contiguous loads. With AVX-512, 8 particles at a time: 13 vector loads, two 8×8
    // transposes and 16 stores of whole 64-byte lines, instead of 104 single-double stores
    // (what bounds the scalar loop where the state fits in L2). A copy either way: the
    // records are the same bit for bit.
    std::int64_t scalar_from = 0;
#if defined(__AVX512F__)
    static_assert(lanes::kPx == 0 && lanes::kWy == 7 && lanes::kWz == 8 && lanes::kQz == 12 && lanes::kPackedStride == 16,
                  "the transposed pack assumes this record layout");
    scalar_from = n - n % 8;
#pragma omp parallel for schedule(static) if (dom.parallel(n))
    for (std::int64_t k = 0; k < scalar_from; k += 8) {
      const __m512d zero = _mm512_setzero_pd();
      __m512d lo[8] = {_mm512_loadu_pd(x + k),  _mm512_loadu_pd(y + k),  _mm512_loadu_pd(z + k),  _mm512_loadu_pd(vx + k),
                       _mm512_loadu_pd(vy + k), _mm512_loadu_pd(vz + k), _mm512_loadu_pd(wx + k), _mm512_loadu_pd(wy + k)};
      __m512d hi[8] = {_mm512_loadu_pd(wz + k), _mm512_loadu_pd(qw + k), _mm512_loadu_pd(qx + k), _mm512_loadu_pd(qy + k),
                       _mm512_loadu_pd(qz + k), zero, zero, zero};
      lanes::transpose8(lo);
      lanes::transpose8(hi);
      for (int i = 0; i < 8; ++i) {
        double* r = out + (k + i) * lanes::kPackedStride;
        _mm512_store_pd(r, lo[i]);
        _mm512_store_pd(r + 8, hi[i]);
      }
    }
#endif
    // The tail of fewer than 8 with AVX-512; every particle in a build without it.
#pragma omp parallel for schedule(static) if (dom.parallel(n - scalar_from))
    for (std::int64_t k = scalar_from; k < n; ++k) {
      double* __restrict r = out + k * lanes::kPackedStride;
      r[lanes::kPx] = x[k]; r[lanes::kPy] = y[k]; r[lanes::kPz] = z[k];
      r[lanes::kVx] = vx[k]; r[lanes::kVy] = vy[k]; r[lanes::kVz] = vz[k];
      r[lanes::kWx] = wx[k]; r[lanes::kWy] = wy[k]; r[lanes::kWz] = wz[k];
      r[lanes::kQw] = qw[k]; r[lanes::kQx] = qx[k]; r[lanes::kQy] = qy[k]; r[lanes::kQz] = qz[k];
    }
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
  std::size_t capacity_ = 0, packed_ = 0;
};

}  // namespace dustdem
