// sbatch, squeue and scancel as child processes (see slurm.h).
#include "farm/slurm.h"

#include <algorithm>
#include <regex>
#include <sstream>

#include "sampler/child_process.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

fs::path slurm_command(const std::string& name) {
  auto exe = find_executable(name);
  if (!exe) {
    throw Error(name + ": Slurm's client command is not on PATH; --farm slurm needs Slurm "
                       "(Debian: apt-get install slurm-client, with a slurm.conf for the cluster)");
  }
  return *exe;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

}  // namespace

std::string slurm_submit(const std::vector<std::string>& options, const fs::path& script) {
  std::vector<std::string> args = {"--parsable"};
  args.insert(args.end(), options.begin(), options.end());
  args.push_back(script.string());
  std::string out = run_and_capture(slurm_command("sbatch"), args, "sbatch " + script.string());
  // --parsable prints "JOBID" or "JOBID;CLUSTER" on the last line; warnings may come before.
  static const std::regex id_line(R"((?:^|\n)(\d+)(?:;[^\n]*)?\s*$)");
  std::smatch m;
  if (!std::regex_search(out, m, id_line)) {
    throw Error("sbatch " + script.string() + ": no job id in its answer:\n" + out);
  }
  return m[1];
}

std::map<std::string, SlurmQueueEntry> slurm_queue(const std::vector<std::string>& job_ids) {
  std::map<std::string, SlurmQueueEntry> out;
  if (job_ids.empty()) return out;
  // Every job of ours, filtered here: asking squeue for ids it already forgot is an error.
  std::string text = run_and_capture(slurm_command("squeue"),
                                     {"--noheader", "--array", "--format=%F|%K|%T|%r", "--me"},
                                     "squeue");
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> f;
    std::istringstream fields(line);
    for (std::string x; std::getline(fields, x, '|');) f.push_back(x);
    if (f.size() != 4) continue;
    bool ours = std::find(job_ids.begin(), job_ids.end(), f[0]) != job_ids.end();
    if (!ours) continue;
    std::string key = f[1] == "N/A" ? f[0] : f[0] + "_" + f[1];
    out[key] = {f[2], f[3]};
  }
  return out;
}

void slurm_cancel(const std::vector<std::string>& job_ids) {
  if (job_ids.empty()) return;
  run_and_capture(slurm_command("scancel"), job_ids, "scancel " + join(job_ids, " "));
}

}  // namespace plenillum
