// libFuzzer target: RunConfig::from_json (config.json and checkpoint configurations), then the
// material derivation analyze and resume make from it.
#include <exception>
#include <string>

#include "fuzz_input.hpp"
#include "model/material.hpp"
#include "run/run_config.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { fuzz::quiet(); return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto cfg = dustdem::RunConfig::from_json(std::string(reinterpret_cast<const char*>(data), size), "config.json");
    (void)dustdem::Material::from(cfg.material);
    (void)cfg.block_steps();
  } catch (const std::exception&) {
  }
  return 0;
}
