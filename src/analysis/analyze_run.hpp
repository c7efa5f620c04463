#pragma once
// dustdem analyze: reads RUN_DIR/timeseries.csv and RUN_DIR/snapshots/*.h5 (never the live
// engine; a running or stopped run is fine) and writes RUN_DIR/analysis/*.csv.
#include <string>
#include <vector>

namespace dustdem::analysis {

struct AnalysisReport {
  std::vector<std::string> files;  // written
  std::size_t snapshots = 0, series_rows = 0;
};

AnalysisReport analyze_run(const std::string& run_dir);

}  // namespace dustdem::analysis
