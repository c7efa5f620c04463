#pragma once
// Per-block CSV files of a run (RUN_DIR/timeseries.csv, RUN_DIR/kinetic_pressure.csv): one row
// per averaging block, full double precision, cut back to a checkpoint's length on resume.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace dustdem {

class TimeSeriesCsv {
 public:
  // A new file with the header, or (resume) the existing file cut back to `keep_bytes`.
  static TimeSeriesCsv create(const std::string& path, const std::vector<std::string>& columns);
  static TimeSeriesCsv reopen(const std::string& path, std::int64_t keep_bytes);
  TimeSeriesCsv(TimeSeriesCsv&& o) noexcept : path_(std::move(o.path_)), f_(o.f_) { o.f_ = nullptr; }
  TimeSeriesCsv(const TimeSeriesCsv&) = delete;
  TimeSeriesCsv& operator=(const TimeSeriesCsv&) = delete;
  ~TimeSeriesCsv();
  void append(const std::vector<double>& values);
  // Flush and fsync; returns the durable length in bytes.
  std::int64_t sync();

 private:
  TimeSeriesCsv(std::string path, std::FILE* f) : path_(std::move(path)), f_(f) {}
  void put(const std::string& text);  // throws "PATH: write failed: <strerror>"
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace dustdem
