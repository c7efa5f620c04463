#pragma once
// Kinetic pressure of a particle state in the shrinking box (PHYSICS §7 and the README's
// "Kinetic pressure"): from box-frame velocities, and from the velocities relative to the mean
// flow u(x) = a x + ū of the box (a = L̇/L), with ū such that the relative velocities sum to zero.
// Two passes over the particles; the engine's one-pass block sums are checked against it.
#include <vector>

namespace dustdem::analysis {

struct KineticPressure {
  double box = 0;       // (2/3V) Σ ½ m |v|²  [Pa]
  double peculiar = 0;  // (2/3V) Σ ½ m |v − a x − ū|²  [Pa]
};

// position, velocity: [N,3] flat; m: particle mass [kg]; a = L̇/L [1/s]; volume [m³].
KineticPressure kinetic_pressure(const std::vector<double>& position, const std::vector<double>& velocity, double m, double a,
                                 double volume);

}  // namespace dustdem::analysis
