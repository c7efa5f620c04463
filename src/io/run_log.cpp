#include "io/run_log.hpp"

#include <algorithm>

namespace dustdem {

RunLog::RunLog(const std::string& path)
    : sink_(std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, false)), file_only_("", sink_) {
  spdlog::default_logger()->sinks().push_back(sink_);
  spdlog::default_logger()->flush_on(spdlog::level::info);
  file_only_.set_level(spdlog::default_logger()->level());  // --log-level off: nothing, here too
  file_only_.flush_on(spdlog::level::info);
}

RunLog::~RunLog() {
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
}

}  // namespace dustdem
