// The inner loops of relighting, shared by the float32 and float16 paths: a chunk's accumulator
// gets Σ_j w_j·map_j four maps at a time (one pass over the accumulator per four maps streamed),
// and three per-channel accumulators are interleaved into RGB pixels. Each loop exists as a
// generic build and an AVX2/FMA/F16C build chosen once at run time. Above them, the one
// weighted sum of coefficient maps every relight runs (whole maps, half maps, a tile's planes,
// a view's rows): terms per RGB channel, summed a cache-sized chunk at a time.
#pragma once

#include <cstdint>
#include <vector>

namespace plenillum::kernel {

// What one relight reads: for each RGB channel, the maps (float32, or binary16 bit patterns) it
// sums and their weights. Terms of weight zero are never added, so they are never streamed.
template <class T>
struct RgbTerms {
  std::vector<const T*> maps[3];
  std::vector<float> w[3];

  void add(int channel, const T* map, float weight) {
    if (weight == 0.f) return;
    maps[channel].push_back(map);
    w[channel].push_back(weight);
  }
};

// rgb[3i + c] = Σ_j w_c[j]·maps_c[j][first + i] for i < n (rgb points at pixel `first`'s RGB,
// overwritten). In chunks whose three accumulators stay in L1 while the maps stream by, each
// map read once; with `parallel`, the chunks are shared among OpenMP threads (pass false from
// inside a parallel loop).
void weighted_sum_rgb(const RgbTerms<float>& terms, long first, long n, float* rgb,
                      bool parallel = true);
void weighted_sum_rgb(const RgbTerms<uint16_t>& terms, long first, long n, float* rgb,
                      bool parallel = true);

// acc[i] = Σ_{j<count} w[j]·maps[j][i] for i < n (acc overwritten; count 0 gives zeros).
void weighted_sum_f32(float* acc, const float* const* maps, const float* w, int count, long n);
// The same over IEEE binary16 maps (bit patterns).
void weighted_sum_f16(float* acc, const uint16_t* const* maps, const float* w, int count, long n);
// dst[3i + c] = src_c[i].
void interleave_rgb(const float* r, const float* g, const float* b, float* dst, long n);

// True when the AVX2/FMA/F16C builds are in use (for reports).
bool kernel_uses_avx2();

}  // namespace plenillum::kernel
