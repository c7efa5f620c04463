#pragma once
// JKR normal force with hysteresis, MODEL §2, in the dimensionless variables
//   x = δ/δ0 (compression), y = (a/a0)^{1/2} (contact radius), z = F/F_c (force, + repulsive).
// Geometry x = 3y⁴ − 2y, force z = 4(y⁶ − y³), potential U_N = F_c δ0 (4.8y¹⁰ − 8y⁷ + 2y⁴).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <vector>

namespace dustdem::jkr {

// MODEL §2: a contact exists down to x_break = −(9/16)^{1/3}, where y = 6^{-1/3}.
inline const double x_break = -std::cbrt(9.0 / 16.0);
// The same value as a compile-time constant, so vector loops need not load a global.
inline constexpr double x_break_value = -0.8254818122236567;
inline const double y_break = 1.0 / std::cbrt(6.0);

// Force from the contact-radius variable: z = 4(y⁶ − y³).
constexpr double z_of_y(double y) {
  const double y3 = y * y * y;
  return 4.0 * (y3 * y3 - y3);
}

// Potential energy in units of F_c δ0, zero at a = 0 (MODEL §2); dU/dδ = +F.
constexpr double potential_of_y(double y) {
  const double y2 = y * y, y4 = y2 * y2, y7 = y4 * y2 * y, y10 = y7 * y2 * y;
  return 4.8 * y10 - 8.0 * y7 + 2.0 * y4;
}

// Residual of the contact-geometry quartic, 3y⁴ − 2y − x.
constexpr double quartic_residual(double x, double y) { return 3.0 * y * y * y * y - 2.0 * y - x; }

// The exact closed form printed in [A24] Sect. 2 (MODEL §2): largest real root of 3y⁴−2y−x.
// Safeguard: for x > 2 the two terms of A cancel (relative loss ~ 4x^{3/2} ulps), so A = 2m is
// taken from the cancellation-free sinh form there; for x > 0 one Newton step polishes the
// root (the quartic's slope 12y³−2 ≥ 2.9 there, so the step only removes round-off).
inline double y_closed_form(double x) {
  double A;
  if (x <= 2.0) {
    const double alpha = std::cbrt(std::sqrt(std::fmax(16.0 * x * x * x + 9.0, 0.0)) + 3.0);
    A = std::cbrt(2.0) * alpha / 3.0 - std::cbrt(32.0) * x / (3.0 * alpha);
  } else {
    const double sx = std::sqrt(x);
    A = 2.0 * (2.0 * sx / 3.0) * std::sinh(std::asinh(3.0 / (4.0 * x * sx)) / 3.0);
  }
  const double sA = std::sqrt(std::fmax(A, 0.0));
  double y = 0.5 * std::sqrt(std::fmax(-A + 4.0 / (3.0 * sA), 0.0)) + 0.5 * sA;
  if (x > 0.0) y -= quartic_residual(x, y) / (12.0 * y * y * y - 2.0);
  return y;
}

inline double z_closed_form(double x) { return z_of_y(y_closed_form(x)); }

// Precomputed y(x) for the hot loop (MODEL §2, DESIGN "lessons": no roots per contact).
// y has a square-root singularity at x_break, so it is tabulated in s = sqrt(x − x_break),
// where it is smooth, and interpolated by cubic Hermite polynomials (values and exact slopes
// dy/ds at the nodes). Past x_max the closed form is used.
class YTable {
 public:
  explicit YTable(double x_max = 24.0, int intervals_per_unit_s = 512)
      : x_max_(x_max), inv_h_(intervals_per_unit_s) {
    const double s_max = std::sqrt(x_max - x_break);
    n_ = static_cast<std::size_t>(std::ceil(s_max * inv_h_));
    last_ = static_cast<int>(n_) - 1;
    const double h = 1.0 / inv_h_;
    for (auto& c : coef_) c.resize(n_);
    double y0 = y_break, d0 = slope(0.0, y_break);
    for (std::size_t k = 0; k < n_; ++k) {
      const double s1 = static_cast<double>(k + 1) * h;
      const double y1 = y_closed_form(s1 * s1 + x_break);
      const double d1 = slope(s1, y1);
      // Hermite cubic on t ∈ [0,1] as c0 + c1 t + c2 t² + c3 t³.
      coef_[0][k] = y0;
      coef_[1][k] = h * d0;
      coef_[2][k] = 3.0 * (y1 - y0) - h * (2.0 * d0 + d1);
      coef_[3][k] = 2.0 * (y0 - y1) + h * (d0 + d1);
      y0 = y1;
      d0 = d1;
    }
    // The same coefficients interval by interval (c0 c1 c2 c3 of interval k at 4k), 32-byte
    // aligned: the vector kernel loads one interval per lane with one 256-bit load.
    interleaved_.resize(n_);
    for (std::size_t k = 0; k < n_; ++k)
      for (int j = 0; j < 4; ++j) interleaved_[k].c[j] = coef_[j][k];
  }

