// The "static_layer" section (docs/format.md, "Static layer"): what the scene shows without the
// grid light (its own lights, sky, emitters), width · height RGB float32 values, [y][x][rgb],
// little-endian, in one zstd frame. Relighting adds it back (relight/static_layer.h).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace plenillum {

std::vector<uint8_t> encode_static_layer(std::span<const float> rgb);
// Throws Error naming `where` when the bytes do not hold `pixels` finite RGB values.
std::vector<float> decode_static_layer(std::span<const uint8_t> bytes, size_t pixels,
                                       const std::string& where);

}  // namespace plenillum
