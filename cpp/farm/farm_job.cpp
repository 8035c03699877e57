// farm.json ⇄ FarmJob, and the split of a grid into shares (see farm_job.h).
#include "farm/farm_job.h"

#include <fstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatName = "plenillum-farm";

json share_json(const FrameShare& s) { return json::array({s.first, s.last}); }

json submission_json(const FarmSubmission& s) {
  return {{"time", s.time}, {"array_job", s.array_job}, {"shares", s.shares},
          {"finish_job", s.finish_job}};
}

FarmSubmission submission_from(const json& j) {
  FarmSubmission s;
  s.time = j.at("time").get<double>();
  s.array_job = j.at("array_job").get<std::string>();
  s.shares = j.at("shares").get<std::vector<int>>();
  s.finish_job = j.at("finish_job").get<std::string>();
  return s;
}

// The shares must tile the grid's frames in order: a hand-edited record that leaves a gap would
// otherwise report a capture as done that is not.
void check_shares(const FarmJob& job, const std::string& source) {
  int frames = job.grid.n_theta * job.grid.n_phi, next = 0;
  for (size_t i = 0; i < job.shares.size(); ++i) {
    const FrameShare& s = job.shares[i];
    if (s.first != next || s.last < s.first || s.last >= frames) {
      throw Error(source + ": field \"shares\"[" + std::to_string(i) +
                  "] must continue the frames at " + std::to_string(next) +
                  " and stay inside the grid's 0-" + std::to_string(frames - 1));
    }
    next = s.last + 1;
  }
  if (next != frames) {
    throw Error(source + ": field \"shares\" covers frames 0-" + std::to_string(next - 1) +
                " of the grid's 0-" + std::to_string(frames - 1));
  }
}

}  // namespace

std::vector<FrameShare> split_into_shares(int frames, int count) {
  if (count < 1 || count > frames) {
    throw Error("shares: " + std::to_string(count) + " shares of a " + std::to_string(frames) +
                "-frame grid (must be 1 to " + std::to_string(frames) + ")");
  }
  std::vector<FrameShare> out;
  int first = 0;
  for (int i = 0; i < count; ++i) {
    int size = frames / count + (i < frames % count ? 1 : 0);
    out.push_back({first, first + size - 1});
    first += size;
  }
  return out;
}

fs::path farm_dir(const fs::path& capture_dir) { return capture_dir / "farm"; }

json farm_job_to_json(const FarmJob& job) {
  json shares = json::array(), submissions = json::array();
  for (const auto& s : job.shares) shares.push_back(share_json(s));
  for (const auto& s : job.submissions) submissions.push_back(submission_json(s));
  return {{"format", kFormatName},
          {"version", job.version},
          {"scheduler", job.scheduler},
          {"renderer", job.renderer},
          {"grid",
           {{"n_theta", job.grid.n_theta},
            {"n_phi", job.grid.n_phi},
            {"layout", to_string(job.grid.layout)}}},
          {"image", {{"width", job.width}, {"height", job.height}}},
          {"shares", shares},
          {"share_command", job.share_command},
          {"finish_commands", job.finish_commands},
          {"encode_output", job.encode_output.string()},
          {"workdir", job.workdir.string()},
          {"cpus_per_share", job.cpus_per_share},
          {"sbatch_args", job.sbatch_args},
          {"submissions", submissions}};
}

FarmJob farm_job_from_json(const json& j, const std::string& source) {
  FarmJob job;
  try {
    if (j.at("format") != kFormatName) throw Error(source + ": not a plenillum farm record");
    job.version = j.at("version").get<int>();
    if (job.version != kFarmJobVersion) {
      throw Error(source + ": field \"version\" is " + std::to_string(job.version) +
                  "; this plenillum reads version " + std::to_string(kFarmJobVersion));
    }
    job.scheduler = j.at("scheduler").get<std::string>();
    job.renderer = j.at("renderer").get<std::string>();
    const json& g = j.at("grid");
    job.grid.n_theta = g.at("n_theta").get<int>();
    job.grid.n_phi = g.at("n_phi").get<int>();
    job.grid.layout = parse_grid_layout(g.at("layout").get<std::string>(), source + ": grid.layout");
    job.width = j.at("image").at("width").get<int>();
    job.height = j.at("image").at("height").get<int>();
    for (const json& s : j.at("shares")) job.shares.push_back({s.at(0).get<int>(), s.at(1).get<int>()});
    job.share_command = j.at("share_command").get<std::vector<std::string>>();
    job.finish_commands = j.at("finish_commands").get<std::vector<std::vector<std::string>>>();
    job.encode_output = j.at("encode_output").get<std::string>();
    job.workdir = j.at("workdir").get<std::string>();
    job.cpus_per_share = j.at("cpus_per_share").get<int>();
    job.sbatch_args = j.at("sbatch_args").get<std::vector<std::string>>();
    for (const json& s : j.at("submissions")) job.submissions.push_back(submission_from(s));
  } catch (const json::exception& e) {
    throw Error(source + ": " + e.what());
  }
  check_shares(job, source);
  return job;
}

FarmJob read_farm_job(const fs::path& capture_dir) {
  fs::path file = farm_dir(capture_dir) / "farm.json";
  std::ifstream in(file);
  if (!in) {
    throw Error(file.string() + ": not found; " + capture_dir.string() +
                " is not a farm capture (start one with `plenillum capture ... --farm slurm`)");
  }
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  return farm_job_from_json(j, file.string());
}

void write_farm_job(const FarmJob& job, const fs::path& capture_dir) {
  write_text_atomically(farm_dir(capture_dir) / "farm.json", farm_job_to_json(job).dump(1) + "\n");
}

}  // namespace plenillum
