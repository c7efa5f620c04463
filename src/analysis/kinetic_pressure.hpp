#pragma once
// Kinetic pressure of a particle state in the shrinking box (MODEL §7 and the README's
// "Kinetic pressure"): from box-frame velocities, and from the velocities relative to the mean
// flow, the per-axis least-squares linear field u_c = α_c x_c + β_c (α = L̇/L where the network
// deforms with the box, ≈ 0 where an unpercolated aggregate does not). Two passes over the
// particles; the engine's one-pass block sums are checked against it.
#include <vector>

namespace dustdem::analysis {

struct KineticPressure {
  double box = 0;       // (2/3V) Σ ½ m |v|²  [Pa]
  double peculiar = 0;  // (2/3V) Σ ½ m |v − u(x)|²  [Pa]
  double slope[3] = {0, 0, 0};  // fitted α_c [1/s]
};

// position, velocity: [N,3] flat; m: particle mass [kg]; volume [m³].
KineticPressure kinetic_pressure(const std::vector<double>& position, const std::vector<double>& velocity, double m, double volume);

}  // namespace dustdem::analysis
