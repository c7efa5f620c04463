#pragma once
// Each subcommand of the dustdem executable registers itself on the CLI11 app; the
// registered callback turns options into plain structs and calls the library.
#include <CLI/CLI.hpp>

namespace dustdem::app {

void add_material_command(CLI::App& app);
void add_check_kernels_command(CLI::App& app);
void add_aggregate_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_compress_command(CLI::App& app);
void add_resume_command(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_status_command(CLI::App& app);

}  // namespace dustdem::app
