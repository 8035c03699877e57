// PovrayPool: runs POV-Ray over runs of consecutive frames (animation mode, frame_number = grid
// index), several processes at once, each in its own temporary folder, and hands each frame to
// the caller as soon as POV-Ray has finished it. POV-Ray opens a frame's file when it starts the
// frame and renders frames in order, so a frame is finished once the next frame's file exists or
// the process has exited successfully. One POV-Ray process renders many frames, which saves its
// start-up time (~0.5 s) on every frame but the first.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace plenillum {

struct PovrayInvocation {
  std::filesystem::path executable;                  // resolved path
  std::filesystem::path scene;                       // the wrapper scene
  std::vector<std::filesystem::path> library_paths;  // +L
  std::vector<std::string> declares;                 // NAME=VALUE
  std::string source_scene;                          // named in error messages
  int threads = 1;                                   // +WT per process
};

struct PovrayRun {
  int first = 0, last = 0;  // frame_number range, inclusive
  int width = 0, height = 0;
};

// Consecutive runs of at most `max_frames` frames covering `indices` (sorted, distinct).
std::vector<PovrayRun> split_into_runs(const std::vector<int>& indices, int max_frames, int width,
                                       int height);

class PovrayPool {
 public:
  PovrayPool(PovrayInvocation invocation, std::filesystem::path work_dir, int max_processes);

  // Runs every run. on_frame(index, file) is called for each finished frame (the file may be
  // moved away); tick() is called about every 50 ms while waiting (it may throw to cancel).
  // On failure or an exception, every process still running is killed and its files removed.
  void run(const std::vector<PovrayRun>& runs,
           const std::function<void(int index, const std::filesystem::path& file)>& on_frame,
           const std::function<void()>& tick);

  int processes_started() const { return processes_started_; }

 private:
  PovrayInvocation invocation_;
  std::filesystem::path work_dir_;
  int max_processes_;
  int processes_started_ = 0;
};

}  // namespace plenillum
