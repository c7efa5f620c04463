// libFuzzer target: the strict timeseries.csv reader of `dustdem analyze`, then the column
// look-ups analyze makes.
#include <exception>

#include "analysis/timeseries_table.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { fuzz::quiet(); return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    bool unfinished = false;
    const auto t = dustdem::analysis::read_timeseries_table(fuzz::input_file(data, size, ".csv"), unfinished);
    for (std::size_t r = 0; r < t.rows.size(); ++r) (void)(t.at(r, "phi") + t.at(r, "Z"));
  } catch (const std::exception&) {
  }
  return 0;
}
