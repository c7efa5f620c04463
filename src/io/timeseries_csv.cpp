#include "io/timeseries_csv.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace dustdem {

TimeSeriesCsv TimeSeriesCsv::create(const std::string& path, const std::vector<std::string>& columns) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot create: {}", path, std::strerror(errno)));
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  TimeSeriesCsv csv(path, f);
  csv.put(header + "\n");
  return csv;
}

TimeSeriesCsv TimeSeriesCsv::reopen(const std::string& path, std::int64_t keep_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{}: missing or unreadable ({}); the checkpoint recorded {} bytes of it", path, ec.message(),
                                         keep_bytes));
  if (static_cast<std::int64_t>(size) < keep_bytes)
    throw std::runtime_error(fmt::format("{}: {} bytes, shorter than the {} bytes the checkpoint recorded (cut after the checkpoint)",
                                         path, size, keep_bytes));
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(keep_bytes));
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for appending: {}", path, std::strerror(errno)));
  return TimeSeriesCsv(path, f);
}

TimeSeriesCsv::~TimeSeriesCsv() {
  if (f_) std::fclose(f_);
}

void TimeSeriesCsv::append(const std::vector<double>& values) {
  std::string line;
  for (double v : values) line += fmt::format("{}{:.17g}", line.empty() ? "" : ",", v);
  line += "\n";
  put(line);
}

void TimeSeriesCsv::put(const std::string& text) {
  errno = 0;
  if (std::fputs(text.c_str(), f_) < 0 || std::fflush(f_) != 0)
    throw std::runtime_error(fmt::format("{}: write failed: {}", path_, std::strerror(errno ? errno : EIO)));
}

std::int64_t TimeSeriesCsv::sync() {
  // The length returned goes into a checkpoint: it must be on disk, so every failure throws.
  if (std::fflush(f_) != 0 || ::fsync(fileno(f_)) != 0)
    throw std::runtime_error(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
  const long at = std::ftell(f_);
  if (at < 0) throw std::runtime_error(fmt::format("{}: cannot tell the length: {}", path_, std::strerror(errno)));
  return static_cast<std::int64_t>(at);
}

}  // namespace dustdem
