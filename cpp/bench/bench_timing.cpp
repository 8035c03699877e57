// Repeated timing and the streaming read-bandwidth loop.
#include "bench/bench_timing.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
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

double load_average() {
  double load = -1;
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

Bandwidth measure_read_bandwidth(size_t bytes) {
  const size_t words = bytes / sizeof(uint32_t);
  std::vector<uint32_t> buffer(words);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < words; ++i) buffer[i] = uint32_t(i * 2654435761u);  // first touch
  Bandwidth bw;
  bw.buffer_bytes = words * sizeof(uint32_t);
  bw.threads = omp_get_max_threads();
  double best = 1e30;
  volatile uint32_t sink = 0;
  for (int pass = 0; pass < 10; ++pass) {
    const double t0 = now_seconds();
    uint32_t total = 0;
    // Integer sums vectorise without reassociation flags; the same static split as the kernels.
#pragma omp parallel for schedule(static) reduction(+ : total)
    for (size_t i = 0; i < words; ++i) total += buffer[i];
    best = std::min(best, now_seconds() - t0);
    sink = sink + total;
  }
  bw.bytes_per_second = double(bw.buffer_bytes) / best;
  return bw;
}

}  // namespace plenillum
