#pragma once
// Shared by the libFuzzer targets: the readers take a path, so each input is written to one
// temporary file per process (overwritten every run); logging is off (warnings are expected).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include <spdlog/spdlog.h>

// HDF5 (not instrumented) mallocs sizes read from the file and handles a NULL result as an
// error; ASan's default is to abort on such a request instead. Returning NULL, as glibc does,
// tests what users run. Our own code allocates with operator new, which ASan still reports.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }

namespace fuzz {

inline std::string input_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string path = [&] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir ? dir : "/tmp") + "/dustdem_fuzz_" + std::to_string(::getpid()) + suffix;
  }();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();  // the fuzzer's own set-up failed: not a finding
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

inline void quiet() { spdlog::set_level(spdlog::level::off); }

}  // namespace fuzz
