// The inner loops of relighting, shared by the float32 and float16 paths: a chunk's accumulator
// gets Σ_j w_j·map_j four maps at a time (one pass over the accumulator per four maps streamed),
// and three per-channel accumulators are interleaved into RGB pixels. Each loop exists as a
// generic build and an AVX2/FMA/F16C build chosen once at run time.
#pragma once

#include <cstdint>

namespace plenillum::kernel {

// acc[i] = Σ_{j<count} w[j]·maps[j][i] for i < n (acc overwritten; count 0 gives zeros).
void weighted_sum_f32(float* acc, const float* const* maps, const float* w, int count, long n);
// The same over IEEE binary16 maps (bit patterns).
void weighted_sum_f16(float* acc, const uint16_t* const* maps, const float* w, int count, long n);
// dst[3i + c] = src_c[i].
void interleave_rgb(const float* r, const float* g, const float* b, float* dst, long n);

// True when the AVX2/FMA/F16C builds are in use (for reports).
bool kernel_uses_avx2();

}  // namespace plenillum::kernel
