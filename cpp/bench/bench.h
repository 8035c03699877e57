// plenillum bench: run time against error for every relighting method, sampling density,
// kernel scaling against the machine's read bandwidth, a reference implementation to beat, and
// what skipping (probe, lower-order tiles, empty tiles) saves. bench/README.md shows a run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/bench_timing.h"
#include "codec/coefficient_maps.h"

namespace plenillum {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

struct BenchRow {
  std::string group;  // method, density, scaling, reference, skip
  std::string name;
  double ms = kNoValue;        // relight (or capture, for probe rows) time
  double psnr_db = kNoValue;   // against POV-Ray renders at off-grid lights
  double bytes = kNoValue;     // what the method stores
  double bound_ms = kNoValue;  // bytes the kernel must read ÷ measured read bandwidth
  bool pareto = false;         // method rows: not beaten in both ms and PSNR by another
  bool pareto_bytes = false;   // method rows: not beaten in both bytes and PSNR by another
  std::string note;
};

// Maps of uniform values in [-0.25, 0.75) from a fixed linear congruential sequence: the timing
// rows' stand-in for real maps (the kernels' time does not depend on the values).
CoefficientMaps synthetic_maps(int width, int height, int lmax, uint32_t seed);

// A timing row (no PSNR): `bytes` the kernel reads, its bound from the measured bandwidth.
BenchRow timing_row(const std::string& group, const std::string& name, double ms, double bytes,
                    const Bandwidth& bw, std::string note = "");

struct BenchOptions {
  std::filesystem::path out_dir = "out/bench";  // captures, references and scratch are cached here
  std::filesystem::path scene;                  // empty: the bundled attic
  int width = 256, height = 128;                // capture size
  bool quick = false;                           // skip the 400/800-direction captures
  bool kernels_only = false;                    // bandwidth, scaling and reference rows only
  bool shadows_only = false;                    // bandwidth and the shadow-layer rows only
  std::filesystem::path shadow_capture;         // the shadow rows' capture; empty: the bench's 10x20
  bool views_only = false;                      // the view rows only
  std::filesystem::path view_pif;               // also time a view of this panorama .pif
  int kernel_repeats = 3;  // kernel rows and bandwidth: best of this many passes (shared machine)
  std::function<void(const std::string&)> log;
};

struct BenchReport {
  Bandwidth bandwidth;
  std::vector<BenchRow> rows;
  nlohmann::json summary = nlohmann::json::object();  // the key ratios
  std::string machine;                                // CPU model and cores
};

BenchReport run_bench(const BenchOptions& options);

// Parts of the run (bench_*.cpp), each appending rows.
struct BenchScene;
void bench_methods(const BenchOptions& options, const Bandwidth& bw, BenchReport& report);
void bench_scaling(const Bandwidth& bw, BenchReport& report);
// Rows of group "shadow" (bench_shadows.cpp): the shadow layer, its parts' bytes, its ablation.
void bench_shadows(const BenchOptions& options, const Bandwidth& bw, BenchReport& report);
void bench_views(const BenchOptions& options, const Bandwidth& bw, BenchReport& report);

// Marks pareto / pareto_bytes on the method rows.
void mark_pareto(std::vector<BenchRow>& rows);
nlohmann::json to_json(const BenchReport& report);
std::string format_table(const BenchReport& report);

}  // namespace plenillum
