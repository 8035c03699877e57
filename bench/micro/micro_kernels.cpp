// Google Benchmark micro-benchmarks of relighting's building blocks: the SH basis, the fold of
// lights into weights, the per-pixel dot product (the kernel on cache-resident and on
// memory-resident maps, float32 and float16) and the 8×8 DCT.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "codec/dct8x8.h"
#include "relight/half_maps.h"
#include "relight/relight.h"
#include "relight/relight_kernel.h"
#include "sh/basis.h"

namespace plenillum {
namespace {

CoefficientMaps filled_maps(int w, int h, int lmax) {
  CoefficientMaps maps(w, h, lmax);
  for (size_t i = 0; i < maps.data.size(); ++i) maps.data[i] = float(i % 97) * 0.01f;
  return maps;
}

std::vector<Light> spiral_lights(int n) {
  std::vector<Light> lights(n);
  for (int i = 0; i < n; ++i) {
    double y = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - y * y), phi = i * 2.399963;
    lights[i].direction = {r * std::cos(phi), y, r * std::sin(phi)};
  }
  return lights;
}

void BM_ShBasis(benchmark::State& state) {
  ShBasis basis(int(state.range(0)));
  std::vector<double> out(basis.count());
  double x = 0.48, y = 0.6, z = 0.64;
  for (auto _ : state) {
    basis.eval(x, y, z, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ShBasis)->Arg(2)->Arg(4)->Arg(8)->Arg(16);

void BM_FoldLights(benchmark::State& state) {
  auto lights = spiral_lights(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(fold_directional_lights(lights, 4));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FoldLights)->Arg(1)->Arg(16)->Arg(256);

// The dot product over 25 maps of one 1024-pixel chunk (the accumulator and maps in cache).
void BM_DotProductChunk(benchmark::State& state) {
  const long n = 1024;
  const int count = 25;
  std::vector<float> data(size_t(count) * n, 0.5f), w(count, 0.1f), acc(n);
  std::vector<const float*> maps(count);
  for (int k = 0; k < count; ++k) maps[k] = data.data() + size_t(k) * n;
  for (auto _ : state) {
    kernel::weighted_sum_f32(acc.data(), maps.data(), w.data(), count, n);
    benchmark::DoNotOptimize(acc.data());
  }
  state.SetBytesProcessed(state.iterations() * count * n * 4);
}
BENCHMARK(BM_DotProductChunk);

// The whole relight of a panorama at l_max 4 (maps from memory), float32 and float16.
void BM_ApplyWeights(benchmark::State& state) {
  CoefficientMaps maps = filled_maps(int(state.range(0)), int(state.range(1)), 4);
  ChannelWeights w = fold_directional_lights(spiral_lights(4), 4);
  Image out;
  for (auto _ : state) apply_weights(maps, w, out);
  state.SetBytesProcessed(state.iterations() * int64_t(maps.data.size()) * 4);
}
BENCHMARK(BM_ApplyWeights)->Args({1024, 256})->Args({1024, 512})->Unit(benchmark::kMillisecond);

void BM_ApplyWeightsHalf(benchmark::State& state) {
  HalfCoefficientMaps maps = to_half(filled_maps(int(state.range(0)), int(state.range(1)), 4));
  ChannelWeights w = fold_directional_lights(spiral_lights(4), 4);
  Image out;
  for (auto _ : state) apply_weights(maps, w, out);
  state.SetBytesProcessed(state.iterations() * int64_t(maps.data.size()) * 2);
}
BENCHMARK(BM_ApplyWeightsHalf)->Args({1024, 256})->Args({1024, 512})->Unit(benchmark::kMillisecond);

void BM_Dct8x8(benchmark::State& state) {
  Block8 in, out;
  for (int i = 0; i < 64; ++i) in[i] = float((i * 37) % 64) / 64.f;
  const bool forward = state.range(0) == 0;
  for (auto _ : state) {
    forward ? dct8x8_forward(in, out) : dct8x8_inverse(in, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(forward ? "forward" : "inverse");
}
BENCHMARK(BM_Dct8x8)->Arg(0)->Arg(1);

}  // namespace
}  // namespace plenillum

BENCHMARK_MAIN();
