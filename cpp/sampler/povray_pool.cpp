// Parallel POV-Ray runs with frame-by-frame hand-over (see povray_pool.h).
#include "sampler/povray_pool.h"

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <regex>
#include <system_error>
#include <thread>

#include "sampler/child_process.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// POV-Ray 3.7 gives up ("Timed out waiting for worker thread startup") when its render threads
// take more than a few seconds to start, which happens on a loaded machine. Such a run rendered
// nothing wrong: its remaining frames are run again, a few times at most.
constexpr int kStartupRetries = 3;
constexpr const char* kStartupTimeout = "Timed out waiting for worker thread startup";

struct Queued {
  PovrayRun run;
  int attempt = 0;
};

struct Running {
  PovrayRun run;
  int attempt = 0;
  fs::path dir, log;
  int next = 0;  // the next frame to hand over
  std::unique_ptr<ChildProcess> child;
};

std::vector<std::string> povray_args(const PovrayInvocation& inv, const PovrayRun& run,
                                     const fs::path& dir) {
  std::vector<std::string> a = {"+I" + inv.scene.string(),
                                "+O" + (dir / "f_.exr").string(),
                                "+FE",
                                "+W" + std::to_string(run.width),
                                "+H" + std::to_string(run.height),
                                "-D",
                                "-A",
                                "-P",
                                "-X",
                                "-V",  // no display, anti-aliasing, pause, key abort, progress
                                "+WT" + std::to_string(inv.threads)};
  if (run.first == run.last) {
    // POV-Ray takes +KFI k +KFF k with k = 0 or 1 (its defaults) as "no animation" and renders
    // frame_number 0: frame 1 alone came out as frame 0. A two-frame animation cut to its first
    // frame (+SF/+EF) renders frame k as frame k, whatever k.
    const std::string k = std::to_string(run.first);
    for (const std::string& flag :
         {"+KFI" + k, "+KFF" + std::to_string(run.first + 1), "+SF" + k, "+EF" + k})
      a.push_back(flag);
  } else {
    a.push_back("+KFI" + std::to_string(run.first));
    a.push_back("+KFF" + std::to_string(run.last));
  }
  for (const auto& lib : inv.library_paths) a.push_back("+L" + lib.string());
  for (const auto& d : inv.declares) a.push_back("Declare=" + d);
  return a;
}

// POV-Ray does not number the file of a run that is not an animation: f_.exr (every run is one
// now, see povray_args; kept for POV-Ray builds that name a one-frame subset so).
constexpr int kUnnumbered = -1;

// The frame files POV-Ray has opened so far in `dir`, by frame number.
std::map<int, fs::path> frame_files(const fs::path& dir) {
  static const std::regex name(R"(f_(\d*)\.exr)");
  std::map<int, fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    std::string file = e.path().filename().string();
    if (std::regex_match(file, m, name)) {
      files[m[1].length() ? std::stoi(m[1]) : kUnnumbered] = e.path();
    }
  }
  return files;
}

// Hands over every frame of `r` that is finished; `exited_ok` means all opened frames are.
void collect(Running& r, bool exited_ok,
             const std::function<void(int, const fs::path&)>& on_frame) {
  auto files = frame_files(r.dir);
  while (r.next <= r.run.last) {
    auto it = files.find(r.next);
    if (it == files.end()) it = files.find(kUnnumbered);
    if (it == files.end()) break;
    if (!exited_ok && files.find(r.next + 1) == files.end()) break;  // still rendering
    on_frame(r.next, it->second);
    ++r.next;
  }
}

std::string failure_message(const PovrayInvocation& inv, const Running& r) {
  std::string frames = r.run.first == r.run.last ? "frame " + std::to_string(r.run.first)
                                                 : "frames " + std::to_string(r.run.first) + "-" +
                                                       std::to_string(r.run.last);
  std::string why = r.child->exit_status() == 0
                        ? "exited without writing frame " + std::to_string(r.next)
                        : "failed (exit status " + std::to_string(r.child->exit_status()) + ")";
  return inv.source_scene + ": POV-Ray " + why + " rendering " + frames +
         ". The end of its output:\n" + tail_of_file(r.log, 12);
}

}  // namespace

std::vector<PovrayRun> split_into_runs(const std::vector<int>& indices, int max_frames, int width,
                                       int height) {
  std::vector<PovrayRun> runs;
  for (int i : indices) {
    if (!runs.empty() && runs.back().last == i - 1 &&
        runs.back().last - runs.back().first + 1 < max_frames) {
      runs.back().last = i;
    } else {
      runs.push_back({i, i, width, height});
    }
  }
  return runs;
}

PovrayPool::PovrayPool(PovrayInvocation invocation, fs::path work_dir, int max_processes)
    : invocation_(std::move(invocation)),
      work_dir_(std::move(work_dir)),
      max_processes_(std::max(1, max_processes)) {}

void PovrayPool::run(const std::vector<PovrayRun>& runs,
                     const std::function<void(int, const fs::path&)>& on_frame,
                     const std::function<void()>& tick) {
  std::deque<Queued> pending;
  for (const PovrayRun& run : runs) pending.push_back({run});
  std::vector<Running> running;
  auto remove_dir = [](const fs::path& dir) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  };
  try {
    while (!pending.empty() || !running.empty()) {
      while (!pending.empty() && int(running.size()) < max_processes_) {
        Running r;
        r.run = pending.front().run;
        r.attempt = pending.front().attempt;
        pending.pop_front();
        r.next = r.run.first;
        r.dir = work_dir_ / ("run" + std::to_string(processes_started_));
        r.log = r.dir / "povray.log";
        fs::create_directories(r.dir);
        r.child = std::make_unique<ChildProcess>(ChildSpec{
            invocation_.executable, povray_args(invocation_, r.run, r.dir), r.dir, r.log});
        ++processes_started_;
        running.push_back(std::move(r));
      }
      for (size_t k = 0; k < running.size();) {
        Running& r = running[k];
        bool alive = r.child->running();
        collect(r, !alive && r.child->succeeded(), on_frame);
        if (alive) {
          ++k;
          continue;
        }
        if (!r.child->succeeded() && r.attempt < kStartupRetries &&
            tail_of_file(r.log, 12).find(kStartupTimeout) != std::string::npos) {
          PovrayRun rest = r.run;
          rest.first = r.next;  // the frames already handed over stay done
          pending.push_front({rest, r.attempt + 1});
          remove_dir(r.dir);
          running.erase(running.begin() + long(k));
          continue;
        }
        if (!r.child->succeeded() || r.next <= r.run.last)
          throw Error(failure_message(invocation_, r));
        remove_dir(r.dir);
        running.erase(running.begin() + long(k));
      }
      if (tick) tick();
      if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } catch (...) {
    for (auto& r : running) {
      r.child->kill();
      remove_dir(r.dir);
    }
    throw;
  }
}

}  // namespace plenillum
