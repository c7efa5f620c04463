#include "analysis/analyze_run.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "analysis/force_statistics.hpp"
#include "analysis/kinetic_pressure.hpp"
#include "analysis/snapshot_structure.hpp"
#include "analysis/timeseries_table.hpp"
#include "io/atomic_write.hpp"
#include "io/run_lock.hpp"
#include "io/posix_file.hpp"
#include "io/snapshot_file.hpp"
#include "run/run_config.hpp"

namespace dustdem::analysis {

namespace fs = std::filesystem;

namespace {

// [A19] coordination law quoted by [A24] (MODEL §8.5).
double z_law(double phi) { return 2.0 + 9.38 * std::pow(phi, 1.62); }

void write_csv(const std::string& path, const std::string& header, const std::vector<std::vector<double>>& rows,
               std::vector<std::string>& written) {
  std::string text = header + "\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) text += fmt::format("{}{:.10g}", k ? "," : "", r[k]);
    text += "\n";
  }
  write_atomically(path, true, [&](const std::string& tmp) { write_text_file(tmp, text); });
  written.push_back(path);
}

// Reads the run's files and writes every analysis CSV into out.
void write_analysis(const fs::path& dir, const Material& m, const fs::path& out, AnalysisReport& rep) {

  // Time series: ⟨F⟩, g with both predictions, ⟨Z⟩ with the law, P and its parts, dissipation.
  if (fs::exists(dir / "timeseries.csv")) {
    const TimeSeriesTable t = read_timeseries_table((dir / "timeseries.csv").string(), rep.unfinished_last_row);
    std::vector<std::vector<double>> series, diss;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const double phi = t.at(r, "phi"), Z = t.at(r, "Z"), g = t.at(r, "g"), gp = t.at(r, "g_pred");
      series.push_back({phi, t.at(r, "t_tc"), Z, z_law(phi), t.at(r, "F_mean") / m.Fc, t.at(r, "F_mean_pos") / m.Fc, g, gp,
                        4 * m.c0 / (z_law(phi) * phi), g / gp, t.at(r, "P"), t.at(r, "P_jkr"), t.at(r, "P_damp"), t.at(r, "P_kin")});
      diss.push_back({phi, t.at(r, "W_damp"), t.at(r, "W_roll"), t.at(r, "W_slide"), t.at(r, "W_twist"), t.at(r, "W_break")});
    }
    write_csv((out / "series.csv").string(),
              "phi,t_tc,Z,Z_law,F_mean_Fc,F_mean_pos_Fc,g,g_pred,g_pred_law,g_over_g_pred,P,P_jkr,P_damp,P_kin", series, rep.files);
    write_csv((out / "dissipation.csv").string(), "phi,W_damp,W_roll,W_slide,W_twist,W_break", diss, rep.files);
    rep.series_rows = t.rows.size();
  }

