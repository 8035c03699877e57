// Colour decorrelation of coefficient maps: the reversible-in-float YCoCg transform. Most of a
// scene's light response is shared by R, G and B, so Y carries the energy and Co, Cg are small
// and cheap to code. Relighting is linear, so the inverse can be folded into the light weights
// instead of being applied per pixel (see inverse_matrix).
#pragma once

#include <string>

#include "sphere/mat3.h"

namespace plenillum {

enum class ColorSpace { rgb, ycocg };
std::string to_string(ColorSpace space);
ColorSpace parse_color_space(const std::string& name, const std::string& field);

// rows: output channel; columns: input channel. forward: RGB → stored; inverse: stored → RGB.
const Mat3& forward_matrix(ColorSpace space);
const Mat3& inverse_matrix(ColorSpace space);

// Applies m to each pixel's three channel values across three planes of n floats.
void transform_planes(const Mat3& m, float* c0, float* c1, float* c2, size_t n);

}  // namespace plenillum
