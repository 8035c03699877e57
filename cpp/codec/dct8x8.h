// The orthonormal 8×8 DCT-II and its inverse (the seed's inter-pixel transform, §VII-B), and the
// zigzag order that puts low frequencies first.
#pragma once

#include <array>

namespace plenillum {

using Block8 = std::array<float, 64>;  // row-major [v][u]

void dct8x8_forward(const Block8& in, Block8& out);
void dct8x8_inverse(const Block8& in, Block8& out);

// kZigzag[i] = row-major position of the i-th coefficient in JPEG zigzag order.
extern const std::array<int, 64> kZigzag;

}  // namespace plenillum
