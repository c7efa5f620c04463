#pragma once
// The strict reader of RUN_DIR/timeseries.csv used by `dustdem analyze`: a run that is still
// going may have written part of its last line (the file then does not end in a newline), and
// that line alone is set aside; any other row with a wrong field count or a field that is not
// a number is an error naming the file, line, column and value (NaN and inf, which a run may
// write, are numbers here).
#include <string>
#include <vector>

namespace dustdem::analysis {

struct TimeSeriesTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // The value of column c in row r; throws std::runtime_error for a missing column.
  double at(std::size_t r, const std::string& c) const;
};

// Throws std::runtime_error naming the file (and line, column, value) for malformed input.
TimeSeriesTable read_timeseries_table(const std::string& path, bool& unfinished_last_line);
// The same on the file's text (`path` only names it in errors).
TimeSeriesTable parse_timeseries_table(const std::string& text, const std::string& path, bool& unfinished_last_line);

}  // namespace dustdem::analysis
