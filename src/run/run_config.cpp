#include "run/run_config.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "util/json_reader.hpp"

namespace dustdem {

SimulationConfig RunConfig::simulation() const {
  SimulationConfig c;
  c.material = Material::from(material);
  c.dt_tc = dt_tc;
  c.kn = kn;
  c.cv = cv;
  c.skin_r1 = skin_r1;
  c.bonds_at_equilibrium = initial_bonds == "equilibrium";
  return c;
}

std::int64_t RunConfig::block_steps() const { return std::max<std::int64_t>(1, std::llround(average_window_tc / dt_tc)); }

namespace {
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
// An integer field: a finite whole number within T's range (a cast of 1e114 or NaN would be
// undefined behaviour, and 2.5 threads a silent truncation).
template <class T>
T integer(const mini_json::Value& obj, const std::string& key) {
  const double x = obj[key].num();
  if (!(std::isfinite(x) && x == std::floor(x) && x >= static_cast<double>(std::numeric_limits<T>::min()) &&
        x < static_cast<double>(std::numeric_limits<T>::max())))
    throw std::runtime_error(fmt::format("key '{}' = {} is not an integer in [{}, {}]", key, x, std::numeric_limits<T>::min(),
                                         std::numeric_limits<T>::max()));
  return static_cast<T>(x);
}
}  // namespace

std::string RunConfig::to_json() const {
  const Material m = Material::from(material);
  std::string phis;
  for (std::size_t k = 0; k < snapshot_phi.size(); ++k) phis += fmt::format("{}{:.17g}", k ? ", " : "", snapshot_phi[k]);
  return fmt::format(
      "{{\n  \"program_version\": {},\n  \"aggregate\": {},\n  \"run_dir\": {},\n  \"n\": {},\n  \"seed\": {},\n"
      "  \"material\": {{\"name\": {}, \"radius\": {:.17g}, \"gamma\": {:.17g}, \"young\": {:.17g}, \"poisson\": {:.17g}, "
      "\"density\": {:.17g}, \"xi_crit\": {:.17g}, \"twist_convention\": {}, \"exact_tc\": {}}},\n"
      "  \"derived\": {{\"tc\": {:.17g}, \"Fc\": {:.17g}, \"delta0\": {:.17g}, \"a0\": {:.17g}, \"m\": {:.17g}, \"c0\": {:.17g}, "
      "\"k_r\": {:.17g}, \"k_s\": {:.17g}, \"k_t\": {:.17g}}},\n"
      "  \"initial_bonds\": {},\n  \"dt_tc\": {:.17g},\n  \"kn\": {:.17g},\n  \"cv\": {:.17g},\n  \"phi_stop\": {:.17g},\n  \"skin_r1\": {:.17g},\n"
      "  \"average_window_tc\": {:.17g},\n  \"sample_every\": {},\n  \"snapshot_phi\": [{}],\n"
      "  \"checkpoint_minutes\": {:.17g},\n  \"progress_seconds\": {:.17g},\n  \"threads\": {},\n  \"max_steps\": {}\n}}\n",
      quoted(program_version), quoted(aggregate), quoted(run_dir), n, seed, quoted(material.name), material.radius,
      material.surface_energy, material.young, material.poisson, material.density, material.xi_crit,
      quoted(to_string(material.twist)), material.time_unit == TimeUnitFormula::Exact ? "true" : "false", m.tc, m.Fc, m.delta0,
      m.a0, m.m, m.c0, m.k_r, m.k_s, m.k_t, quoted(initial_bonds), dt_tc, kn, cv, phi_stop, skin_r1, average_window_tc, sample_every, phis,
      checkpoint_minutes, progress_seconds, threads, max_steps);
}

RunConfig RunConfig::from_json(const std::string& text, const std::string& where) {
  try {
    const auto v = mini_json::Parser(text).parse();
    RunConfig c;
    c.program_version = v["program_version"].string;
    c.aggregate = v["aggregate"].string;
    c.run_dir = v["run_dir"].string;
    c.n = integer<std::int64_t>(v, "n");
    c.seed = integer<std::uint64_t>(v, "seed");
    const auto& m = v["material"];
    c.material.name = m["name"].string;
    c.material.radius = m["radius"].num();
    c.material.surface_energy = m["gamma"].num();
    c.material.young = m["young"].num();
    c.material.poisson = m["poisson"].num();
    c.material.density = m["density"].num();
    c.material.xi_crit = m["xi_crit"].num();
    c.material.twist = twist_convention_from(m["twist_convention"].string);
    c.material.time_unit = m["exact_tc"].boolean ? TimeUnitFormula::Exact : TimeUnitFormula::Rounded095;
    // Absent from configurations written before the option existed: those started touching.
    c.initial_bonds = v.object.count("initial_bonds") ? v["initial_bonds"].string : "touching";
    if (c.initial_bonds != "touching" && c.initial_bonds != "equilibrium")
      throw std::runtime_error("initial_bonds must be \"touching\" or \"equilibrium\", got \"" + c.initial_bonds + "\"");
    c.dt_tc = v["dt_tc"].num();
    c.kn = v["kn"].num();
    c.cv = v["cv"].num();
    c.phi_stop = v["phi_stop"].num();
    c.skin_r1 = v["skin_r1"].num();
    c.average_window_tc = v["average_window_tc"].num();
    c.sample_every = integer<std::int64_t>(v, "sample_every");
    c.snapshot_phi.clear();
    for (std::size_t k = 0; k < v["snapshot_phi"].size(); ++k) c.snapshot_phi.push_back(v["snapshot_phi"][k].num());
    c.checkpoint_minutes = v["checkpoint_minutes"].num();
    c.progress_seconds = v["progress_seconds"].num();
    c.threads = integer<int>(v, "threads");
    c.max_steps = integer<std::int64_t>(v, "max_steps");
    return c;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: malformed run configuration: {}", where, e.what()));
  }
}

}  // namespace dustdem
