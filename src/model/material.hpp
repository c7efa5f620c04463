#pragma once
// Material constants and every derived quantity of MODEL §1, computed once and immutable.
#include <string>

#include "tangential.hpp"

namespace dustdem {

// MODEL §4.6: the twisting-spring convention (sources disagree).
enum class TwistConvention { HalfShear, ReducedShear, FullShear };
// MODEL §1 notes on t_c: the 0.95 form (default) or the exact sqrt(m* δ_c/F_c).
enum class TimeUnitFormula { Rounded095, Exact };

struct MaterialInputs {
  std::string name = "custom";
  double radius = 0;           // r1 [m]
  double surface_energy = 0;   // γ [J/m²]
  double young = 0;            // E [Pa]
  double poisson = 0;          // ν
  double density = 0;          // ρ [kg/m³]
  double xi_crit = 8.0e-10;    // critical rolling displacement [m]
  TwistConvention twist = TwistConvention::HalfShear;
  TimeUnitFormula time_unit = TimeUnitFormula::Rounded095;
};

struct Material {
  MaterialInputs in;
  double r1, R, E_star, G, G_star, a0, delta0, delta_c, Fc, tc, m, I, c0;
  double k_r, k_s, k_t, xi_crit, zeta_crit, phi_crit, E_roll;

  // Throws std::invalid_argument naming the field and value for non-physical inputs.
  static Material from(const MaterialInputs& in);
  // Presets "ice" and "glass" (MODEL §1); throws std::invalid_argument for other names.
  static MaterialInputs preset(const std::string& name);

  tangential::Params tangential_params() const {
    return {r1, R, k_r, k_s, k_t, xi_crit, zeta_crit, phi_crit};
  }
};

std::string to_string(TwistConvention c);
TwistConvention twist_convention_from(const std::string& s);

}  // namespace dustdem
