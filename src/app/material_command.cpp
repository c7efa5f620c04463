#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "app/commands.hpp"
#include "app/material_options.hpp"
#include "jkr.hpp"

namespace dustdem::app {

namespace {

struct Row {
  const char* key;
  double value;
  const char* unit;
  const char* meaning;
};

std::vector<Row> derived_rows(const Material& m) {
  return {
      {"r1", m.r1, "m", "monomer radius"},
      {"R", m.R, "m", "reduced radius"},
      {"E_star", m.E_star, "Pa", "reduced Young's modulus"},
      {"G", m.G, "Pa", "shear modulus"},
      {"G_star", m.G_star, "Pa", "reduced shear modulus"},
      {"a0", m.a0, "m", "equilibrium contact radius"},
      {"delta0", m.delta0, "m", "equilibrium compression"},
      {"delta_c", m.delta_c, "m", "critical pull-out length"},
      {"Fc", m.Fc, "N", "pull-off force"},
      {"tc", m.tc, "s", "time unit"},
      {"m", m.m, "kg", "monomer mass"},
      {"I", m.I, "kg m^2", "moment of inertia"},
      {"c0", m.c0, "1", "2r1/(2r1 - delta0)"},
      {"k_r", m.k_r, "N/m", "rolling spring constant"},
      {"k_s", m.k_s, "N/m", "sliding spring constant"},
      {"k_t", m.k_t, "N m/rad", "twisting spring constant"},
      {"xi_crit", m.xi_crit, "m", "critical rolling displacement"},
      {"zeta_crit", m.zeta_crit, "m", "critical sliding displacement"},
      {"phi_crit", m.phi_crit, "rad", "critical twisting angle"},
      {"E_roll", m.E_roll, "J", "rolling energy (90 degrees)"},
      {"E_break", (jkr::potential_of_y(jkr::y_break) - jkr::potential_of_y(1.0)) * m.Fc * m.delta0, "J",
       "contact-breaking energy from equilibrium"},
  };
}

}  // namespace

void add_material_command(CLI::App& app) {
  auto opts = std::make_shared<MaterialOptions>();
  auto json = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("material", "print the derived constants of a material (MODEL §1)");
  opts->add_to(*cmd, /*name_positional=*/true);
  cmd->add_flag("--json", *json, "print one JSON object (SI values)");
  cmd->callback([opts, json] {
    const Material m = opts->resolve();
    const auto rows = derived_rows(m);
    if (*json) {
      std::string out = fmt::format("{{\"name\": \"{}\", \"twist_convention\": \"{}\"", m.in.name, to_string(m.in.twist));
      for (const auto& r : rows) out += fmt::format(", \"{}\": {:.17g}", r.key, r.value);
      std::puts((out + "}").c_str());
      return;
    }
    std::puts(fmt::format("material {} (k_t convention {})", m.in.name, to_string(m.in.twist)).c_str());
    for (const auto& r : rows)
      std::puts(fmt::format("  {:<10} {:>14.6e} {:<8} {}", r.key, r.value, r.unit, r.meaning).c_str());
  });
}

void add_check_kernels_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("check-kernels", "compare the JKR y(x) table with the closed form");
  cmd->callback([] {
    const jkr::YTable table;
    double worst = 0, worst_x = 0;
    const int samples = 1'000'000;
    for (int k = 0; k <= samples; ++k) {
      const double x = jkr::x_break + (table.x_max() - jkr::x_break) * k / samples;
      const double err = std::fabs(table.z(x) - jkr::z_closed_form(x));
      if (err > worst) { worst = err; worst_x = x; }
    }
    std::puts(fmt::format("JKR table ({} intervals, x in [{:.6f}, {}]): max |z_table - z_closed| = {:.3e} at x = {:.6f} ({})",
                          table.intervals(), jkr::x_break, table.x_max(), worst, worst_x,
                          worst <= 1e-10 ? "ok" : "FAILED").c_str());
    if (worst > 1e-10) throw std::runtime_error("check-kernels: JKR table error above 1e-10");
  });
}

}  // namespace dustdem::app
