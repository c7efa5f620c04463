#pragma once
// Mirrors every log line into RUN_DIR/run.log for the lifetime of a run, each line flushed at
// once (dustdem status reads the log of a running run).
#include <exception>
#include <memory>
#include <string>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

namespace dustdem {

class RunLog {
 public:
  explicit RunLog(const std::string& path);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  // Runs f; an exception out of it (a blow-up in the step loop, a corrupt file) is written to
  // run.log as well before it goes on: main prints it on the console after this log is gone.
  template <class F>
  auto record_failure(F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const std::exception& e) {
      file_only_.error("{}", e.what());
      throw;
    }
  }

 private:
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink_;
  spdlog::logger file_only_;
};

}  // namespace dustdem
