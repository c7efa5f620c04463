#include "model/material.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem {

namespace {

void require_positive(const char* field, double v) {
  if (!(std::isfinite(v) && v > 0.0))
    throw std::invalid_argument(fmt::format("material: {} must be a finite positive number, got {}", field, v));
}

}  // namespace

MaterialInputs Material::preset(const std::string& name) {
  MaterialInputs in;
  in.name = name;
  in.radius = 1.0e-7;
  if (name == "ice") {  // MODEL §1, ice
    in.surface_energy = 0.1;
    in.young = 7.0e9;
    in.poisson = 0.25;
    in.density = 1000.0;
  } else if (name == "glass") {  // MODEL §1, glass (ξ_crit 8 Å, open question O5)
    in.surface_energy = 0.02;
    in.young = 54.0e9;
    in.poisson = 0.17;
    in.density = 2650.0;
  } else {
    throw std::invalid_argument(fmt::format("material: unknown preset '{}' (known: ice, glass)", name));
  }
  return in;
}

Material Material::from(const MaterialInputs& in) {
  require_positive("radius", in.radius);
  require_positive("surface energy (gamma)", in.surface_energy);
  require_positive("Young's modulus", in.young);
  require_positive("density", in.density);
  require_positive("xi_crit", in.xi_crit);
  if (!(std::isfinite(in.poisson) && in.poisson > -1.0 && in.poisson < 0.5))
    throw std::invalid_argument(fmt::format("material: Poisson ratio must lie in (-1, 0.5), got {}", in.poisson));

  constexpr double pi = std::numbers::pi;
  Material mat;
  mat.in = in;
  const double r1 = in.radius, nu = in.poisson, gamma = in.surface_energy;
  mat.r1 = r1;
  mat.R = r1 / 2.0;                                    // r1 r2/(r1 + r2)
  mat.E_star = in.young / (2.0 * (1.0 - nu * nu));     // 1/E* = Σ (1−ν²)/E
  mat.G = in.young / (2.0 * (1.0 + nu));
  mat.G_star = mat.G / (2.0 * (2.0 - nu));             // 1/G* = Σ (2−ν)/G
  mat.a0 = std::cbrt(9.0 * pi * gamma * mat.R * mat.R / mat.E_star);
  mat.delta0 = mat.a0 * mat.a0 / (3.0 * mat.R);
  mat.delta_c = mat.a0 * mat.a0 / (2.0 * std::cbrt(6.0) * mat.R);
  mat.Fc = 3.0 * pi * gamma * mat.R;
  mat.m = 4.0 * pi / 3.0 * in.density * r1 * r1 * r1;
  mat.I = 0.4 * mat.m * r1 * r1;
  if (in.time_unit == TimeUnitFormula::Rounded095)
    mat.tc = 0.95 * std::sqrt(in.density) * std::pow(r1, 7.0 / 6.0) * std::pow(gamma, -1.0 / 6.0) *
             std::pow(mat.E_star, -1.0 / 3.0);
  else
    mat.tc = std::sqrt(0.5 * mat.m * mat.delta_c / mat.Fc);
  mat.c0 = 2.0 * r1 / (2.0 * r1 - mat.delta0);
  mat.k_r = 4.0 * mat.Fc / mat.R;                      // = 12πγ
  mat.k_s = 8.0 * mat.a0 * mat.G_star;
  const double a03 = mat.a0 * mat.a0 * mat.a0;
  switch (in.twist) {                                  // MODEL §4.6
    case TwistConvention::HalfShear: mat.k_t = 16.0 / 3.0 * (mat.G / 2.0) * a03; break;
    case TwistConvention::ReducedShear: mat.k_t = 16.0 / 3.0 * mat.G_star * a03; break;
    case TwistConvention::FullShear: mat.k_t = 16.0 / 3.0 * mat.G * a03; break;
  }
  mat.xi_crit = in.xi_crit;
  mat.zeta_crit = (2.0 - nu) * mat.a0 / (16.0 * pi);
  mat.phi_crit = 1.0 / (16.0 * pi);
  mat.E_roll = 6.0 * pi * pi * gamma * mat.R * in.xi_crit;
  return mat;
}

std::string to_string(TwistConvention c) {
  switch (c) {
    case TwistConvention::HalfShear: return "half-shear";
    case TwistConvention::ReducedShear: return "reduced-shear";
    case TwistConvention::FullShear: return "full-shear";
  }
  return "?";
}

TwistConvention twist_convention_from(const std::string& s) {
  if (s == "half-shear") return TwistConvention::HalfShear;
  if (s == "reduced-shear") return TwistConvention::ReducedShear;
  if (s == "full-shear") return TwistConvention::FullShear;
  throw std::invalid_argument(fmt::format(
      "material: unknown twisting convention '{}' (half-shear, reduced-shear, full-shear)", s));
}

}  // namespace dustdem
