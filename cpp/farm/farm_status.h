// Where a farm capture stands, read from the capture folder itself (which frames exist with the
// capture's size, which directions a probe skipped), the shares' Slurm logs and Slurm's queue.
// The record (farm.json) only says which frames each share owns and which jobs were submitted.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "farm/farm_job.h"

namespace plenillum {

enum class ShareState {
  done,     // every frame of the share is in the capture folder
  running,  // its task runs now
  queued,   // its task waits in the queue (resources, a hold, …)
  failed,   // its task ended and frames are still missing: its log says why
  missing,  // never ran: not submitted yet, or withdrawn before it started
};
const char* to_string(ShareState state);

struct ShareStatus {
  int index = 0;
  FrameShare frames;
  int done_frames = 0;
  std::vector<int> missing_frames;  // grid indices without a frame (nor a probe's skip marker)
  ShareState state = ShareState::missing;
  std::string task;                 // Slurm "JOB_TASK" of its latest submission, "" if none
  std::filesystem::path log;        // that task's log, "" if it never started
  std::string log_tail;             // the log's last lines, for a failed share
  double queued_seconds = -1;       // submission to start (the scheduler's overhead), -1: unknown
  double run_seconds = -1;          // start to end of the share's script, -1: not ended
};

struct FinishStatus {
  std::string job;             // "" when no finish job was ever submitted
  std::string state;           // done | running | queued | failed | cancelled | none
  std::string detail;          // squeue's reason, or the log's last lines
  std::filesystem::path log;
};

struct FarmStatus {
  FarmJob job;
  std::vector<ShareStatus> shares;
  FinishStatus finish;
  int done_frames = 0, running_frames = 0, queued_frames = 0, failed_frames = 0,
      missing_frames = 0;
  std::string queue_error;  // squeue's failure, if the queue could not be read
  bool complete() const { return done_frames == job.grid.n_theta * job.grid.n_phi; }
};

// Throws Error if the folder holds no farm record.
FarmStatus farm_status(const std::filesystem::path& capture_dir);

// The log of share `share` of array job `array_job`, and of the finish job.
std::filesystem::path share_log_path(const std::filesystem::path& capture_dir, int share,
                                     const std::string& array_job);
std::filesystem::path finish_log_path(const std::filesystem::path& capture_dir,
                                      const std::string& job);

}  // namespace plenillum
