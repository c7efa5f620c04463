#include <memory>

#include <spdlog/spdlog.h>

#include "analysis/analyze_run.hpp"
#include "app/commands.hpp"

namespace dustdem::app {

void add_analyze_command(CLI::App& app) {
  auto run_dir = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("analyze", "force distributions, <F>, g, <Z>, P from a run's snapshots and time series");
  cmd->add_option("run_dir", *run_dir, "run directory (running, stopped or finished)")->required();
  cmd->callback([run_dir] {
    const auto rep = analysis::analyze_run(*run_dir);
    if (rep.unfinished_last_row)
      spdlog::warn("{}/timeseries.csv ends inside a row (a run still writing it?): that row was left out", *run_dir);
    spdlog::info("analysed {} time-series rows and {} snapshots; wrote {} files to {}/analysis", rep.series_rows, rep.snapshots,
                 rep.files.size(), *run_dir);
  });
}

}  // namespace dustdem::app
