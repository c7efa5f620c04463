#pragma once
// dustdem analyze: reads RUN_DIR/timeseries.csv and RUN_DIR/snapshots/*.h5 (never the live
// engine; a running or stopped run is fine) and writes RUN_DIR/analysis/*.csv.
#include <string>
#include <vector>

namespace dustdem::analysis {

struct AnalysisReport {
  std::vector<std::string> files;  // written
  std::size_t snapshots = 0, series_rows = 0;
  bool unfinished_last_row = false;  // timeseries.csv ended inside a row (a run writing it): that row was left out
};

AnalysisReport analyze_run(const std::string& run_dir);

}  // namespace dustdem::analysis
