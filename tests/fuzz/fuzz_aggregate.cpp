// libFuzzer target: read_aggregate_file on arbitrary bytes. Any std::exception is a clean
// refusal; a crash, a sanitizer report, a leak or an allocation over -malloc_limit_mb is a bug.
#include <exception>

#include "fuzz_input.hpp"
#include "io/aggregate_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { fuzz::quiet(); return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)dustdem::read_aggregate_file(fuzz::input_file(data, size, ".h5"));
  } catch (const std::exception&) {
  }
  return 0;
}
