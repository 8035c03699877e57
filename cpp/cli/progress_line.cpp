// Progress line and SIGINT flag (see progress_line.h).
#include "cli/progress_line.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>

namespace plenillum::cli {

namespace {
std::atomic<bool> g_interrupted{false};
void on_sigint(int) { g_interrupted = true; }
}  // namespace

void install_interrupt_handler() { std::signal(SIGINT, on_sigint); }
bool interrupted() { return g_interrupted; }

ProgressFn progress_line(const std::string& label) {
  bool tty = ::isatty(STDERR_FILENO);
  auto last_pct = std::make_shared<int>(-1);
  return [label, tty, last_pct](long done, long total, const std::string& what) {
    int pct = total > 0 ? int(100 * done / total) : 100;
    if (tty) {
      std::fprintf(stderr, "\r%s: %ld/%ld (%d%%) %s\033[K", label.c_str(), done, total, pct,
                   what.c_str());
      if (done >= total) std::fputc('\n', stderr);
    } else if (pct / 10 != *last_pct / 10 || done >= total) {
      std::fprintf(stderr, "%s: %ld/%ld (%d%%) %s\n", label.c_str(), done, total, pct,
                   what.c_str());
    }
    *last_pct = pct;
    std::fflush(stderr);
    return !g_interrupted.load();
  };
}

}  // namespace plenillum::cli
