#include "io/run_log.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/spdlog.h>

namespace dustdem {

RunLog::RunLog(const std::string& path)
    : sink_(std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, false)), file_only_("", sink_) {
  // UTC stamps: a run chained over machines and seasons reads as one clock (run/run_history.cpp
  // takes wall times from them).
  sink_->set_formatter(std::make_unique<spdlog::pattern_formatter>("[%Y-%m-%d %H:%M:%S.%e] [%l] %v", spdlog::pattern_time_type::utc));
  auto logger = spdlog::default_logger();
  logger->sinks().push_back(sink_);
  // Every line reaches the disk at once (they are rare: progress every 30 s), so a full disk
  // shows at the line that failed and `dustdem status` reads the log of a running run. spdlog
  // would print a write failure to stderr and go on; a run that cannot keep its log stops
  // instead, with the path and the errno text. The file sink is switched off first, so that the
  // error can itself be logged (to stderr).
  logger->flush_on(spdlog::level::trace);
  std::weak_ptr<spdlog::sinks::basic_file_sink_mt> weak = sink_;
  logger->set_error_handler([weak, path](const std::string& msg) {
    if (auto s = weak.lock()) s->set_level(spdlog::level::off);
    const std::string ours = path + ": log write failed";
    if (msg.rfind(ours, 0) == 0) throw std::runtime_error(msg);  // spdlog hands our own error back once more
    throw std::runtime_error(fmt::format("{} ({})", ours, msg));
  });
  file_only_.set_level(logger->level());  // --log-level off: nothing, here too
  file_only_.flush_on(spdlog::level::info);
}

RunLog::~RunLog() {
  auto logger = spdlog::default_logger();
  logger->set_error_handler(nullptr);
  logger->flush_on(spdlog::level::off);
  auto& sinks = logger->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
}

}  // namespace dustdem
