#pragma once
// Mirrors every log line into RUN_DIR/run.log for the lifetime of a run.
#include <memory>
#include <string>

#include <spdlog/sinks/basic_file_sink.h>

namespace dustdem {

class RunLog {
 public:
  explicit RunLog(const std::string& path);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

 private:
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink_;
};

}  // namespace dustdem
