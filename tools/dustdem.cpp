// dustdem: the command-line driver. Parses options, sets up logging, runs one subcommand;
// every error becomes one line on stderr and a non-zero exit.
#include <CLI/CLI.hpp>
#include <exception>
#include <new>
#include <string>

#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "dustdem_version.hpp"

namespace {
std::string subcommand_name(const CLI::App& app) {
  const auto subs = app.get_subcommands();
  return subs.empty() ? std::string("(no subcommand)") : subs.front()->get_name();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dustdem: DEM compression of porous dust aggregates"};
  app.require_subcommand(1);
  app.set_version_flag("--version", dustdem::kVersion);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });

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
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    spdlog::error("dustdem {}: out of memory (std::bad_alloc): the input asks for more memory than this machine has, or is corrupt",
                  subcommand_name(app));
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
