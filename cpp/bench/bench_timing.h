// Timing for the benchmark: the median of repeated runs, and the machine's read bandwidth from a
// plain streaming loop measured in the same process, so kernel times are reported as ratios.
#pragma once

#include <cstddef>
#include <functional>

namespace plenillum {

// Best wall time in ms of fn() after one warm-up run; repeats at least min_runs times and until
// about min_seconds have passed (at most max_runs). The best, not the median: this machine is
// shared, and a run that lost its core to another process measures the other process.
double best_ms(const std::function<void()>& fn, int min_runs = 20, double min_seconds = 0.5,
               int max_runs = 300);
// The same with `before` run (untimed) ahead of every timed run, e.g. evict_caches.
double best_ms_after(const std::function<void()>& before, const std::function<void()>& fn,
                     int min_runs = 10, double min_seconds = 0.3);
// Streams 1 GiB of other data so the next run finds nothing of its inputs in any cache (this
// machine's last-level cache is large: maps of 80 MB are partly served from it when warm).
void evict_caches();
// The machine's 1-minute load average (what else was running during the bench).
double load_average();

struct Bandwidth {
  double bytes_per_second = 0;
  size_t buffer_bytes = 0;
  size_t window_bytes = 0;  // bytes per timed read
  int threads = 0;
};

// Reads a buffer of `bytes` (far beyond the last-level cache) window by window with every
// OpenMP thread, 64 KiB blocks handed out dynamically, summing so the loads cannot be dropped;
// the best window of four passes. Each window (by default the size of the 1024×256 l_max-4 maps)
// is timed alone: on a shared machine a long pass always includes moments without a core.
Bandwidth measure_read_bandwidth(size_t bytes = size_t(1) << 30,
                                 size_t window_bytes = size_t(64) << 20);

// Time to read `bytes` at the measured bandwidth, in ms.
inline double bound_ms(double bytes, const Bandwidth& bw) {
  return bytes / bw.bytes_per_second * 1e3;
}

}  // namespace plenillum
