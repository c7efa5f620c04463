#pragma once
// RUN_DIR/timeseries.csv: one row per averaging block, full double precision.
#include <cstdint>
#include <cstdio>
#include <string>

#include "run/block_averager.hpp"

namespace dustdem {

class TimeSeriesCsv {
 public:
  // A new file with the header, or (resume) the existing file cut back to `keep_bytes`.
  static TimeSeriesCsv create(const std::string& path);
  static TimeSeriesCsv reopen(const std::string& path, std::int64_t keep_bytes);
  TimeSeriesCsv(TimeSeriesCsv&& o) noexcept : path_(std::move(o.path_)), f_(o.f_) { o.f_ = nullptr; }
  TimeSeriesCsv(const TimeSeriesCsv&) = delete;
  TimeSeriesCsv& operator=(const TimeSeriesCsv&) = delete;
  ~TimeSeriesCsv();
  void append(const TimeSeriesRow& row);
  // Flush and fsync; returns the durable length in bytes.
  std::int64_t sync();

 private:
  TimeSeriesCsv(std::string path, std::FILE* f) : path_(std::move(path)), f_(f) {}
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace dustdem
