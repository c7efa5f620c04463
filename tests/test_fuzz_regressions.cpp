// Replays every fuzz crasher kept under tests/fuzz/regressions/<target>/ and every seed of
// tests/fuzz/corpus/<target>/ through the reader its target fuzzes, in the normal (gcc) build:
// each must be read or refused with a std::exception (one line naming the file), never crash.
#include <doctest/doctest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include <spdlog/spdlog.h>

#include "analysis/force_statistics.hpp"
#include "analysis/timeseries_table.hpp"
#include "io/aggregate_file.hpp"
#include "io/checkpoint_file.hpp"
#include "io/snapshot_file.hpp"
#include "model/material.hpp"
#include "run/run_config.hpp"
#include "test_paths.hpp"

using namespace dustdem;
namespace fs = std::filesystem;

namespace {

const std::map<std::string, std::function<void(const std::string&)>> kReaders = {
    {"aggregate", [](const std::string& p) { (void)read_aggregate_file(p); }},
    {"checkpoint", [](const std::string& p) { (void)read_checkpoint(p); }},
    {"snapshot",
     [](const std::string& p) {
       const auto s = read_snapshot(p);
       std::vector<double> forces;
       for (double f : s.F_jkr) forces.push_back(f / s.Fc);
       (void)analysis::differential_distribution(forces, 0.001);
       (void)analysis::dead_end_fraction(s.n, s.contact_ids);
     }},
    {"timeseries_csv",
     [](const std::string& p) {
       bool unfinished = false;
       const auto t = analysis::read_timeseries_table(p, unfinished);
       for (std::size_t r = 0; r < t.rows.size(); ++r) (void)(t.at(r, "phi") + t.at(r, "Z"));
     }},
    {"config", [](const std::string& p) { (void)Material::from(RunConfig::from_json(slurp(p), p).material); }},
};

// Returns how many files were replayed; `must_read` for the seeds (valid files by construction).
int replay(const std::string& kind, bool must_read) {
  int count = 0;
  const fs::path root = fs::path(DUSTDEM_FUZZ_DIR) / kind;
  if (!fs::is_directory(root)) return 0;
  for (const auto& [target, read] : kReaders) {
    const fs::path dir = root / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string path = e.path().string();
      CAPTURE(path);
      ++count;
      if (must_read) {
        CHECK_NOTHROW(read(path));
      } else {
        try {
          read(path);
        } catch (const std::exception& ex) {
          const std::string what = ex.what();
          CHECK(what.find('\n') == std::string::npos);  // one line
        }
      }
    }
  }
  return count;
}

}  // namespace

TEST_CASE("fuzz seeds are valid files of their kind") {
  spdlog::set_level(spdlog::level::err);
  CHECK(replay("corpus", true) >= 5);
}

TEST_CASE("fuzz crashers are refused cleanly") {
  spdlog::set_level(spdlog::level::err);
  MESSAGE("replayed " << replay("regressions", false) << " regression inputs");
}
