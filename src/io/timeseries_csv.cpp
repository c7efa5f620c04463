#include "io/timeseries_csv.hpp"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem {

TimeSeriesCsv TimeSeriesCsv::create(const std::string& path, const std::vector<std::string>& columns) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot create", path));
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  std::fputs((header + "\n").c_str(), f);
  std::fflush(f);
  return TimeSeriesCsv(path, f);
}

TimeSeriesCsv TimeSeriesCsv::reopen(const std::string& path, std::int64_t keep_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || static_cast<std::int64_t>(size) < keep_bytes)
    throw std::runtime_error(fmt::format("{}: shorter than the {} bytes the checkpoint recorded", path, keep_bytes));
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(keep_bytes));
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for appending", path));
  return TimeSeriesCsv(path, f);
}

TimeSeriesCsv::~TimeSeriesCsv() {
  if (f_) std::fclose(f_);
}

void TimeSeriesCsv::append(const std::vector<double>& values) {
  std::string line;
  for (double v : values) line += fmt::format("{}{:.17g}", line.empty() ? "" : ",", v);
  line += "\n";
  if (std::fputs(line.c_str(), f_) < 0 || std::fflush(f_) != 0) throw std::runtime_error(fmt::format("{}: write failed", path_));
}

std::int64_t TimeSeriesCsv::sync() {
  std::fflush(f_);
  ::fsync(fileno(f_));
  return static_cast<std::int64_t>(std::ftell(f_));
}

}  // namespace dustdem
