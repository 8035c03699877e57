// Separable 8×8 DCT-II as two 8×8 matrix products with a precomputed basis (see dct8x8.h).
#include "codec/dct8x8.h"

#include <cmath>
#include <numbers>

namespace plenillum {

namespace {

struct DctBasis {
  float c[8][8];  // c[u][x] = α(u) cos((2x+1)uπ/16)
  DctBasis() {
    for (int u = 0; u < 8; ++u)
      for (int x = 0; x < 8; ++x)
        c[u][x] = float((u == 0 ? std::sqrt(1.0 / 8) : std::sqrt(2.0 / 8)) *
                        std::cos((2 * x + 1) * u * std::numbers::pi / 16));
  }
};

const DctBasis& basis() {
  static const DctBasis b;
  return b;
}

}  // namespace

void dct8x8_forward(const Block8& in, Block8& out) {
  const auto& c = basis().c;
  float tmp[64];
  for (int y = 0; y < 8; ++y)  // rows: tmp[y][u] = Σ_x c[u][x] in[y][x]
    for (int u = 0; u < 8; ++u) {
      float s = 0;
      for (int x = 0; x < 8; ++x) s += c[u][x] * in[y * 8 + x];
      tmp[y * 8 + u] = s;
    }
  for (int v = 0; v < 8; ++v)  // columns: out[v][u] = Σ_y c[v][y] tmp[y][u]
    for (int u = 0; u < 8; ++u) {
      float s = 0;
      for (int y = 0; y < 8; ++y) s += c[v][y] * tmp[y * 8 + u];
      out[v * 8 + u] = s;
    }
}

void dct8x8_inverse(const Block8& in, Block8& out) {
  const auto& c = basis().c;
  float tmp[64];
  for (int v = 0; v < 8; ++v)  // rows: tmp[v][x] = Σ_u c[u][x] in[v][u]
    for (int x = 0; x < 8; ++x) {
      float s = 0;
      for (int u = 0; u < 8; ++u) s += c[u][x] * in[v * 8 + u];
      tmp[v * 8 + x] = s;
    }
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      float s = 0;
      for (int v = 0; v < 8; ++v) s += c[v][y] * tmp[v * 8 + x];
      out[y * 8 + x] = s;
    }
}

const std::array<int, 64> kZigzag = {
    0,  1,  8,  16, 9,  2,  3,  10, 17, 24, 32, 25, 18, 11, 4,  5,  12, 19, 26, 33, 40, 48,
    41, 34, 27, 20, 13, 6,  7,  14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23,
    30, 37, 44, 51, 58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63};

}  // namespace plenillum
