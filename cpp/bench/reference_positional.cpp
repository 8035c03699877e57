// add_emitters one pixel at a time (see reference_positional.h).
#include "bench/reference_positional.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "relight/emitter_factor.h"
#include "sh/basis.h"

namespace plenillum {

void add_emitters_per_pixel(const CoefficientMaps& maps, std::span<const Emitter> emitters,
                            const SurfacePoints& points, Image& out, const uint8_t* mask) {
  if (emitters.empty()) return;
  check_emitter_inputs(maps, points, out);
  const int K = maps.count();
  const int channels = std::min(maps.channels, 3);
  const long pixels = long(maps.pixels());
  constexpr long kChunk = 64;  // a chunk's weights ([c][k][i]) stay in L1/L2
  const long chunks = (pixels + kChunk - 1) / kChunk;
  ShBasis basis(maps.lmax);
#pragma omp parallel
  {
    std::vector<float> w(size_t(3) * K * kChunk), y(K);
#pragma omp for schedule(dynamic, 16)
    for (long chunk = 0; chunk < chunks; ++chunk) {
      const long p0 = chunk * kChunk, n = std::min(kChunk, pixels - p0);
      std::fill(w.begin(), w.end(), 0.f);
      bool any = false;
      for (long i = 0; i < n; ++i) {
        const float* x = points.xyz.data() + (p0 + i) * 3;
        if (std::isnan(x[0]) || (mask && !mask[p0 + i])) continue;
        for (const Emitter& e : emitters) {
          float dx = e.pos[0] - x[0], dy = e.pos[1] - x[1], dz = e.pos[2] - x[2];
          float d2 = dx * dx + dy * dy + dz * dz;
          if (d2 < 1e-20f) continue;
          float d = std::sqrt(d2), inv = 1.f / d;
          dx *= inv, dy *= inv, dz *= inv;
          float rgb[3];
          if (!detail::emitter_factor(e, x, dx, dy, dz, d2, d, rgb)) continue;
          basis.eval(dx, dy, dz, y.data());
          for (int c = 0; c < channels; ++c) {
            float* wc = w.data() + size_t(c) * K * kChunk + i;
            for (int k = 0; k < K; ++k) wc[size_t(k) * kChunk] += rgb[c] * y[k];
          }
          any = true;
        }
      }
      if (!any) continue;
      for (int c = 0; c < channels; ++c) {
        float acc[kChunk] = {};
        for (int k = 0; k < K; ++k) {
          const float* __restrict map = maps.map(c, k) + p0;
          const float* __restrict wk = w.data() + (size_t(c) * K + k) * kChunk;
          for (long i = 0; i < n; ++i) acc[i] += wk[i] * map[i];
        }
        float* dst = out.pixels.data() + p0 * 3 + c;
        for (long i = 0; i < n; ++i) dst[i * 3] += acc[i];
      }
    }
  }
}

}  // namespace plenillum
