// A light-grid capture split into shares for a cluster scheduler: the record kept in
// <capture>/farm/farm.json (what each share renders, the commands the scheduler runs, every
// submission made) and the split itself. The record is how `farm status` and a re-submission
// know the plan; what is done is read from the capture folder's frames, never from the record.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sphere/grid.h"

namespace plenillum {

constexpr int kFarmJobVersion = 1;

struct FrameShare {
  int first = 0, last = 0;  // grid indices, inclusive
};

struct FarmSubmission {
  double time = 0;               // seconds since the epoch, when sbatch returned
  std::string array_job;         // Slurm job id of the array (one task per share)
  std::vector<int> shares;       // the array's task ids = share indices
  std::string finish_job;        // the dependent depth/encode job, "" if none
};

struct FarmJob {
  int version = kFarmJobVersion;
  std::string scheduler = "slurm";
  std::string renderer;  // povray | blender
  GridSpec grid;
  int width = 0, height = 0;
  std::vector<FrameShare> shares;
  // argv of one share's render, without its frame range: the scheduler adds --frames A-B.
  std::vector<std::string> share_command;
  // argv run once every share succeeded (the depth pass, then the encode); empty: none.
  std::vector<std::vector<std::string>> finish_commands;
  std::filesystem::path encode_output;  // the .pif the finish job writes, "" if none
  std::filesystem::path workdir;        // every command runs there (relative paths stay valid)
  int cpus_per_share = 1;
  std::vector<std::string> sbatch_args;  // extra sbatch options, as given (--partition=P, …)
  std::vector<FarmSubmission> submissions;
};

// `count` contiguous shares of frames 0..frames-1, sizes differing by at most one; throws Error
// unless 1 <= count <= frames.
std::vector<FrameShare> split_into_shares(int frames, int count);

// <capture>/farm, where the record, the scheduler scripts and the logs live.
std::filesystem::path farm_dir(const std::filesystem::path& capture_dir);

nlohmann::json farm_job_to_json(const FarmJob& job);
// Throws Error naming `source` and the field.
FarmJob farm_job_from_json(const nlohmann::json& j, const std::string& source);
// Reads <capture>/farm/farm.json; throws Error saying the folder is no farm capture if missing.
FarmJob read_farm_job(const std::filesystem::path& capture_dir);
// Writes <capture>/farm/farm.json atomically.
void write_farm_job(const FarmJob& job, const std::filesystem::path& capture_dir);

}  // namespace plenillum
