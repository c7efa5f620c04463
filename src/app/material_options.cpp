#include "app/material_options.hpp"

#include <stdexcept>

namespace dustdem::app {

void MaterialOptions::add_to(CLI::App& cmd, bool name_positional) {
  if (name_positional)
    cmd.add_option("name", name, "material preset: ice, glass, or custom (then give every property)");
  else
    cmd.add_option("--material", name, "material preset: ice, glass, or custom");
  cmd.add_option("--gamma", gamma, "surface energy per surface [J/m^2]");
  cmd.add_option("--young", young, "Young's modulus [Pa]");
  cmd.add_option("--poisson", poisson, "Poisson ratio, in (-1, 0.5)");
  cmd.add_option("--density", density, "material density [kg/m^3]");
  cmd.add_option("--radius", radius, "monomer radius r1 [m]");
  cmd.add_option("--xi-crit", xi_crit, "critical rolling displacement [m] (default 8e-10)");
  cmd.add_option("--twist-convention", twist, "k_t convention (MODEL §4.6): half-shear, reduced-shear, full-shear");
  cmd.add_flag("--exact-tc", exact_tc, "t_c = sqrt(m* delta_c/F_c) instead of the 0.95 form (MODEL §1)");
}

Material MaterialOptions::resolve() const {
  MaterialInputs in;
  if (name == "custom") {
    in.name = "custom";
    const auto need = [](const std::optional<double>& v, const char* opt) {
      if (!v) throw std::invalid_argument(std::string("material: custom material needs ") + opt);
      return *v;
    };
    in.surface_energy = need(gamma, "--gamma");
    in.young = need(young, "--young");
    in.poisson = need(poisson, "--poisson");
    in.density = need(density, "--density");
    in.radius = need(radius, "--radius");
  } else {
    in = Material::preset(name);
    if (gamma) in.surface_energy = *gamma;
    if (young) in.young = *young;
    if (poisson) in.poisson = *poisson;
    if (density) in.density = *density;
    if (radius) in.radius = *radius;
  }
  if (xi_crit) in.xi_crit = *xi_crit;
  in.twist = twist_convention_from(twist);
  in.time_unit = exact_tc ? TimeUnitFormula::Exact : TimeUnitFormula::Rounded095;
  return Material::from(in);
}

}  // namespace dustdem::app
