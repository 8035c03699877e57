// Relighting's inner loops. Plain loops the compiler vectorises (checked with -fopt-info-vec);
// the float16 loop converts with F16C intrinsics because g++ 12 does not vectorise _Float16
// conversion. The AVX2 builds are picked once, by CPU feature test, not by compile flags, so the
// library still runs on any x86-64.
#include "relight/relight_kernel.h"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#define PLENILLUM_X86 1
#endif

namespace plenillum::kernel {

namespace {

// Four maps per pass keeps the accumulator's loads and stores at a quarter of the map reads.
#define PLENILLUM_WEIGHTED_SUM_F32_BODY                                                      \
  int j = 0;                                                                                 \
  if (count == 0) std::memset(acc, 0, sizeof(float) * n);                                    \
  for (; j < count; j += 4) {                                                                \
    const int left = count - j;                                                              \
    const float w0 = w[j], w1 = left > 1 ? w[j + 1] : 0.f, w2 = left > 2 ? w[j + 2] : 0.f;   \
    const float w3 = left > 3 ? w[j + 3] : 0.f;                                              \
    const float* __restrict m0 = maps[j];                                                    \
    const float* __restrict m1 = left > 1 ? maps[j + 1] : m0;                                \
    const float* __restrict m2 = left > 2 ? maps[j + 2] : m0;                                \
    const float* __restrict m3 = left > 3 ? maps[j + 3] : m0;                                \
    float* __restrict a = acc;                                                               \
    if (j == 0)                                                                              \
      for (long i = 0; i < n; ++i) a[i] = w0 * m0[i] + w1 * m1[i] + w2 * m2[i] + w3 * m3[i]; \
    else                                                                                     \
      for (long i = 0; i < n; ++i) a[i] += w0 * m0[i] + w1 * m1[i] + w2 * m2[i] + w3 * m3[i]; \
  }

void weighted_sum_f32_generic(float* acc, const float* const* maps, const float* w, int count,
                              long n) {
  PLENILLUM_WEIGHTED_SUM_F32_BODY
}

void interleave_generic(const float* __restrict r, const float* __restrict g,
                        const float* __restrict b, float* __restrict dst, long n) {
  for (long i = 0; i < n; ++i) {
    dst[3 * i] = r[i];
    dst[3 * i + 1] = g[i];
    dst[3 * i + 2] = b[i];
  }
}

float half_to_float(uint16_t h) {
#ifdef __FLT16_MAX__
  _Float16 v;
  std::memcpy(&v, &h, 2);
  return float(v);
#else  // compilers without _Float16 on x86 (clang 14, the fuzz build): by the bits
  const uint32_t sign = uint32_t(h & 0x8000) << 16, exponent = (h >> 10) & 0x1f,
                 mantissa = h & 0x3ff;
  uint32_t bits;
  if (exponent == 0x1f) {
    bits = sign | 0x7f800000u | (mantissa << 13);  // inf, NaN
  } else if (exponent != 0) {
    bits = sign | ((exponent + 112) << 23) | (mantissa << 13);
  } else {  // zero and subnormals: mantissa · 2⁻²⁴, exact in float
    const float v = float(mantissa) * (1.0f / 16777216.0f);
    std::memcpy(&bits, &v, 4);
    bits |= sign;
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
#endif
}

void weighted_sum_f16_generic(float* acc, const uint16_t* const* maps, const float* w, int count,
                              long n) {
  for (long i = 0; i < n; ++i) acc[i] = 0.f;
  for (int j = 0; j < count; ++j)
    for (long i = 0; i < n; ++i) acc[i] += w[j] * half_to_float(maps[j][i]);
}

#ifdef PLENILLUM_X86
__attribute__((target("avx2,fma"))) void weighted_sum_f32_avx2(float* acc,
                                                                const float* const* maps,
                                                                const float* w, int count, long n) {
  PLENILLUM_WEIGHTED_SUM_F32_BODY
}

__attribute__((target("avx2,fma"))) void interleave_avx2(const float* __restrict r,
                                                         const float* __restrict g,
                                                         const float* __restrict b,
                                                         float* __restrict dst, long n) {
  for (long i = 0; i < n; ++i) {
    dst[3 * i] = r[i];
    dst[3 * i + 1] = g[i];
    dst[3 * i + 2] = b[i];
  }
}

__attribute__((target("avx2,fma,f16c"))) inline __m256 load_half8(const uint16_t* p) {
  return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

__attribute__((target("avx2,fma,f16c"))) void weighted_sum_f16_avx2(float* acc,
                                                                     const uint16_t* const* maps,
                                                                     const float* w, int count,
                                                                     long n) {
  const long n8 = n & ~7L;
  for (int j = 0; j < count || j == 0; j += 4) {
    const int left = count - j;
    const __m256 w0 = _mm256_set1_ps(left > 0 ? w[j] : 0.f);
    const __m256 w1 = _mm256_set1_ps(left > 1 ? w[j + 1] : 0.f);
    const __m256 w2 = _mm256_set1_ps(left > 2 ? w[j + 2] : 0.f);
    const __m256 w3 = _mm256_set1_ps(left > 3 ? w[j + 3] : 0.f);
    if (left <= 0) {  // no maps: zeros
      for (long i = 0; i < n; ++i) acc[i] = 0.f;
      return;
    }
    const uint16_t* m0 = maps[j];
    const uint16_t* m1 = left > 1 ? maps[j + 1] : m0;
    const uint16_t* m2 = left > 2 ? maps[j + 2] : m0;
    const uint16_t* m3 = left > 3 ? maps[j + 3] : m0;
    for (long i = 0; i < n8; i += 8) {
      __m256 s = j == 0 ? _mm256_setzero_ps() : _mm256_loadu_ps(acc + i);
      s = _mm256_fmadd_ps(w0, load_half8(m0 + i), s);
      s = _mm256_fmadd_ps(w1, load_half8(m1 + i), s);
      s = _mm256_fmadd_ps(w2, load_half8(m2 + i), s);
      s = _mm256_fmadd_ps(w3, load_half8(m3 + i), s);
      _mm256_storeu_ps(acc + i, s);
    }
    const float f0 = w[j], f1 = left > 1 ? w[j + 1] : 0.f, f2 = left > 2 ? w[j + 2] : 0.f;
    const float f3 = left > 3 ? w[j + 3] : 0.f;
    for (long i = n8; i < n; ++i) {
      float s = j == 0 ? 0.f : acc[i];
      acc[i] = s + f0 * half_to_float(m0[i]) + f1 * half_to_float(m1[i]) +
               f2 * half_to_float(m2[i]) + f3 * half_to_float(m3[i]);
    }
  }
}

bool cpu_has_avx2() {
#ifdef __clang__  // clang 14 knows no "f16c" here; every AVX2 CPU has it
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                          __builtin_cpu_supports("f16c");
#endif
  return has;
}
#else
bool cpu_has_avx2() { return false; }
#endif

}  // namespace

bool kernel_uses_avx2() { return cpu_has_avx2(); }

void weighted_sum_f32(float* acc, const float* const* maps, const float* w, int count, long n) {
#ifdef PLENILLUM_X86
  if (cpu_has_avx2()) return weighted_sum_f32_avx2(acc, maps, w, count, n);
#endif
  weighted_sum_f32_generic(acc, maps, w, count, n);
}

void weighted_sum_f16(float* acc, const uint16_t* const* maps, const float* w, int count, long n) {
#ifdef PLENILLUM_X86
  if (cpu_has_avx2()) return weighted_sum_f16_avx2(acc, maps, w, count, n);
#endif
  weighted_sum_f16_generic(acc, maps, w, count, n);
}

void interleave_rgb(const float* r, const float* g, const float* b, float* dst, long n) {
#ifdef PLENILLUM_X86
  if (cpu_has_avx2()) return interleave_avx2(r, g, b, dst, n);
#endif
  interleave_generic(r, g, b, dst, n);
}

namespace {

void weighted_sum(float* acc, const float* const* maps, const float* w, int count, long n) {
  weighted_sum_f32(acc, maps, w, count, n);
}
void weighted_sum(float* acc, const uint16_t* const* maps, const float* w, int count, long n) {
  weighted_sum_f16(acc, maps, w, count, n);
}

constexpr long kChunk = 1024;

// One chunk of weighted_sum_rgb: its three accumulators, then interleaved into rgb.
template <class T>
inline void sum_chunk(const RgbTerms<T>& terms, long first, long p0, long n, float* rgb,
                      float (&acc)[3][kChunk], std::vector<const T*> (&ptrs)[3]) {
  for (int c = 0; c < 3; ++c) {
    for (size_t j = 0; j < ptrs[c].size(); ++j) ptrs[c][j] = terms.maps[c][j] + first + p0;
    weighted_sum(acc[c], ptrs[c].data(), terms.w[c].data(), int(ptrs[c].size()), n);
  }
  interleave_rgb(acc[0], acc[1], acc[2], rgb + p0 * 3, n);
}

template <class T>
void weighted_sum_rgb_chunks(const RgbTerms<T>& terms, long first, long pixels, float* rgb,
                             bool parallel) {
  // Three accumulators of a chunk (12 KiB) stay in L1 while the maps stream by. Chunks are
  // handed out dynamically: on a busy machine a thread that loses its core does not hold the
  // image back, the other takes its share.
  const long chunks = (pixels + kChunk - 1) / kChunk;
  auto pointers = [&](std::vector<const T*> (&ptrs)[3]) {
    for (int c = 0; c < 3; ++c) ptrs[c].resize(terms.maps[c].size());
  };
  if (!parallel || chunks <= 1) {
    // No region at all: even one of a single thread (`parallel if (false)`) costs microseconds
    // a call, which callers summing a block at a time inside their own parallel loop pay per
    // block.
    alignas(64) float acc[3][kChunk];
    std::vector<const T*> ptrs[3];
    pointers(ptrs);
    for (long chunk = 0; chunk < chunks; ++chunk)
      sum_chunk(terms, first, chunk * kChunk, std::min(kChunk, pixels - chunk * kChunk), rgb, acc, ptrs);
    return;
  }
#pragma omp parallel
  {
    alignas(64) float acc[3][kChunk];
    std::vector<const T*> ptrs[3];
    pointers(ptrs);
#pragma omp for schedule(dynamic, 8)
    for (long chunk = 0; chunk < chunks; ++chunk)
      sum_chunk(terms, first, chunk * kChunk, std::min(kChunk, pixels - chunk * kChunk), rgb, acc, ptrs);
  }
}

}  // namespace

void weighted_sum_rgb(const RgbTerms<float>& terms, long first, long n, float* rgb,
                      bool parallel) {
  weighted_sum_rgb_chunks(terms, first, n, rgb, parallel);
}

void weighted_sum_rgb(const RgbTerms<uint16_t>& terms, long first, long n, float* rgb,
                      bool parallel) {
  weighted_sum_rgb_chunks(terms, first, n, rgb, parallel);
}

}  // namespace plenillum::kernel
