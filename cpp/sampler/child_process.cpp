// Child processes without a shell (see child_process.h). Between fork and exec only
// async-signal-safe calls are made, since the parent may have other threads.
#include "sampler/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <thread>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// argv as the C strings execv wants; the strings must outlive the call.
std::vector<char*> c_argv(const std::string& argv0, std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(argv0.c_str()));
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

// In the child: own process group, die with the parent, then exec. Never returns.
[[noreturn]] void exec_child(pid_t parent, const char* cwd, int out_fd, const char* exe,
                             char* const* argv) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
  if (out_fd >= 0) {
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(out_fd, STDERR_FILENO);
  }
  int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
  if (cwd && ::chdir(cwd) != 0) {
    const char msg[] = "plenillum: cannot enter the working folder\n";
    (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::execv(exe, argv);
  const char msg[] = "plenillum: cannot execute the program\n";
  (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
  ::_exit(127);
}

}  // namespace

ChildProcess::ChildProcess(const ChildSpec& spec) {
  std::string exe = spec.executable.string(), cwd = spec.working_dir.string();
  std::vector<std::string> args = spec.args;
  std::vector<char*> argv = c_argv(exe, args);
  int fd = ::open(spec.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error(spec.log_file.string() + ": cannot create the log file: " + std::strerror(errno));
  }
  pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid == 0)
    exec_child(parent, cwd.empty() ? nullptr : cwd.c_str(), fd, exe.c_str(), argv.data());
  int fork_errno = errno;
  ::close(fd);
  if (pid < 0) throw Error(exe + ": cannot start: fork failed: " + std::strerror(fork_errno));
  ::setpgid(pid, pid);  // also from the parent, so kill() works even before the child ran
  pid_ = pid;
  running_ = true;
}

ChildProcess::~ChildProcess() {
  if (running_) kill();
}

void ChildProcess::record_status(int raw) {
  running_ = false;
  status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
}

bool ChildProcess::running() {
  if (!running_) return false;
  int raw = 0;
  pid_t r = ::waitpid(pid_, &raw, WNOHANG);
  if (r == pid_) record_status(raw);
  if (r < 0 && errno == ECHILD) record_status(0xff00);  // reaped elsewhere: treat as failure
  return running_;
}

int ChildProcess::wait() {
  while (running_) {
    int raw = 0;
    pid_t r = ::waitpid(pid_, &raw, 0);
    if (r == pid_) record_status(raw);
    if (r < 0 && errno != EINTR) record_status(0xff00);
  }
  return status_;
}

void ChildProcess::kill() {
  if (!running()) return;
  ::kill(-pid_, SIGTERM);
  for (int i = 0; i < 40 && running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  if (running()) {
    ::kill(-pid_, SIGKILL);
    wait();
  }
}

std::optional<fs::path> find_executable(const std::string& name) {
  auto is_exec = [](const fs::path& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.empty()) return std::nullopt;
  if (name.find('/') != std::string::npos) {
    if (is_exec(name)) return fs::absolute(name);
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (is_exec(candidate)) return candidate;
  }
  return std::nullopt;
}

std::string tail_of_file(const fs::path& path, int max_lines) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 400) line = "…" + line.substr(line.size() - 400);
    lines.push_back(line);
    if (int(lines.size()) > max_lines) lines.pop_front();
  }
  std::string out;
  for (auto& l : lines) out += l + "\n";
  return out;
}

std::string run_and_capture(const fs::path& executable, const std::vector<std::string>& args,
                            const std::string& what) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(what + ": cannot create a pipe");
  std::string exe = executable.string();
  std::vector<std::string> a = args;
  std::vector<char*> argv = c_argv(exe, a);
  pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid == 0) exec_child(parent, nullptr, fds[1], exe.c_str(), argv.data());
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    throw Error(what + ": cannot start " + exe);
  }
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    out.append(buf, size_t(n));
  }
  ::close(fds[0]);
  int raw = 0;
  while (::waitpid(pid, &raw, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) != 0) {
    throw Error(what + ": " + exe + " failed (status " + std::to_string(WEXITSTATUS(raw)) + "):\n" +
                out);
  }
  return out;
}

}  // namespace plenillum
