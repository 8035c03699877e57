// Submitting a farm capture to Slurm: one array job whose tasks are the shares still missing
// frames (each runs the ordinary capture command with --frames A-B into the shared capture
// folder), then, when the record asks for one, a finish job (depth pass, encode) that starts
// only after every share succeeded. Submitting again renders only what is missing.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "farm/farm_job.h"

namespace plenillum {

struct FarmSubmitReport {
  FarmSubmission submission;          // what was submitted now (empty ids: nothing)
  std::vector<int> already_done;      // shares whose frames are all there
  std::vector<int> still_in_queue;    // shares of earlier submissions still queued or running
  std::vector<std::string> cancelled; // earlier finish jobs withdrawn (a new one replaces them)
};

// Starts a farm capture in `capture_dir`, or continues the one there: the folder's farm.json,
// if any, must split the same grid into the same shares (Error otherwise, naming both); its
// submissions are kept so status and re-submission see earlier jobs. Writes the scripts and
// the record, then submits what is missing.
FarmSubmitReport submit_farm_capture(const std::filesystem::path& capture_dir, FarmJob job);

// Submits again what is missing, with the record's own commands (`plenillum farm resubmit`).
FarmSubmitReport resubmit_farm_capture(const std::filesystem::path& capture_dir);

// `text` quoted for a POSIX shell (single quotes).
std::string shell_quote(const std::string& text);

}  // namespace plenillum
