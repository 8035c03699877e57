// The plenillum verbs. Each add_* registers one subcommand on the app; the CLI only parses,
// calls the core and reports — the math lives in the core library.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace plenillum::cli {

void add_capture_command(CLI::App& app);
void add_capture_blender_command(CLI::App& capture);  // capture blender (a farm bake)
void add_encode_command(CLI::App& app);
void add_relight_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_view_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_farm_command(CLI::App& app);

// "0-3, 7, 9-12": sorted indices as ranges, for reports.
std::string index_list(const std::vector<int>& indices);

}  // namespace plenillum::cli
