// Timing for the benchmark: the median of repeated runs, and the machine's read bandwidth from a
// plain streaming loop measured in the same process, so kernel times are reported as ratios.
#pragma once

#include <cstddef>
#include <functional>

namespace plenillum {

// Best wall time in ms of fn() after one warm-up run; repeats at least min_runs times and until
// about min_seconds have passed (at most max_runs). The best, not the median: this machine is
// shared, and a run that lost its core to another process measures the other process.
double best_ms(const std::function<void()>& fn, int min_runs = 10, double min_seconds = 0.3,
               int max_runs = 300);
// The machine's 1-minute load average (what else was running during the bench).
double load_average();

struct Bandwidth {
  double bytes_per_second = 0;
  size_t buffer_bytes = 0;
  int threads = 0;
};

// Reads a buffer of `bytes` (far larger than the caches) with every OpenMP thread, summing it
// so the loads cannot be dropped; the best of several passes.
Bandwidth measure_read_bandwidth(size_t bytes = size_t(256) << 20);

// Time to read `bytes` at the measured bandwidth, in ms.
inline double bound_ms(double bytes, const Bandwidth& bw) {
  return bytes / bw.bytes_per_second * 1e3;
}

}  // namespace plenillum
