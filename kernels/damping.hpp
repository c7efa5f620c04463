#pragma once
// Normal damping, MODEL §3: F_D = −k_n (m/t_c) v_n with v_n = (v_i − v_j − s L̇)·n_c
// (v_n > 0: separating). Same sign convention as the JKR force (+ repulsive, along n_c on i).

namespace dustdem::damping {

// coefficient = k_n m / t_c  [kg/s], precomputed once.
constexpr double normal_force(double coefficient, double v_normal) { return -coefficient * v_normal; }

}  // namespace dustdem::damping
