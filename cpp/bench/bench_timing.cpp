// Repeated timing and the streaming read-bandwidth loop.
#include "bench/bench_timing.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstddef>
#include <vector>

namespace plenillum {

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

double best_ms(const std::function<void()>& fn, int min_runs, double min_seconds,
               int max_runs) {
  fn();  // warm caches, page in outputs, spin up the OpenMP pool
  std::vector<double> ms;
  const double start = now_seconds();
  while (int(ms.size()) < max_runs &&
         (int(ms.size()) < min_runs || now_seconds() - start < min_seconds)) {
    const double t0 = now_seconds();
    fn();
    ms.push_back((now_seconds() - t0) * 1e3);
  }
  return *std::min_element(ms.begin(), ms.end());
}

double best_ms_after(const std::function<void()>& before, const std::function<void()>& fn,
                     int min_runs, double min_seconds) {
  before();
  fn();
  std::vector<double> ms;
  const double start = now_seconds();
  while (int(ms.size()) < min_runs || now_seconds() - start < min_seconds) {
    before();
    const double t0 = now_seconds();
    fn();
    ms.push_back((now_seconds() - t0) * 1e3);
    if (ms.size() > 100) break;
  }
  return *std::min_element(ms.begin(), ms.end());
}

void evict_caches() {
  static std::vector<uint32_t> junk(size_t(1) << 28, 1u);  // 1 GiB
  static volatile uint32_t sink = 0;
  uint32_t total = 0;
#pragma omp parallel for schedule(static) reduction(+ : total)
  for (size_t i = 0; i < junk.size(); i += 16) total += junk[i];  // one load per cache line
  sink = sink + total;
}

double load_average() {
  double load = -1;
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

namespace {
// Sums one block; integer sums vectorise without reassociation flags.
uint32_t sum_block(const uint32_t* __restrict p, size_t n) {
  uint32_t total = 0;
  for (size_t i = 0; i < n; ++i) total += p[i];
  return total;
}
}  // namespace

Bandwidth measure_read_bandwidth(size_t bytes, size_t window_bytes) {
  constexpr size_t kBlock = 16384;  // 64 KiB blocks, handed out like the kernels' chunks
  const size_t window_blocks = std::max<size_t>(1, window_bytes / sizeof(uint32_t) / kBlock);
  const size_t windows = std::max<size_t>(1, bytes / (window_blocks * kBlock * sizeof(uint32_t)));
  const size_t words = windows * window_blocks * kBlock;
  std::vector<uint32_t> buffer(words);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < words; ++i) buffer[i] = uint32_t(i * 2654435761u);  // first touch
  Bandwidth bw;
  bw.buffer_bytes = words * sizeof(uint32_t);
  bw.window_bytes = window_blocks * kBlock * sizeof(uint32_t);
  bw.threads = omp_get_max_threads();
  double best = 1e30;
  volatile uint32_t sink = 0;
  // Windows are read in turn, so each was evicted by the others since its last read (when the
  // buffer is far beyond the cache); each window is timed alone, short enough to find moments
  // when no other process holds a core.
  for (int pass = 0; pass < 4; ++pass)
    for (size_t w = 0; w < windows; ++w) {
      const uint32_t* base = buffer.data() + w * window_blocks * kBlock;
      const double t0 = now_seconds();
      uint32_t total = 0;
#pragma omp parallel for schedule(dynamic, 8) reduction(+ : total)
      for (size_t b = 0; b < window_blocks; ++b) total += sum_block(base + b * kBlock, kBlock);
      best = std::min(best, now_seconds() - t0);
      sink = sink + total;
    }
  bw.bytes_per_second = double(bw.window_bytes) / best;
  return bw;
}

}  // namespace plenillum
