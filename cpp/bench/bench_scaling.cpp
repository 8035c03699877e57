// Kernel scaling on synthetic coefficient maps (timing does not depend on content): relight time
// against image size, number of directional lights and l_max, float32 and float16, each against
// the bandwidth bound; the reference implementation and the seed's figure as rows to beat.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "bench/bench.h"
#include "bench/reference_relight.h"
#include "relight/half_maps.h"
#include "relight/relight.h"

namespace plenillum {

namespace {

constexpr double kSeedMs = 661;  // the seed: 1024×256 relit in 0.661 s, decompression included

std::vector<Light> synthetic_lights(int n) {
  std::vector<Light> lights(n);
  for (int i = 0; i < n; ++i) {
    double t = (i + 0.37) / n, phi = i * 2.399963 + 0.3;  // a Fibonacci spiral, off-axis
    double y = 1 - 2 * t, r = std::sqrt(1 - y * y);
    lights[i].direction = {r * std::cos(phi), y, r * std::sin(phi)};
    lights[i].color = {1.f, 0.9f, 0.8f};
    lights[i].intensity = 1.0 / n;
  }
  return lights;
}

double map_bytes(const CoefficientMaps& m, int bytes_per_value) {
  return double(m.data.size()) * bytes_per_value;
}

std::string size_name(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

BenchRow kernel_row(const std::string& name, double ms, double bytes, const Bandwidth& bw,
                    std::string note = "") {
  return timing_row("scaling", name, ms, bytes, bw, std::move(note));
}

}  // namespace

void bench_scaling(const Bandwidth& bw, BenchReport& report) {
  auto lights4 = synthetic_lights(4);
  // Image size at l_max 4, float32 and float16.
  for (auto [w, h] : {std::pair{256, 128}, {512, 256}, {1024, 256}, {1024, 512}, {2048, 512}}) {
    CoefficientMaps maps = synthetic_maps(w, h, 4, 12345);
    HalfCoefficientMaps half = to_half(maps);
    Image out;
    double f32 = best_ms([&] { apply_weights(maps, fold_directional_lights(lights4, 4), out); });
    double f16 = best_ms([&] { apply_weights(half, fold_directional_lights(lights4, 4), out); });
    report.rows.push_back(kernel_row("size " + size_name(w, h) + " l4 float32", f32,
                                     map_bytes(maps, 4), bw,
                                     std::to_string(maps.pixels() / 1024) + " Kpx"));
    report.rows.push_back(kernel_row("size " + size_name(w, h) + " l4 float16", f16,
                                     map_bytes(maps, 2), bw));
    if ((w == 1024 && h == 256) || (w == 1024 && h == 512)) {
      // Cold: nothing of the maps in any cache, every byte from DRAM (what the bound assumes).
      ChannelWeights cw = fold_directional_lights(lights4, 4);
      double cold32 = best_ms_after(evict_caches, [&] { apply_weights(maps, cw, out); });
      double cold16 = best_ms_after(evict_caches, [&] { apply_weights(half, cw, out); });
      report.rows.push_back(kernel_row("size " + size_name(w, h) + " l4 float32, caches evicted",
                                       cold32, map_bytes(maps, 4), bw));
      report.rows.push_back(kernel_row("size " + size_name(w, h) + " l4 float16, caches evicted",
                                       cold16, map_bytes(maps, 2), bw));
      const std::string key = "relight_" + size_name(w, h) + "_l4_";
      report.summary[key + "f32_cold_ms"] = cold32;
      report.summary[key + "f32_cold_x_bound"] = cold32 / bound_ms(map_bytes(maps, 4), bw);
      report.summary[key + "f16_cold_ms"] = cold16;
      report.summary[key + "f16_cold_x_f16_bound"] = cold16 / bound_ms(map_bytes(maps, 2), bw);
    }
    if (w == 1024 && h == 256) {
      report.summary["relight_1024x256_l4_f32_ms"] = f32;
      report.summary["relight_1024x256_l4_f32_x_bound"] = f32 / bound_ms(map_bytes(maps, 4), bw);
      report.summary["relight_1024x256_l4_f16_ms"] = f16;
      report.summary["relight_1024x256_l4_f16_x_f32_bound"] =
          f16 / bound_ms(map_bytes(maps, 4), bw);
      report.summary["relight_1024x256_l4_f16_x_f16_bound"] =
          f16 / bound_ms(map_bytes(maps, 2), bw);
      report.summary["speedup_vs_seed_f32"] = kSeedMs / f32;
      report.summary["speedup_vs_seed_f16"] = kSeedMs / f16;
      // The reference implementation, same inputs, same binary.
      Image ref_out;
      ChannelWeights weights = fold_directional_lights(lights4, 4);
      double ref = best_ms([&] { reference_apply_weights(maps, weights, ref_out); }, 3, 0.5, 5);
      BenchRow r = kernel_row("reference (per pixel, double, 1 thread, no SIMD) 1024x256 l4",
                              ref, map_bytes(maps, 4), bw);
      r.group = "reference";
      report.rows.push_back(r);
      report.summary["reference_1024x256_l4_ms"] = ref;
      report.summary["speedup_vs_reference_f32"] = ref / f32;
      report.summary["speedup_vs_reference_f16"] = ref / f16;
      double prev = best_ms([&] { previous_apply_weights(maps, weights, ref_out); });
      BenchRow pr = kernel_row("previous kernel (main before the bench) 1024x256 l4", prev,
                               map_bytes(maps, 4), bw);
      pr.group = "reference";
      report.rows.push_back(pr);
      report.summary["previous_kernel_1024x256_l4_ms"] = prev;
      BenchRow seed;
      seed.group = "reference";
      seed.name = "seed (Wong et al. 2002) 1024x256, decompression included";
      seed.ms = kSeedMs;
      seed.note = "quoted, not measured";
      report.rows.push_back(seed);
    }
    if (w == 1024 && h == 512) {
      report.summary["preview_1024x512_l4_f32_ms"] = f32;
      report.summary["preview_1024x512_l4_f16_ms"] = f16;
    }
  }
  // Number of directional lights: the fold makes the per-pixel work independent of it.
  {
    CoefficientMaps maps = synthetic_maps(1024, 256, 4, 12345);
    Image out;
    for (int n : {1, 4, 16, 64, 256, 1024}) {
      auto lights = synthetic_lights(n);
      double ms = best_ms([&] { apply_weights(maps, fold_directional_lights(lights, 4), out); });
      double fold = best_ms([&] { fold_directional_lights(lights, 4); });
      char note[64];
      std::snprintf(note, sizeof note, "fold alone %.4f ms", fold);
      report.rows.push_back(kernel_row("lights " + std::to_string(n) + " directional 1024x256 l4",
                                       ms, map_bytes(maps, 4), bw, note));
    }
  }
  // l_max: the bytes read grow as (l_max+1)².
  for (int lmax = 1; lmax <= 8; ++lmax) {
    CoefficientMaps maps = synthetic_maps(1024, 256, lmax, 12345);
    Image out;
    double ms = best_ms([&] { apply_weights(maps, fold_directional_lights(lights4, lmax), out); });
    report.rows.push_back(kernel_row("lmax " + std::to_string(lmax) + " 1024x256 float32", ms,
                                     map_bytes(maps, 4), bw));
  }
  // The streaming loop itself on the l_max-4 maps' byte count, as a sanity row (ratio ≈ 1).
  BenchRow stream;
  stream.group = "scaling";
  stream.name = "read bandwidth (plain streaming loop)";
  stream.bytes = double(bw.window_bytes);
  stream.ms = stream.bound_ms = bound_ms(stream.bytes, bw);
  char note[160];
  std::snprintf(note, sizeof note, "%.2f GB/s, %d threads, %zu MB windows of a %zu MB buffer",
                bw.bytes_per_second / 1e9, bw.threads, bw.window_bytes >> 20, bw.buffer_bytes >> 20);
  stream.note = note;
  report.rows.insert(report.rows.begin(), stream);
  // The same loop on a buffer the last-level cache can hold, to show what "warm" rows see.
  Bandwidth cached = measure_read_bandwidth(size_t(32) << 20, size_t(32) << 20);
  BenchRow warm = stream;
  warm.name = "read bandwidth, 32 MB buffer (cache-resident)";
  warm.bytes = double(cached.buffer_bytes);
  warm.ms = bound_ms(warm.bytes, cached);
  warm.bound_ms = bound_ms(warm.bytes, bw);
  std::snprintf(note, sizeof note, "%.2f GB/s", cached.bytes_per_second / 1e9);
  warm.note = note;
  report.rows.insert(report.rows.begin() + 1, warm);
  report.summary["cache_resident_read_gb_s"] = cached.bytes_per_second / 1e9;
}

}  // namespace plenillum
