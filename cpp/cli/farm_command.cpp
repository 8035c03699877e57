// The farm face of the CLI: `capture ... --farm slurm` (split the light grid into shares and
// submit them), `plenillum farm status DIR` and `plenillum farm resubmit DIR`. Parses, calls
// cpp/farm/ and reports.
#include "cli/farm_command.h"

#include "cli/commands.h"

#include <unistd.h>

#include <cstdio>
#include <set>

#include "farm/farm_status.h"
#include "farm/farm_submit.h"
#include "util/error.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

// Options of the capture command that describe the farm, not one share's render.
const std::set<std::string> kFarmOnly = {"--farm",       "--shares",     "--partition",
                                         "--sbatch-arg", "--encode",     "--encode-arg",
                                         "--frames",     "--help"};

}  // namespace

fs::path plenillum_executable() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("/proc/self/exe: cannot find the plenillum executable: " + ec.message());
  return exe;
}

namespace {

// The command line of one share, rebuilt from what the user gave on this one (except the
// farm's own options and those in `also_skip`), so a share renders exactly what a one-machine
// capture with the same options would.
std::vector<std::string> replay_options(const CLI::App& cmd, const std::set<std::string>& also_skip) {
  std::vector<std::string> out;
  for (const CLI::Option* opt : cmd.get_options()) {
    if (opt->count() == 0) continue;
    std::string name = opt->get_lnames().empty() ? "" : "--" + opt->get_lnames()[0];
    if (name.empty() && !opt->get_snames().empty()) name = "-" + opt->get_snames()[0];
    if (kFarmOnly.count(name) || also_skip.count(name)) continue;
    if (!opt->nonpositional()) {
      for (const auto& v : opt->results()) out.push_back(v);
    } else if (opt->get_expected_min() == 0) {
      for (size_t i = 0; i < opt->count(); ++i) out.push_back(name);
    } else {
      for (const auto& v : opt->results()) {
        out.push_back(name);
        out.push_back(v);
      }
    }
  }
  return out;
}

void print_submit_report(const fs::path& dir, const FarmSubmitReport& r) {
  auto list = [](const std::vector<int>& v) { return v.empty() ? "none" : index_list(v); };
  const FarmSubmission& s = r.submission;
  if (!s.array_job.empty()) {
    std::printf("%s: submitted array job %s (shares %s); logs in %s\n", dir.c_str(),
                s.array_job.c_str(), list(s.shares).c_str(),
                (farm_dir(dir) / "logs").c_str());
  } else {
    std::printf("%s: no share to submit\n", dir.c_str());
  }
  if (!s.finish_job.empty()) std::printf("finish job %s (runs after every share)\n", s.finish_job.c_str());
  for (const auto& j : r.cancelled) std::printf("withdrew the earlier finish job %s\n", j.c_str());
  std::printf("shares done: %s; still queued or running: %s\n", list(r.already_done).c_str(),
              list(r.still_in_queue).c_str());
  std::printf("follow it with: plenillum farm status %s\n", dir.c_str());
}

}  // namespace

void add_farm_options(CLI::App& cmd, FarmArgs& a, bool encode_options) {
  cmd.add_option("--farm", a.scheduler,
                 "Render on a cluster instead of here: submit one scheduler task per share of "
                 "the light grid (docs/farm.md)")
      ->check(CLI::IsMember({"slurm"}));
  cmd.add_option("--shares", a.shares, "--farm: number of shares (default: one per 10 frames)")
      ->check(CLI::Range(1, 1000000));
  cmd.add_option("--partition", a.partition, "--farm: Slurm partition to submit to");
  cmd.add_option("--sbatch-arg", a.sbatch_args,
                 "--farm: an extra sbatch option, e.g. --sbatch-arg=--time=2:00:00 (repeatable)")
      ->allow_extra_args(false);
  if (!encode_options) return;
  cmd.add_option("--encode", a.encode,
                 "--farm: encode the finished capture into this .pif in a job that runs after "
                 "every share");
  cmd.add_option("--encode-arg", a.encode_args,
                 "--farm: an option for that encode, e.g. --encode-arg=--lmax=4 (repeatable)")
      ->allow_extra_args(false);
}

FarmJob farm_job_for(const FarmArgs& a, const FarmCapture& c) {
  FarmJob job;
  job.renderer = c.renderer;
  job.grid = c.grid;
  job.width = c.width;
  job.height = c.height;
  int frames = c.grid.n_theta * c.grid.n_phi;
  job.shares = split_into_shares(frames, a.shares > 0 ? a.shares : (frames + 9) / 10);
  job.workdir = fs::current_path();
  job.cpus_per_share = c.jobs;
  if (!a.partition.empty()) job.sbatch_args.push_back("--partition=" + a.partition);
  job.sbatch_args.insert(job.sbatch_args.end(), a.sbatch_args.begin(), a.sbatch_args.end());
  return job;
}

void submit_and_report(const std::string& output, FarmJob job) {
  const fs::path dir = fs::absolute(output);
  print_submit_report(dir, submit_farm_capture(dir, std::move(job)));
}

void run_farm_capture(const CLI::App& cmd, const FarmArgs& a, const FarmCapture& c) {
  if (cmd.count("--frames")) throw Error("--frames: not with --farm (the farm splits the whole grid)");
  const fs::path exe = plenillum_executable(), dir = fs::absolute(c.output);
  FarmJob job = farm_job_for(a, c);
  job.share_command = {exe.string(), "capture", c.renderer};
  std::vector<std::string> opts = replay_options(cmd, {"--depth"});
  job.share_command.insert(job.share_command.end(), opts.begin(), opts.end());
  // The depth pass is rendered once, after the shares, and rewrites the manifest with it.
  if (c.depth) {
    std::vector<std::string> depth = job.share_command;
    depth.insert(depth.end(), {"--frames", "0-0", "--depth"});
    job.finish_commands.push_back(depth);
  }
  if (!a.encode.empty()) {
    job.encode_output = fs::absolute(a.encode);
    std::vector<std::string> encode = {exe.string(), "encode", dir.string(), "-o",
                                       job.encode_output.string()};
    encode.insert(encode.end(), a.encode_args.begin(), a.encode_args.end());
    job.finish_commands.push_back(encode);
  }
  submit_and_report(c.output, std::move(job));
}

void add_farm_command(CLI::App& app) {
  CLI::App* farm = app.add_subcommand("farm", "Follow a capture rendered on a cluster");
  farm->require_subcommand(1);
  auto dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* status = farm->add_subcommand(
      "status", "Which frames are done, running, queued, failed or missing, share by share");
  status->add_option("capture", *dir, "Capture folder of a `capture ... --farm` run")->required();
  status->add_flag("--json", *json, "Print the status as JSON");
  status->callback([dir, json] {
    FarmStatus st = farm_status(*dir);
    *json ? print_status_json(st) : print_status(fs::absolute(*dir), st);
  });
  CLI::App* resubmit = farm->add_subcommand(
      "resubmit", "Submit again the shares with missing frames (failed or never run)");
  resubmit->add_option("capture", *dir, "Capture folder of a `capture ... --farm` run")->required();
  resubmit->callback([dir] {
    print_submit_report(fs::absolute(*dir), resubmit_farm_capture(*dir));
  });
}

}  // namespace plenillum::cli
