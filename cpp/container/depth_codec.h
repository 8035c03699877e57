// The "depth_log16" section (docs/format.md, "Depth section"): the capture's depth quantised in
// log space to 16 bits between its nearest and farthest surface (relative error at most
// ln(far/near)/131068: 5e-5 for a 1:1000 range), rows delta-coded and compressed with zstd —
// about 1 byte per pixel where the raw float32 "depth" section of versions 1–2 took 4.
// Rays that hit nothing (≥ 1e9) round-trip as 1e10.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace plenillum {

std::vector<uint8_t> encode_depth_log16(std::span<const float> depth, int width);
// Throws Error naming `where` when the bytes do not hold `pixels` depths.
std::vector<float> decode_depth_log16(std::span<const uint8_t> bytes, size_t pixels, int width,
                                      const std::string& where);

}  // namespace plenillum
