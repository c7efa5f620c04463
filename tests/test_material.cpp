// MODEL §1 table and the [A24] printed values (§10.1).
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/material.hpp"

using namespace dustdem;

namespace {
// True when a and b agree to `digits` significant digits (relative 0.5·10^{1−digits}).
bool sig(double a, double b, int digits = 4) { return std::fabs(a - b) <= 0.5 * std::pow(10.0, 1 - digits) * std::fabs(b); }
}  // namespace

TEST_CASE("ice: MODEL §1 derived quantities to 4 significant digits") {
  const Material m = Material::from(Material::preset("ice"));
  CHECK(sig(m.R, 5.000e-8));
  CHECK(sig(m.E_star, 3.733e9));
  CHECK(sig(m.G, 2.800e9));
  CHECK(sig(m.G_star, 8.000e8));
  CHECK(sig(m.a0, 1.237e-8));
  CHECK(sig(m.delta0, 1.020e-9));
  CHECK(sig(m.delta_c, 8.422e-10));
  CHECK(sig(m.Fc, 4.712e-8));
  CHECK(sig(m.m, 4.189e-18));
  CHECK(sig(m.I, 1.676e-32));
  CHECK(sig(m.tc, 1.937e-10));
  CHECK(sig(m.c0, 1.005));
  CHECK(sig(m.k_r, 3.770));
  CHECK(sig(m.k_s, 79.18));
  CHECK(sig(m.k_t, 1.414e-14));
  CHECK(sig(m.zeta_crit, 4.307e-10));
  CHECK(sig(m.phi_crit, 1.989e-2));
  CHECK(sig(m.E_roll, 2.369e-16));
  CHECK(sig(m.k_r * m.xi_crit, 3.016e-9));             // rolling friction force
  CHECK(sig(m.k_r * m.R * m.xi_crit, 1.508e-16));      // critical rolling torque
  CHECK(sig(m.k_s * m.zeta_crit, 3.410e-8));           // critical sliding force
  CHECK(sig(m.k_t * m.phi_crit, 2.812e-16));           // critical twisting torque
  CHECK(sig(m.Fc * m.delta_c, 3.969e-17));             // energy unit
  CHECK(sig(6.0 * m.Fc / (5.0 * m.delta0), 55.42));    // k_N at x = 1
}

TEST_CASE("glass: MODEL §1 derived quantities to 4 significant digits") {
  const Material m = Material::from(Material::preset("glass"));
  CHECK(sig(m.E_star, 2.780e10));
  CHECK(sig(m.G, 2.308e10));
  CHECK(sig(m.G_star, 6.305e9));
  CHECK(sig(m.a0, 3.705e-9));
  CHECK(sig(m.delta0, 9.150e-11));
  CHECK(sig(m.delta_c, 7.553e-11));
  CHECK(sig(m.Fc, 9.425e-9));
  CHECK(sig(m.m, 1.110e-17));
  CHECK(sig(m.I, 4.440e-32));
  CHECK(sig(m.tc, 2.111e-10));
  CHECK(sig(m.c0, 1.00046, 6));
  CHECK(sig(m.k_r, 0.7540));
  CHECK(sig(m.k_s, 186.9));
  CHECK(sig(m.k_t, 3.129e-15));
  CHECK(sig(m.zeta_crit, 1.349e-10));
  CHECK(sig(m.E_roll, 4.737e-17));
  CHECK(sig(m.k_s * m.zeta_crit, 2.520e-8));
}

TEST_CASE("[A24] printed values (MODEL §10.1)") {
  const Material m = Material::from(Material::preset("ice"));
  CHECK(sig(m.a0, 12.4e-9, 3));
  CHECK(sig(m.delta0, 1.0203e-9, 5));
  CHECK(sig(m.Fc, 4.712e-8, 4));
  CHECK(std::floor(m.tc * 1e12) / 1e12 == doctest::Approx(1.93e-10).epsilon(1e-12));  // "1.93e-10 s" truncated
  CHECK(sig(m.m, 4.2e-18, 2));
  CHECK(sig(m.c0, 1.005, 4));
  CHECK(sig(m.c0, 1.00513, 6));
}

TEST_CASE("twisting conventions and the exact t_c (MODEL §1, §4.6)") {
  MaterialInputs in = Material::preset("ice");
  in.twist = TwistConvention::ReducedShear;
  CHECK(sig(Material::from(in).k_t, 8.078e-15));
  in.twist = TwistConvention::FullShear;
  CHECK(sig(Material::from(in).k_t, 2.827e-14));
  in.time_unit = TimeUnitFormula::Exact;
  CHECK(sig(Material::from(in).tc, 1.935e-10));
  CHECK(twist_convention_from("reduced-shear") == TwistConvention::ReducedShear);
  CHECK_THROWS_AS(twist_convention_from("sideways"), std::invalid_argument);
}

TEST_CASE("non-physical inputs are refused with the field named") {
  CHECK_THROWS_AS(Material::preset("unobtainium"), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.0, -1.0, nan}) {
    MaterialInputs in = Material::preset("ice");
    in.young = bad;
    CHECK_THROWS_WITH_AS(Material::from(in), doctest::Contains("Young"), std::invalid_argument);
    in = Material::preset("ice");
    in.radius = bad;
    CHECK_THROWS_WITH_AS(Material::from(in), doctest::Contains("radius"), std::invalid_argument);
  }
  for (double nu : {0.5, -1.0, 0.7, nan}) {
    MaterialInputs in = Material::preset("ice");
    in.poisson = nu;
    CHECK_THROWS_WITH_AS(Material::from(in), doctest::Contains("Poisson"), std::invalid_argument);
  }
}
