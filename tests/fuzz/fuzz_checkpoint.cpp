// libFuzzer target: read_checkpoint on arbitrary bytes (clean refusal = any std::exception).
#include <exception>

#include "fuzz_input.hpp"
#include "io/checkpoint_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { fuzz::quiet(); return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)dustdem::read_checkpoint(fuzz::input_file(data, size, ".h5"));
  } catch (const std::exception&) {
  }
  return 0;
}
