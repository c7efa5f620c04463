#include "run/run_config.hpp"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "util/json_reader.hpp"
#include "util/json_writer.hpp"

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
      json_string(program_version), json_string(aggregate), json_string(run_dir), n, seed, json_string(material.name), material.radius,
      material.surface_energy, material.young, material.poisson, material.density, material.xi_crit,
      json_string(to_string(material.twist)), material.time_unit == TimeUnitFormula::Exact ? "true" : "false", m.tc, m.Fc, m.delta0,
      m.a0, m.m, m.c0, m.k_r, m.k_s, m.k_t, json_string(initial_bonds), dt_tc, kn, cv, phi_stop, skin_r1, average_window_tc, sample_every, phis,
      checkpoint_minutes, progress_seconds, threads, max_steps);
}

namespace {

// Bounds beyond which an option is a typo rather than a choice (README, "compress options").
constexpr double kMinDt = 1e-6;                   // t_c: below it a run needs > 1e5 times the default's steps
constexpr double kMaxCv = 1e-2;                   // the box edge would shrink by > 0.2 % a step at dt = 0.1
constexpr double kMaxBlockSteps = 1e9;            // steps per averaging block (a whole paper run is ~1e8)

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// Three decimals, as the snapshot file names have them (phi_0.100.h5).
std::string snapshot_name(double phi) { return fmt::format("phi_{:.3f}.h5", phi); }

}  // namespace

void RunConfig::validate() const {
  // Written as !(x > a) so that NaN, which fails every comparison, is refused too.
  require(!run_dir.empty(), "-o/--output must name a run directory, got an empty string");
  require(std::isfinite(phi_stop) && phi_stop > 0 && phi_stop < kPhiMax,
          fmt::format("--phi-stop must lie in (0, {:g}) (below the densest packing of equal spheres), got {:g}", kPhiMax, phi_stop));
  require(std::isfinite(cv) && cv > 0 && cv <= kMaxCv, fmt::format("--cv must be positive and at most {:g}, got {:g}", kMaxCv, cv));
  require(std::isfinite(kn) && kn >= 0, fmt::format("--kn must be a finite number >= 0, got {:g}", kn));
  require(std::isfinite(dt_tc) && dt_tc >= kMinDt, fmt::format("--dt must be at least {:g} (t_c), got {:g}", kMinDt, dt_tc));
  require(std::isfinite(skin_r1) && skin_r1 > 0 && skin_r1 < 2, fmt::format("--skin must lie in (0, 2) (r1), got {:g}", skin_r1));
  require(std::isfinite(average_window_tc) && average_window_tc > 0,
          fmt::format("--average-window must be a positive number (t_c), got {:g}", average_window_tc));
  const double steps_per_block = average_window_tc / dt_tc;
  require(steps_per_block >= 1, fmt::format("--average-window {:g} t_c is shorter than one step (--dt {:g} t_c)", average_window_tc, dt_tc));
  require(steps_per_block <= kMaxBlockSteps, fmt::format("--average-window {:g} t_c is {:g} steps of --dt {:g} t_c, above the limit of {:g} "
                                                         "steps per block", average_window_tc, steps_per_block, dt_tc, kMaxBlockSteps));
  require(sample_every >= 1 && sample_every <= 10, fmt::format("--sample-every must lie in [1, 10], got {}", sample_every));
  require(sample_every <= block_steps(),
          fmt::format("--sample-every {} is longer than the averaging block of {} steps", sample_every, block_steps()));
  require(std::isfinite(checkpoint_minutes) && checkpoint_minutes > 0,
          fmt::format("--checkpoint-minutes must be a positive number, got {:g}", checkpoint_minutes));
  require(std::isfinite(progress_seconds) && progress_seconds > 0,
          fmt::format("--progress-seconds must be a positive number, got {:g}", progress_seconds));
  require(threads >= 0, fmt::format("--threads must be >= 0, got {}", threads));
  require(max_steps >= 0, fmt::format("--max-steps must be >= 0, got {}", max_steps));
  require(initial_bonds == "touching" || initial_bonds == "equilibrium",
          fmt::format("--initial-bonds must be touching or equilibrium, got {}", initial_bonds));
  for (std::size_t k = 0; k < snapshot_phi.size(); ++k) {
    const double p = snapshot_phi[k];
    require(std::isfinite(p) && p > 0 && p < kPhiMax, fmt::format("--snapshot-phi entries must lie in (0, {:g}), got {:g}", kPhiMax, p));
    if (k == 0) continue;
    const double q = snapshot_phi[k - 1];
    require(q < p, fmt::format("--snapshot-phi must be increasing, got {:g} after {:g}", p, q));
    require(snapshot_name(q) != snapshot_name(p),
            fmt::format("--snapshot-phi {:g} and {:g} would both be written as {}", q, p, snapshot_name(p)));
  }
}

void RunConfig::apply_start(double phi0) {
  require(phi_stop > phi0, fmt::format("--phi-stop {:g} is not above the starting filling factor {:.6g} of {}", phi_stop, phi0, aggregate));
  // The default list, or what is left of it after this filter (a run started again from its
  // config.json): the marks at or below φ0 dropped, the rest kept for a later --phi-stop.
  const std::vector<double> defaults = default_snapshot_phi();
  if (snapshot_phi.size() <= defaults.size() && std::equal(snapshot_phi.rbegin(), snapshot_phi.rend(), defaults.rbegin())) {
    std::erase_if(snapshot_phi, [&](double p) { return p <= phi0; });
    return;
  }
  for (const double p : snapshot_phi) {
    require(p > phi0, fmt::format("--snapshot-phi {:g} is not above the starting filling factor {:.6g} of {}", p, phi0, aggregate));
    require(p <= phi_stop, fmt::format("--snapshot-phi {:g} is above --phi-stop {:g}, so it would never be written", p, phi_stop));
  }
}

std::vector<double> parse_phi_list(const std::string& text) {
  std::vector<double> out;
  if (text.find_first_not_of(" \t") == std::string::npos) return out;  // "": no snapshots
  for (std::size_t a = 0;;) {
    const std::size_t comma = text.find(',', a);
    std::string field = text.substr(a, comma == std::string::npos ? std::string::npos : comma - a);
    field.erase(0, field.find_first_not_of(" \t"));
    field.erase(field.find_last_not_of(" \t") + 1);
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size())
      throw std::invalid_argument(fmt::format("--snapshot-phi: '{}' is not a number (in '{}')", field, text));
    out.push_back(v);
    if (comma == std::string::npos) break;
    a = comma + 1;
  }
  // NaN would break the sort's ordering; validate() refuses it wherever it stands.
  if (std::all_of(out.begin(), out.end(), [](double v) { return std::isfinite(v); })) {
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  return out;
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
