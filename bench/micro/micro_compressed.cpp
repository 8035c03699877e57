// Relighting from compressed memory against relighting decoded maps, on a real .pif named by
// PLENILLUM_BENCH_PIF (skipped without it), and the DCT path's stages one by one: zstd alone,
// zstd + run/level parse, and the whole tile relight (parse + accumulate + inverse DCT).
//   PLENILLUM_BENCH_PIF=out/x.pif build/bin/plenillum_micro --benchmark_filter=Compressed
#include <benchmark/benchmark.h>
#include <time.h>

#include <chrono>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "container/pif_format.h"
#include "relight/compressed_relightable.h"
#include "relight/relight.h"
#include "relight/tile_relight.h"

namespace plenillum {
namespace {

const char* bench_pif() { return std::getenv("PLENILLUM_BENCH_PIF"); }

// CPU seconds of every thread of the process: on a machine shared with other work, wall time
// also counts the waits for a core; this counts only the work.
double process_cpu_s() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Times f() per iteration: real time as Google Benchmark does, plus counters "cpu_ms" (all
// threads, mean) and "best_ms" (the fastest wall time of any iteration).
template <typename F>
void timed(benchmark::State& state, F&& f) {
  double cpu = 0, best = 1e30;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu += process_cpu_s() - c0;
  }
  state.counters["cpu_ms"] = 1e3 * cpu / double(state.iterations());
  state.counters["best_ms"] = 1e3 * best;
}

std::vector<Light> two_lights() {
  Light a, b;
  a.direction = normalize(Vec3{0.3, 0.8, -0.2});
  b.direction = normalize(Vec3{-0.6, 0.2, 0.7});
  b.color = {1.0f, 0.6f, 0.2f};
  return {a, b};
}

void BM_CompressedRelightCold(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  CompressedRelightable cr(bench_pif());
  auto lights = two_lights();
  timed(state, [&] {
    cr.clear_cache();  // a few µs: the cache's map is emptied, nothing else
    benchmark::DoNotOptimize(cr.relight(lights));
  });
}
BENCHMARK(BM_CompressedRelightCold)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CompressedRelightWarm(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  CompressedRelightable cr(bench_pif());
  auto lights = two_lights();
  cr.relight(lights);
  timed(state, [&] { benchmark::DoNotOptimize(cr.relight(lights)); });
}
BENCHMARK(BM_CompressedRelightWarm)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CompressedDecodedMapsRelight(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  CoefficientMaps maps = read_pif(bench_pif()).maps;
  auto lights = two_lights();
  timed(state, [&] { benchmark::DoNotOptimize(relight(maps, lights)); });
}
BENCHMARK(BM_CompressedDecodedMapsRelight)->Unit(benchmark::kMillisecond)->UseRealTime();

// The stages of the DCT path, single-threaded over every tile.
struct Tiles {
  PifHeader header;
  CodecConfig codec;
  std::vector<std::vector<uint8_t>> payloads;
  std::vector<int> stored;
};
Tiles load_tiles() {
  PifReader reader(bench_pif());
  Tiles t{reader.header(), reader.codec(), {}, {}};
  for (int i = 0; i < reader.tile_count(); ++i) {
    t.payloads.push_back(reader.read_payload(i));
    t.stored.push_back(parse_tile_header(t.payloads.back().data(), t.payloads.back().size(),
                                         t.codec, "bench").stored);
  }
  return t;
}

std::vector<uint8_t> unpack(const Tiles& t, int i) {
  const PifTileRect r = t.header.tile_rect(i);
  const auto& p = t.payloads[i];
  const pif::TilePayload tile = pif::split_tile_payload(p.data(), p.size(), r, t.codec, "bench");
  return dct_unpack(tile.body, tile.body_size, t.codec.channels * t.stored[i], r.width, r.height,
                    "bench");
}

struct CountingVisitor : DctBlockVisitor {
  long n = 0;
  void block(int, int, int, const std::array<float, 64>&) override { ++n; }
  void sparse_block(int, int, int, const uint8_t*, const float*, int k) override { n += k; }
};

void BM_CompressedStageZstd(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  Tiles t = load_tiles();
  if (t.codec.kind != CodecKind::dct) return state.SkipWithError("not a dct file");
  timed(state, [&] {
    for (size_t i = 0; i < t.payloads.size(); ++i)
      if (t.stored[i] > 0) benchmark::DoNotOptimize(unpack(t, int(i)));
  });
}
BENCHMARK(BM_CompressedStageZstd)->Unit(benchmark::kMillisecond);

void BM_CompressedStageZstdParse(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  Tiles t = load_tiles();
  if (t.codec.kind != CodecKind::dct) return state.SkipWithError("not a dct file");
  timed(state, [&] {
    CountingVisitor v;
    for (size_t i = 0; i < t.payloads.size(); ++i) {
      if (t.stored[i] == 0) continue;
      const PifTileRect r = t.header.tile_rect(int(i));
      dct_visit_stream(unpack(t, int(i)), t.codec.channels * t.stored[i], r.width, r.height,
                       dct_settings_for(t.codec, t.stored[i]), v, "bench");
    }
    benchmark::DoNotOptimize(v.n);
  });
}
BENCHMARK(BM_CompressedStageZstdParse)->Unit(benchmark::kMillisecond);

void BM_CompressedStageWholeTiles(benchmark::State& state) {
  if (!bench_pif()) return state.SkipWithError("set PLENILLUM_BENCH_PIF");
  Tiles t = load_tiles();
  const ChannelWeights w = fold_directional_lights(two_lights(), t.header.lmax);
  std::vector<float> out(size_t(t.header.tile_size) * t.header.tile_size * 3);
  timed(state, [&] {
    for (size_t i = 0; i < t.payloads.size(); ++i) {
      if (t.stored[i] == 0) continue;
      const PifTileRect r = t.header.tile_rect(int(i));
      const pif::TilePayload tile = pif::split_tile_payload(
          t.payloads[i].data(), t.payloads[i].size(), r, t.codec, "bench");
      relight_coded_tile(tile.body, tile.body_size, r.width, r.height, t.stored[i], t.codec, w,
                         out.data(), "bench", tile.mask);
    }
  });
}
BENCHMARK(BM_CompressedStageWholeTiles)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace plenillum
