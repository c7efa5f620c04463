#include "analysis/timeseries_table.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem::analysis {

double TimeSeriesTable::at(std::size_t r, const std::string& c) const {
  const auto it = std::find(columns.begin(), columns.end(), c);
  if (it == columns.end()) throw std::runtime_error("timeseries.csv: missing column '" + c + "'");
  return rows[r][static_cast<std::size_t>(it - columns.begin())];
}

// Strict reader for timeseries.csv (see the header): a run that is still going may have written part of its
// last line (the file then does not end in a newline), and that line alone is set aside;
// any other row with a wrong field count or a field that is not a number is an error naming
// the file, line, column and value (NaN and inf, which a run may write, are numbers here).
TimeSeriesTable read_timeseries_table(const std::string& path, bool& unfinished_last_line) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read", path));
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_timeseries_table(buf.str(), path, unfinished_last_line);
}

TimeSeriesTable parse_timeseries_table(const std::string& text, const std::string& path, bool& unfinished_last_line) {
  if (text.empty()) throw std::runtime_error(fmt::format("{}: empty file", path));
  unfinished_last_line = text.back() != '\n';
  TimeSeriesTable t;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) break;  // the unfinished last line
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    std::vector<std::string> fields;
    for (std::size_t a = 0;;) {
      const std::size_t comma = line.find(',', a);
      fields.push_back(line.substr(a, comma == std::string::npos ? std::string::npos : comma - a));
      if (comma == std::string::npos) break;
      a = comma + 1;
    }
    if (line_no == 1) {
      t.columns = fields;
      continue;
    }
    if (fields.size() != t.columns.size())
      throw std::runtime_error(fmt::format("{}: line {} has {} fields, the header has {}", path, line_no, fields.size(), t.columns.size()));
    std::vector<double> r(fields.size());
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::string& f = fields[k];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), r[k]);
      if (f.empty() || ec != std::errc() || end != f.data() + f.size())
        throw std::runtime_error(fmt::format("{}: line {}, column '{}': '{}' is not a number", path, line_no, t.columns[k], f));
    }
    t.rows.push_back(std::move(r));
  }
  if (t.columns.empty()) throw std::runtime_error(fmt::format("{}: no complete header line", path));
  return t;
}

}  // namespace dustdem::analysis
