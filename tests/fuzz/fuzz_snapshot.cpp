// libFuzzer target: read_snapshot on arbitrary bytes, then the force statistics analyze runs on
// what it accepts (so a snapshot that reads must also analyse without a crash).
#include <exception>

#include "analysis/force_statistics.hpp"
#include "fuzz_input.hpp"
#include "io/snapshot_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { fuzz::quiet(); return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto s = dustdem::read_snapshot(fuzz::input_file(data, size, ".h5"));
    std::vector<double> forces;
    for (double f : s.F_jkr) forces.push_back(f / s.Fc);
    (void)dustdem::analysis::differential_distribution(forces, 0.001);
    (void)dustdem::analysis::dead_end_fraction(s.n, s.contact_ids);
  } catch (const std::exception&) {
  }
  return 0;
}
