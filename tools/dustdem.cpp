// dustdem: the command-line driver. Parses options, sets up logging, runs one subcommand;
// every error becomes one line on stderr and a non-zero exit.
#include <CLI/CLI.hpp>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "parallel/communicator.hpp"
#include "dustdem_version.hpp"

namespace {
std::string subcommand_name(const CLI::App& app) {
  const auto subs = app.get_subcommands();
  return subs.empty() ? std::string("(no subcommand)") : subs.front()->get_name();
}
// Under mpirun a message names the rank that failed.
std::string rank_prefix(const dustdem::Communicator& w) {
  return w.distributed() ? "rank " + std::to_string(w.rank()) + " of " + std::to_string(w.size()) + ": " : std::string();
}
// One rank's failure stops every rank (the others would wait for it forever).
int stop(const dustdem::Communicator& w, int code) {
  if (w.distributed()) dustdem::Communicator::abort_all(code);
  dustdem::Communicator::finalize();
  return code;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dustdem: DEM compression of porous dust aggregates"};
  app.require_subcommand(1);
  app.set_version_flag("--version", dustdem::kVersion);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  const dustdem::Communicator& world = dustdem::Communicator::world();
  app.parse_complete_callback([&] {
    spdlog::set_level(spdlog::level::from_str(log_level));
    // Under mpirun rank 0 speaks for the run; the others report only warnings and errors.
    if (world.rank() != 0 && spdlog::get_level() < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
    const std::string sub = subcommand_name(app);
    if (world.distributed() && sub != "bench" && sub != "compress" && sub != "resume")
      throw std::runtime_error("dustdem " + sub + " runs as one process; under mpirun only bench, compress and resume use the ranks");
  });

  dustdem::app::add_material_command(app);
  dustdem::app::add_check_kernels_command(app);
  dustdem::app::add_aggregate_command(app);
  dustdem::app::add_export_command(app);
  dustdem::app::add_bench_command(app);
  dustdem::app::add_compress_command(app);
  dustdem::app::add_resume_command(app);
  dustdem::app::add_analyze_command(app);
  dustdem::app::add_status_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // --help, --version, or a bad option
    dustdem::Communicator::finalize();
    return code;
  } catch (const std::bad_alloc&) {
    spdlog::error("{}dustdem {}: out of memory (std::bad_alloc): the input asks for more memory than this machine has, or is corrupt",
                  rank_prefix(world), subcommand_name(app));
    return stop(world, 1);
  } catch (const std::exception& e) {
    spdlog::error("{}{}", rank_prefix(world), e.what());
    return stop(world, 1);
  }
  dustdem::Communicator::finalize();
  return 0;
}
