// Slurm's own client commands, run as programs: sbatch to submit, squeue to see what is queued
// or running, scancel to withdraw a job. Nothing here talks to the scheduler another way, so
// whatever the user's cluster configures (accounts, partitions, QOS) applies as it would by hand.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace plenillum {

struct SlurmQueueEntry {
  std::string state;   // squeue's long state: PENDING, RUNNING, COMPLETING, …
  std::string reason;  // why it waits (Resources, Dependency, …), "None" when running
};

// Submits `script` with `options` (sbatch's own, e.g. --array=0,2) and returns the job id
// (`sbatch --parsable`). Throws Error with sbatch's message when it refuses.
std::string slurm_submit(const std::vector<std::string>& options,
                         const std::filesystem::path& script);

// The queued or running jobs among `job_ids`, one entry per array task: keyed "JOB_TASK" for
// an array's tasks and "JOB" for a plain job. Jobs that ended are absent. Throws Error if
// squeue cannot reach the controller.
std::map<std::string, SlurmQueueEntry> slurm_queue(const std::vector<std::string>& job_ids);

// scancel for these job ids (whole jobs or JOB_TASK); ids that already ended are ignored.
void slurm_cancel(const std::vector<std::string>& job_ids);

}  // namespace plenillum
