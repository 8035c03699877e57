// Relighting one coded tile without decoding its coefficient maps. Relighting and the inverse
// DCT are both linear, so for a DCT tile the light weights (with the inverse colour transform
// folded in) are applied to the dequantised DCT coefficients block by block, and one inverse
// DCT per block and RGB channel gives the relit pixels: the work follows the non-zero levels.
// Other codecs decode their planes and take the weighted sum.
#pragma once

#include <string>

#include "codec/tile_codec.h"
#include "relight/relight.h"

namespace plenillum {

// out: the tile's relit RGB, [y][x][3] of width × height, overwritten.
void relight_coded_tile(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& config, const ChannelWeights& weights, float* out,
                        const std::string& where);

// The same for a DCT tile whose zstd stage was already undone (dct_unpack), e.g. from a cache.
void relight_dct_stream(const std::vector<uint8_t>& stream, int width, int height, int stored,
                        const CodecConfig& config, const ChannelWeights& weights, float* out,
                        const std::string& where);

}  // namespace plenillum
