// The share and finish scripts, and what to submit (see farm_submit.h).
#include "farm/farm_submit.h"

#include <sys/stat.h>

#include <chrono>
#include <sstream>

#include "farm/farm_status.h"
#include "farm/slurm.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (size_t i = 0; i < argv.size(); ++i) {
    if (i) out.push_back(' ');
    out.append(shell_quote(argv[i]));
  }
  return out;
}

// The start and end lines carry wall-clock times: farm status reports each share's time in
// the queue (submission to start: the scheduler's overhead) and its run time from them.
const char* kStampStart =
    "echo \"plenillum-farm: $what start $(date +%s.%N) host $(hostname)\"\n";
const char* kStampEnd =
    "echo \"plenillum-farm: $what end $(date +%s.%N) exit $status\"\n"
    "exit $status\n";

std::string share_script(const FarmJob& job) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
       "# Written by plenillum (farm capture): Slurm array task N renders share N of the light\n"
       "# grid into the shared capture folder, with the ordinary capture command.\n"
       "case \"${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}\" in\n";
  for (size_t i = 0; i < job.shares.size(); ++i) {
    s << "  " << i << ") frames=" << job.shares[i].first << "-" << job.shares[i].last << " ;;\n";
  }
  s << "  *) echo \"plenillum-farm: no share $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\n"
       "esac\n"
       "what=\"share $SLURM_ARRAY_TASK_ID frames $frames\"\n"
    << kStampStart << command_line(job.share_command) << " --frames \"$frames\"\n"
    << "status=$?\n" << kStampEnd;
  return s.str();
}

std::string finish_script(const FarmJob& job) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
       "# Written by plenillum (farm capture): runs once every share succeeded.\n"
       "what=finish\n"
    << kStampStart << "status=0\n";
  for (const auto& argv : job.finish_commands) {
    s << "[ $status -eq 0 ] && { " << command_line(argv) << "; status=$?; }\n";
  }
  s << kStampEnd;
  return s.str();
}

void write_script(const fs::path& path, const std::string& text) {
  write_text_atomically(path, text);
  ::chmod(path.c_str(), 0755);
}

std::vector<std::string> common_options(const FarmJob& job) {
  std::vector<std::string> o = {"--chdir=" + job.workdir.string(),
                                "--cpus-per-task=" + std::to_string(job.cpus_per_share)};
  o.insert(o.end(), job.sbatch_args.begin(), job.sbatch_args.end());
  return o;
}

std::string join_ints(const std::vector<int>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) out.push_back(',');
    out.append(std::to_string(v[i]));
  }
  return out;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The finish job waits for the new array and for every earlier task still queued or running,
// each named as JOB_TASK so that an earlier share that failed (and is submitted again now)
// does not make the dependency impossible.
std::string finish_dependency(const std::string& new_array, const FarmStatus& st) {
  std::string dep = "afterok";
  if (!new_array.empty()) dep += ":" + new_array;
  for (const ShareStatus& s : st.shares) {
    if (s.state == ShareState::running || s.state == ShareState::queued) dep += ":" + s.task;
  }
  return dep == "afterok" ? "" : dep;
}

FarmSubmitReport submit_missing(const fs::path& dir, FarmJob job) {
  FarmSubmitReport report;
  FarmStatus st = farm_status(dir);
  if (!st.queue_error.empty()) throw Error(st.queue_error);
  std::vector<int> todo;
  for (const ShareStatus& s : st.shares) {
    if (s.state == ShareState::done) report.already_done.push_back(s.index);
    if (s.state == ShareState::running || s.state == ShareState::queued)
      report.still_in_queue.push_back(s.index);
    if (s.state == ShareState::failed || s.state == ShareState::missing) todo.push_back(s.index);
  }
  fs::create_directories(farm_dir(dir) / "logs");
  write_script(farm_dir(dir) / "share.sh", share_script(job));
  FarmSubmission& sub = report.submission;
  if (!todo.empty()) {
    std::vector<std::string> o = common_options(job);
    o.push_back("--job-name=plenillum-capture");
    o.push_back("--array=" + join_ints(todo));
    o.push_back("--output=" + (farm_dir(dir) / "logs" / "share-%a-%A.log").string());
    sub.array_job = slurm_submit(o, farm_dir(dir) / "share.sh");
    sub.shares = todo;
  }
  bool finish_needed = !job.finish_commands.empty() && st.finish.state != "done";
  bool finish_waiting = st.finish.state == "queued" || st.finish.state == "running";
  if (finish_needed && (!todo.empty() || !finish_waiting)) {
    if (finish_waiting) {
      slurm_cancel({st.finish.job});
      report.cancelled.push_back(st.finish.job);
    }
    write_script(farm_dir(dir) / "finish.sh", finish_script(job));
    std::vector<std::string> o = common_options(job);
    o.push_back("--job-name=plenillum-finish");
    o.push_back("--output=" + (farm_dir(dir) / "logs" / "finish-%j.log").string());
    std::string dep = finish_dependency(sub.array_job, st);
    if (!dep.empty()) {
      o.push_back("--dependency=" + dep);
      o.push_back("--kill-on-invalid-dep=yes");
    }
    sub.finish_job = slurm_submit(o, farm_dir(dir) / "finish.sh");
  }
  sub.time = now_seconds();
  if (!sub.array_job.empty() || !sub.finish_job.empty()) job.submissions.push_back(sub);
  write_farm_job(job, dir);
  return report;
}

bool same_plan(const FarmJob& a, const FarmJob& b) {
  if (a.renderer != b.renderer || a.width != b.width || a.height != b.height) return false;
  if (a.grid.n_theta != b.grid.n_theta || a.grid.n_phi != b.grid.n_phi ||
      a.grid.layout != b.grid.layout || a.shares.size() != b.shares.size())
    return false;
  for (size_t i = 0; i < a.shares.size(); ++i) {
    if (a.shares[i].first != b.shares[i].first || a.shares[i].last != b.shares[i].last)
      return false;
  }
  return true;
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string out(1, '\'');
  for (char c : text) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

FarmSubmitReport submit_farm_capture(const fs::path& capture_dir, FarmJob job) {
  const fs::path dir = fs::absolute(capture_dir);
  fs::create_directories(dir);
  if (fs::exists(farm_dir(dir) / "farm.json")) {
    FarmJob old = read_farm_job(dir);
    if (!same_plan(old, job)) {
      throw Error((farm_dir(dir) / "farm.json").string() + ": this capture is split into " +
                  std::to_string(old.shares.size()) + " shares of a " +
                  std::to_string(old.grid.n_theta) + "x" + std::to_string(old.grid.n_phi) +
                  " grid at " + std::to_string(old.width) + "x" + std::to_string(old.height) +
                  "; submit it again with the same settings (--shares " +
                  std::to_string(old.shares.size()) + ") or use another output folder");
    }
    job.submissions = old.submissions;
  }
  write_farm_job(job, dir);  // the status below reads the plan from the record
  return submit_missing(dir, std::move(job));
}

FarmSubmitReport resubmit_farm_capture(const fs::path& capture_dir) {
  const fs::path dir = fs::absolute(capture_dir);
  return submit_missing(dir, read_farm_job(dir));
}

}  // namespace plenillum
