// run_bench: the machine, the bandwidth, then each part; the key ratios go in the summary.
#include "bench/bench.h"

#include <omp.h>

#include <cmath>
#include <fstream>
#include <thread>

#include "relight/relight_kernel.h"

namespace plenillum {

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// The best method row at most as big and as slow as `than`, and how it compares.
void compare_with(const BenchReport& report, const std::string& than, nlohmann::json& out) {
  const BenchRow* base = nullptr;
  for (const auto& r : report.rows)
    if (r.group == "method" && r.name == than) base = &r;
  if (!base) return;
  const BenchRow* best = nullptr;
  for (const auto& r : report.rows)
    if (r.group == "method" && &r != base && r.name.rfind("raw samples", 0) != 0 &&
        r.ms <= base->ms && r.bytes <= base->bytes && (!best || r.psnr_db > best->psnr_db))
      best = &r;
  if (best)
    out = {{"baseline", than},
           {"baseline_psnr_db", base->psnr_db},
           {"best_at_no_more_ms_and_bytes", best->name},
           {"its_psnr_db", best->psnr_db},
           {"psnr_gain_db", best->psnr_db - base->psnr_db}};
}

}  // namespace

BenchReport run_bench(const BenchOptions& options) {
  BenchReport report;
  report.machine = cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) +
                   " logical cores, " + std::to_string(omp_get_max_threads()) +
                   " OpenMP threads, kernels " +
                   (kernel::kernel_uses_avx2() ? "AVX2/FMA/F16C" : "generic x86-64");
  if (options.log) options.log("measuring read bandwidth");
  report.summary["load_average_at_start"] = load_average();
  report.bandwidth = measure_read_bandwidth();
  bench_scaling(report.bandwidth, report);
  bench_methods(options, report.bandwidth, report);
  mark_pareto(report.rows);
  nlohmann::json vs;
  compare_with(report, "raw samples bilinear", vs);
  if (!vs.is_null()) report.summary["sh_vs_bilinear"] = vs;
  report.summary["load_average_at_end"] = load_average();
  report.summary["read_bandwidth_gb_s"] = report.bandwidth.bytes_per_second / 1e9;
  return report;
}

}  // namespace plenillum
