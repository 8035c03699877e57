// The CLI's farm pieces (farm_command.cpp, farm_report.cpp): the --farm options of `capture`,
// running a capture on a cluster, and the `farm` verb's reports.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "farm/farm_status.h"
#include "sphere/grid.h"

namespace plenillum::cli {

struct FarmArgs {
  std::string scheduler;  // "" (render here) or "slurm"
  int shares = 0;         // 0: one per 10 frames
  std::string partition, encode;
  std::vector<std::string> sbatch_args, encode_args;
};

// What the farm needs of a capture command besides its options.
struct FarmCapture {
  std::string renderer;  // the capture subcommand: povray | blender
  GridSpec grid;
  int width = 0, height = 0;
  std::string output;
  int jobs = 1;        // processes per share: Slurm's --cpus-per-task
  bool depth = false;  // the depth pass, rendered once after the shares
};

// --farm, --shares, --partition, --sbatch-arg; with encode_options also --encode, --encode-arg.
void add_farm_options(CLI::App& cmd, FarmArgs& args, bool encode_options = true);
// The plan common to every renderer: the split, the folder, CPUs per share, sbatch options.
FarmJob farm_job_for(const FarmArgs& args, const FarmCapture& capture);
// Writes the scripts and the record, submits, and prints what it did.
void submit_and_report(const std::string& capture_dir, FarmJob job);
// `capture povray ... --farm`: each share replays this command line with --frames A-B.
void run_farm_capture(const CLI::App& cmd, const FarmArgs& args, const FarmCapture& capture);
// This running plenillum, for the commands the shares run.
std::filesystem::path plenillum_executable();

void print_status(const std::filesystem::path& dir, const FarmStatus& status);
void print_status_json(const FarmStatus& status);

}  // namespace plenillum::cli