  // Snapshots: force distributions and network statistics.
  std::vector<fs::path> snaps;
  if (fs::is_directory(dir / "snapshots"))
    for (const auto& e : fs::directory_iterator(dir / "snapshots"))
      if (e.path().extension() == ".h5" && e.path().filename().string().rfind("phi_", 0) == 0) snaps.push_back(e.path());
  std::sort(snaps.begin(), snaps.end());
  std::vector<std::vector<double>> stats;
  for (const auto& path : snaps) try {
    const SnapshotData s = read_snapshot(path.string());
    const std::string tag = path.stem().string();  // phi_0.100
    std::vector<double> all, pos;
    double sum_d = 0, sum_f = 0, sum_df = 0, virial = 0;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double f = s.F_jkr[k] / s.Fc;
      all.push_back(f);
      if (s.x[k] > 0) pos.push_back(f);
      sum_d += s.d[k]; sum_f += s.F_jkr[k]; sum_df += s.d[k] * s.F_jkr[k];
      virial += s.d[k] * (s.F_jkr[k] + s.F_damp[k]);  // MODEL §7, contact part
    }
    for (const auto& [set, forces] : {std::pair{"all", &all}, std::pair{"pos", &pos}}) {
      std::vector<std::vector<double>> cum;
      for (const auto& p : cumulative_distribution(*forces)) cum.push_back({p.F, p.below, p.at_or_below});
      write_csv((out / fmt::format("fcum_{}_{}.csv", set, tag)).string(), "F_Fc,f_cum_below,f_cum_at_or_below", cum, rep.files);
      for (double delta : {0.01, 0.001}) {
        std::vector<std::vector<double>> hist;
        for (const auto& b : differential_distribution(*forces, delta)) hist.push_back({b.centre, b.p, static_cast<double>(b.count)});
        write_csv((out / fmt::format("pdiff_{}_d{}_{}.csv", set, delta, tag)).string(), "F_Fc,p_diff,count", hist, rep.files);
      }
    }
    const ForceSummary sa = summarize(all, 1e-3), sp = summarize(pos, 1e-3);
    const double nc = static_cast<double>(s.x.size());
    // MODEL §8.5: relative d–F covariance, cov(d, F)/(d̄ ⟨F⟩).
    const double cov_rel = nc > 0 ? (sum_df / nc - (sum_d / nc) * (sum_f / nc)) / ((sum_d / nc) * (sum_f / nc)) : 0.0;
    // Kinetic pressure both ways (README "Kinetic pressure"), and the contact part for scale.
    const double V = s.L * s.L * s.L;
    const KineticPressure kin = kinetic_pressure(s.position, s.velocity, m.m, V);
    stats.push_back({s.phi, nc, 2 * nc / static_cast<double>(s.n), sa.mean, sp.mean, static_cast<double>(sp.n), sa.force_free_fraction,
                     sa.mean_bearing, sa.max_abs, dead_end_fraction(s.n, s.contact_ids), cov_rel, virial / (3 * V), kin.box,
                     kin.peculiar});
    // Fabric and shape (issue 15), appended to the same row.
    try {
      const auto structure = structure_csv_row(structure_measures(s.position, s.id, s.contact_ids, s.F_jkr, s.L), s.r1);
      stats.back().insert(stats.back().end(), structure.begin(), structure.end());
    } catch (const std::invalid_argument& e) {  // a contact naming no particle, or coincident centres
      throw std::runtime_error(fmt::format("{}: {}", path.string(), e.what()));
    }
  } catch (const std::invalid_argument& e) {  // a force histogram out of bounds
    throw std::runtime_error(fmt::format("{}: {}", path.string(), e.what()));
  }
  write_csv((out / "snapshot_stats.csv").string(),
            "phi,n_contacts,Z,F_mean_Fc,F_mean_pos_Fc,n_pos,force_free_fraction,F_mean_bearing_Fc,max_abs_F_Fc,dead_end_fraction,"
            "cov_dF_rel,P_contact,P_kin_box,P_kin," + structure_csv_columns(),
            stats, rep.files);
  rep.snapshots = snaps.size();
}

}  // namespace

AnalysisReport analyze_run(const std::string& run_dir) {
  const fs::path dir(run_dir);
  std::ifstream cfg_in(dir / "config.json");
  if (!cfg_in) throw std::runtime_error(fmt::format("{}: no config.json (not a dustdem run directory)", run_dir));
  std::stringstream cfg_text;
  cfg_text << cfg_in.rdbuf();
  const RunConfig cfg = RunConfig::from_json(cfg_text.str(), (dir / "config.json").string());
  const Material m = Material::from(cfg.material);
  // Concurrent analyses of one run take turns (this one waits), so that each swap below
  // finds the folders as it left them and the last one leaves a whole analysis/.
  const RunLock lock = RunLock::for_analysis(run_dir);
  // Everything goes into analysis.partial/ and is swapped in at the end: a bad input met half
  // way (a corrupt snapshot) leaves the previous analysis/ as it was, never a mix of the two.
  const fs::path out = dir / "analysis", staging = dir / "analysis.partial", old = dir / "analysis.old";
  fs::remove_all(staging);
  fs::create_directories(staging);
  AnalysisReport rep;
  try {
    write_analysis(dir, m, staging, rep);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
  fs::remove_all(old);
  if (fs::exists(out)) fs::rename(out, old);
  fs::rename(staging, out);
  fs::remove_all(old);
  for (auto& f : rep.files) f = (out / fs::path(f).filename()).string();
  return rep;
}

}  // namespace dustdem::analysis
