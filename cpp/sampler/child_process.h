// ChildProcess: one external program (a renderer) run without a shell, in its own process group
// and working folder, with stdout and stderr going to a log file. The destructor kills and reaps
// a child that is still running, so an exception or a cancel never leaves a renderer behind;
// the child is also killed if this process dies (PR_SET_PDEATHSIG).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace plenillum {

struct ChildSpec {
  std::filesystem::path executable;  // a path, not looked up on PATH (see find_executable)
  std::vector<std::string> args;     // argv[1...]
  std::filesystem::path working_dir;
  std::filesystem::path log_file;  // stdout and stderr, truncated on start
};

class ChildProcess {
 public:
  explicit ChildProcess(const ChildSpec& spec);  // starts it; throws Error if fork fails
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Non-blocking: true while the child runs.
  bool running();
  // Blocks until the child ends; returns its exit status.
  int wait();
  // The exit status once it ended: the exit code, or 128 + the signal that killed it.
  int exit_status() const { return status_; }
  bool succeeded() const { return !running_ && status_ == 0; }
  // SIGTERM to its process group, SIGKILL after a grace period, then reaps it.
  void kill();
  pid_t pid() const { return pid_; }

 private:
  void record_status(int raw_status);
  pid_t pid_ = -1;
  bool running_ = false;
  int status_ = -1;
};

// The full path of `name` (looked up on PATH unless it contains '/'), if it is an executable file.
std::optional<std::filesystem::path> find_executable(const std::string& name);

// The last `max_lines` lines of a text file ("" if it cannot be read).
std::string tail_of_file(const std::filesystem::path& path, int max_lines);

// Runs a program to completion and returns its combined stdout+stderr; throws Error naming
// `what` if it cannot start or exits with a non-zero status.
std::string run_and_capture(const std::filesystem::path& executable,
                            const std::vector<std::string>& args, const std::string& what);

}  // namespace plenillum