  double x_max() const { return x_max_; }
  std::size_t intervals() const { return n_; }
  double inv_h() const { return inv_h_; }         // intervals per unit of s
  int last_interval() const { return last_; }

  // y(x) for x_break ≤ x (x below x_break is clamped to the breaking point).
  double y(double x) const {
    if (x > x_max_) return y_closed_form(x);
    return interpolate(coefficients(), inv_h_, last_, x);
  }
  double z(double x) const { return z_of_y(y(x)); }

  // z for a batch, vectorized; out-of-table entries are fixed up after the vector loop.
  void z_batch(const double* __restrict x, double* __restrict z, std::size_t count) const {
    const Coefficients c = coefficients();
    const double inv_h = inv_h_, x_max = x_max_;
    const int last = last_;
#pragma omp simd
    for (std::size_t i = 0; i < count; ++i) z[i] = z_of_y(interpolate(c, inv_h, last, x[i] < x_max ? x[i] : x_max));
    for (std::size_t i = 0; i < count; ++i)
      if (x[i] > x_max) z[i] = z_closed_form(x[i]);
  }

  struct Coefficients {
    const double* __restrict c0;
    const double* __restrict c1;
    const double* __restrict c2;
    const double* __restrict c3;
    const double* __restrict interleaved;  // c0 c1 c2 c3 of interval k at 4k, 32-byte aligned
  };
  Coefficients coefficients() const {
    return {coef_[0].data(), coef_[1].data(), coef_[2].data(), coef_[3].data(), reinterpret_cast<const double*>(interleaved_.data())};
  }

  // Hermite cubic of interval k at s = sqrt(x − x_break) (32-bit index: gathers vectorize).
  static double interpolate(const Coefficients& c, double inv_h, int last, double x) {
    // Ternaries, not fmax/fmin: GCC vectorizes these, not the NaN-aware library calls.
    const double u = x - x_break_value;
    const double s = std::sqrt(u > 0.0 ? u : 0.0) * inv_h;
    const int k0 = static_cast<int>(s);
    const int k = k0 < last ? k0 : last;
    const double t = s - k;
    return c.c0[k] + t * (c.c1[k] + t * (c.c2[k] + t * c.c3[k]));
  }

 private:
  // dy/ds = 2s / (12y³ − 2); at s = 0 the limit is sqrt(2 / x''(y_b)), x'' = 36y².
  static double slope(double s, double y) {
    if (s == 0.0) return std::sqrt(2.0 / (36.0 * y_break * y_break));
    return 2.0 * s / (12.0 * y * y * y - 2.0);
  }

  double x_max_;
  double inv_h_;
  std::size_t n_ = 0;
  int last_ = 0;
  std::vector<double> coef_[4];  // SoA: c_j[k] (a stride-4 layout defeats GCC's gathers)
  struct alignas(32) Interval {
    double c[4];
  };
  static_assert(sizeof(Interval) == 4 * sizeof(double) && alignof(Interval) == 32, "the intervals are read as one flat array");
  std::vector<Interval> interleaved_;  // the same, interval by interval (aligned: a copy stays aligned)
};

}  // namespace dustdem::jkr
