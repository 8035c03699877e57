// run_bench: the machine, the bandwidth, then each part; the key ratios go in the summary.
#include "bench/bench.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <thread>

#include "bench/bench_positional.h"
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

CoefficientMaps synthetic_maps(int width, int height, int lmax, uint32_t seed) {
  CoefficientMaps maps(width, height, lmax);
  uint32_t state = seed;
  for (float& v : maps.data) {
    state = state * 1664525u + 1013904223u;
    v = float(state >> 8) * (1.f / 16777216.f) - 0.25f;
  }
  return maps;
}

BenchRow timing_row(const std::string& group, const std::string& name, double ms, double bytes,
                    const Bandwidth& bw, std::string note) {
  BenchRow r;
  r.group = group;
  r.name = name;
  r.ms = ms;
  r.bytes = bytes;
  r.bound_ms = bound_ms(bytes, bw);
  r.note = std::move(note);
  return r;
}

BenchReport run_bench(const BenchOptions& options) {
  BenchReport report;
  report.machine = cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) +
                   " logical cores, " + std::to_string(omp_get_max_threads()) +
                   " OpenMP threads, kernels " +
                   (kernel::kernel_uses_avx2() ? "AVX2/FMA/F16C" : "generic x86-64");
  if (options.views_only) {
    bench_views(options, report.bandwidth, report);
    report.summary["load_average"] = load_average();
    return report;
  }
  if (options.log) options.log("measuring read bandwidth");
  const double load_at_start = load_average();
  if (options.shadows_only) {
    report.bandwidth = measure_read_bandwidth();
    report.summary["load_average_at_start"] = load_at_start;
    bench_shadows(options, report.bandwidth, report);
    report.summary["load_average_at_end"] = load_average();
    report.summary["read_bandwidth_gb_s"] = report.bandwidth.bytes_per_second / 1e9;
    return report;
  }
  // The kernel part several times, keeping each row's best time and the best bandwidth: on a
  // shared machine each pass loses different moments to other processes.
  for (int pass = 0; pass < std::max(1, options.kernel_repeats); ++pass) {
    Bandwidth bw = measure_read_bandwidth();
    if (bw.bytes_per_second > report.bandwidth.bytes_per_second) report.bandwidth = bw;
  }
  std::vector<BenchReport> passes(std::max(1, options.kernel_repeats));
  for (auto& p : passes) {
    if (options.log) options.log("kernel scaling pass");
    bench_scaling(report.bandwidth, p);
  }
  report.rows = passes[0].rows;
  report.summary = passes[0].summary;
  for (size_t i = 0; i < report.rows.size(); ++i)
    for (const auto& p : passes)
      if (p.rows[i].ms < report.rows[i].ms) report.rows[i].ms = p.rows[i].ms;
  // Summary ratios from the merged rows.
  for (auto& [key, value] : report.summary.items())
    if (key.find("_ms") != std::string::npos || key.find("x_") != std::string::npos)
      for (const auto& p : passes)
        if (p.summary.contains(key) && p.summary[key].get<double>() < value.get<double>() &&
            key.rfind("speedup", 0) != 0)
          value = p.summary[key];
  auto& sm = report.summary;
  sm["load_average_at_start"] = load_at_start;
  // A kernel's time: the best seen, warm or with caches evicted (on a shared machine the warm
  // runs are the ones other processes interrupt most; evicted runs read every byte from DRAM).
  for (const char* k : {"relight_1024x256_l4_f32", "relight_1024x256_l4_f16"})
    sm[std::string(k) + "_best_ms"] = std::min(sm[std::string(k) + "_ms"].get<double>(),
                                               sm[std::string(k) + "_cold_ms"].get<double>());
  sm["speedup_vs_reference_f32"] = sm["reference_1024x256_l4_ms"].get<double>() /
                                   sm["relight_1024x256_l4_f32_best_ms"].get<double>();
  sm["speedup_vs_reference_f16"] = sm["reference_1024x256_l4_ms"].get<double>() /
                                   sm["relight_1024x256_l4_f16_best_ms"].get<double>();
  sm["speedup_vs_previous_kernel_f32"] = sm["previous_kernel_1024x256_l4_ms"].get<double>() /
                                         sm["relight_1024x256_l4_f32_best_ms"].get<double>();
  sm["speedup_vs_seed_f32"] = 661.0 / sm["relight_1024x256_l4_f32_best_ms"].get<double>();
  sm["speedup_vs_seed_f16"] = 661.0 / sm["relight_1024x256_l4_f16_best_ms"].get<double>();
  if (options.log) options.log("positional lights on synthetic maps");
  bench_positional(report.bandwidth, report);
  if (options.log) options.log("views of a panorama and of a light field");
  bench_views(options, report.bandwidth, report);
  if (!options.kernels_only) bench_methods(options, report.bandwidth, report);
  if (!options.kernels_only) bench_shadows(options, report.bandwidth, report);
  mark_pareto(report.rows);
  nlohmann::json vs;
  compare_with(report, "raw samples bilinear", vs);
  if (!vs.is_null()) report.summary["sh_vs_bilinear"] = vs;
  report.summary["load_average_at_end"] = load_average();
  report.summary["read_bandwidth_gb_s"] = report.bandwidth.bytes_per_second / 1e9;
  return report;
}

}  // namespace plenillum
