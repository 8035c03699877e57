// `plenillum farm status`: the farm capture's state as text or JSON (see farm_command.h).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/farm_command.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

std::string indented(const std::string& text) {
  std::string out = "    ";
  for (char c : text) out += c == '\n' ? std::string("\n    ") : std::string(1, c);
  while (!out.empty() && (out.back() == ' ' || out.back() == '\n')) out.pop_back();
  return out;
}

}  // namespace

void print_status(const fs::path& dir, const FarmStatus& st) {
  int frames = st.job.grid.n_theta * st.job.grid.n_phi;
  std::printf("%s: %d frames in %zu shares (%s): %d done, %d running, %d queued, %d failed, "
              "%d missing\n",
              dir.c_str(), frames, st.shares.size(), st.job.scheduler.c_str(), st.done_frames,
              st.running_frames, st.queued_frames, st.failed_frames, st.missing_frames);
  if (!st.queue_error.empty()) std::printf("queue unknown: %s\n", st.queue_error.c_str());
  for (const ShareStatus& s : st.shares) {
    std::printf("share %d frames %d-%d: %s, %d/%d frames", s.index, s.frames.first,
                s.frames.last, to_string(s.state), s.done_frames,
                s.frames.last - s.frames.first + 1);
    if (!s.task.empty()) std::printf(", task %s", s.task.c_str());
    if (s.queued_seconds >= 0) std::printf(", started %.1f s after submission", s.queued_seconds);
    if (s.run_seconds >= 0) std::printf(", ran %.1f s", s.run_seconds);
    std::printf("\n");
    if (s.state == ShareState::failed) {
      std::printf("  missing frames %s; log %s:\n%s\n", index_list(s.missing_frames).c_str(),
                  s.log.c_str(), indented(s.log_tail).c_str());
    }
  }
  if (!st.finish.job.empty()) {
    std::printf("finish job %s: %s", st.finish.job.c_str(), st.finish.state.c_str());
    if (!st.finish.detail.empty()) std::printf(" (%s)", indented(st.finish.detail).c_str() + 4);
    std::printf("\n");
  }
  if (st.failed_frames + st.missing_frames > 0) {
    std::printf("submit what is missing again with: plenillum farm resubmit %s\n", dir.c_str());
  }
}

void print_status_json(const FarmStatus& st) {
  nlohmann::json shares = nlohmann::json::array();
  for (const ShareStatus& s : st.shares) {
    shares.push_back({{"index", s.index},
                      {"frames", {s.frames.first, s.frames.last}},
                      {"state", to_string(s.state)},
                      {"done_frames", s.done_frames},
                      {"missing_frames", s.missing_frames},
                      {"task", s.task},
                      {"log", s.log.string()},
                      {"log_tail", s.log_tail},
                      {"queued_seconds", s.queued_seconds},
                      {"run_seconds", s.run_seconds}});
  }
  nlohmann::json j = {
      {"frames", st.job.grid.n_theta * st.job.grid.n_phi},
      {"done", st.done_frames},
      {"running", st.running_frames},
      {"queued", st.queued_frames},
      {"failed", st.failed_frames},
      {"missing", st.missing_frames},
      {"complete", st.complete()},
      {"queue_error", st.queue_error},
      {"shares", shares},
      {"finish",
       {{"job", st.finish.job}, {"state", st.finish.state}, {"detail", st.finish.detail},
        {"log", st.finish.log.string()}}}};
  std::printf("%s\n", j.dump(1).c_str());
}

}  // namespace plenillum::cli
