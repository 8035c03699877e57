// The state of a farm capture from its frames, its logs and Slurm's queue (see farm_status.h).
#include "farm/farm_status.h"

#include <fstream>
#include <map>
#include <regex>

#include "capture/manifest.h"
#include "farm/slurm.h"
#include "image/image_io.h"
#include "sampler/child_process.h"
#include "sampler/povray_driver.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

using Queue = std::map<std::string, SlurmQueueEntry>;

// The file by which a renderer's sampler records that a probe found a direction black:
// frame_0007.exr.skipped (POV-Ray driver), frame_0007.skip.json (the Blender add-on).
fs::path skip_marker(const fs::path& dir, const std::string& renderer, const FrameEntry& f) {
  if (renderer == "blender") return dir / (fs::path(f.file).stem().string() + ".skip.json");
  return dir / (f.file + kSkipMarkerSuffix);
}

// A frame counts as done when its file is there with the capture's size (frames are renamed
// into place only when complete, so decoding every pixel of a large capture is not needed),
// or when a probe found its direction black.
bool frame_done(const fs::path& dir, const std::string& renderer, const FrameEntry& f, int width,
                int height) {
  if (fs::exists(skip_marker(dir, renderer, f))) return true;
  std::error_code ec;
  if (!fs::is_regular_file(dir / f.file, ec)) return false;
  try {
    ImageSpecInfo spec = read_image_spec(dir / f.file);
    return spec.width == width && spec.height == height && spec.channels >= 3;
  } catch (const Error&) {
    return false;
  }
}

// The share script's own "start"/"end" lines (farm_submit.cpp writes them).
struct LogTimes {
  double start = -1, end = -1;
  int exit_status = -1;
};

LogTimes read_log_times(const fs::path& log) {
  static const std::regex start(R"(^plenillum-farm: .* start ([0-9.]+))");
  static const std::regex end(R"(^plenillum-farm: .* end ([0-9.]+) exit (\d+))");
  LogTimes t;
  std::ifstream in(log);
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (std::regex_search(line, m, start)) t.start = std::stod(m[1]);
    if (std::regex_search(line, m, end)) {
      t.end = std::stod(m[1]);
      t.exit_status = std::stoi(m[2]);
    }
  }
  return t;
}

const FarmSubmission* latest_submission_of(const FarmJob& job, int share) {
  for (auto it = job.submissions.rbegin(); it != job.submissions.rend(); ++it) {
    for (int s : it->shares)
      if (s == share) return &*it;
  }
  return nullptr;
}

ShareState queued_state(const SlurmQueueEntry& e) {
  return e.state == "PENDING" || e.state == "SUSPENDED" || e.state == "REQUEUED"
             ? ShareState::queued
             : ShareState::running;
}

void fill_share_state(const fs::path& dir, const FarmJob& job, const Queue& queue,
                      ShareStatus& s) {
  const FarmSubmission* sub = latest_submission_of(job, s.index);
  if (sub) {
    s.task = sub->array_job + "_" + std::to_string(s.index);
    fs::path log = share_log_path(dir, s.index, sub->array_job);
    if (fs::exists(log)) {
      s.log = log;
      LogTimes t = read_log_times(log);
      if (t.start >= 0) s.queued_seconds = t.start - sub->time;
      if (t.end >= 0) s.run_seconds = t.end - t.start;
    }
  }
  auto q = queue.find(s.task);
  if (s.missing_frames.empty()) {
    s.state = ShareState::done;
  } else if (sub && q != queue.end()) {
    s.state = queued_state(q->second);
  } else if (!s.log.empty()) {
    s.state = ShareState::failed;
    s.log_tail = tail_of_file(s.log, 3);
  } else {
    s.state = ShareState::missing;
  }
}

void count_frames(FarmStatus& st) {
  for (const ShareStatus& s : st.shares) {
    st.done_frames += s.done_frames;
    int open = int(s.missing_frames.size());
    switch (s.state) {
      case ShareState::done:
      case ShareState::missing: st.missing_frames += open; break;
      case ShareState::running: st.running_frames += open; break;
      case ShareState::queued: st.queued_frames += open; break;
      case ShareState::failed: st.failed_frames += open; break;
    }
  }
}

FinishStatus finish_status(const fs::path& dir, const FarmJob& job, const Queue& queue) {
  FinishStatus f;
  f.state = "none";
  for (auto it = job.submissions.rbegin(); it != job.submissions.rend(); ++it) {
    if (it->finish_job.empty()) continue;
    f.job = it->finish_job;
    f.log = finish_log_path(dir, f.job);
    auto q = queue.find(f.job);
    LogTimes t = read_log_times(f.log);
    if (q != queue.end()) {
      f.state = queued_state(q->second) == ShareState::queued ? "queued" : "running";
      f.detail = q->second.reason;
    } else if (t.exit_status == 0) {
      f.state = "done";
    } else if (fs::exists(f.log)) {
      f.state = "failed";
      f.detail = tail_of_file(f.log, 3);
    } else {
      // Never started: Slurm withdrew it when a share failed (--kill-on-invalid-dep).
      f.state = "cancelled";
    }
    break;
  }
  return f;
}

}  // namespace

const char* to_string(ShareState state) {
  switch (state) {
    case ShareState::done: return "done";
    case ShareState::running: return "running";
    case ShareState::queued: return "queued";
    case ShareState::failed: return "failed";
    case ShareState::missing: return "missing";
  }
  return "?";
}

fs::path share_log_path(const fs::path& capture_dir, int share, const std::string& array_job) {
  return farm_dir(capture_dir) / "logs" /
         ("share-" + std::to_string(share) + "-" + array_job + ".log");
}

fs::path finish_log_path(const fs::path& capture_dir, const std::string& job) {
  return farm_dir(capture_dir) / "logs" / ("finish-" + job + ".log");
}

FarmStatus farm_status(const fs::path& capture_dir) {
  const fs::path dir = fs::absolute(capture_dir);
  FarmStatus st;
  st.job = read_farm_job(dir);
  std::vector<std::string> ids;
  for (const auto& s : st.job.submissions) {
    ids.push_back(s.array_job);
    if (!s.finish_job.empty()) ids.push_back(s.finish_job);
  }
  Queue queue;
  try {
    queue = slurm_queue(ids);
  } catch (const Error& e) {
    st.queue_error = e.what();
  }
  SphereGrid grid(st.job.grid);
  std::vector<FrameEntry> frames = frame_entries_for_grid(grid, povray_frame());
  for (size_t i = 0; i < st.job.shares.size(); ++i) {
    ShareStatus s;
    s.index = int(i);
    s.frames = st.job.shares[i];
    for (int f = s.frames.first; f <= s.frames.last; ++f) {
      if (frame_done(dir, st.job.renderer, frames[size_t(f)], st.job.width, st.job.height)) {
        ++s.done_frames;
      } else {
        s.missing_frames.push_back(f);
      }
    }
    fill_share_state(dir, st.job, queue, s);
    st.shares.push_back(std::move(s));
  }
  count_frames(st);
  st.finish = finish_status(dir, st.job, queue);
  return st;
}

}  // namespace plenillum
