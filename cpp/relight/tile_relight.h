// Relighting one coded tile without decoding its coefficient maps. Relighting and the inverse
// DCT are both linear, so for a DCT tile the light weights (with the inverse colour transform
// and each plane's quantiser step folded in) are applied to the quantised levels as the
// run/level stream is parsed — one multiply-add per level and RGB channel into the block's 8×8
// accumulator — and one inverse DCT per block and RGB channel gives the relit pixels: the work
// follows the non-zero levels. Raw tiles are relit with the relight kernel straight from their
// planes; VQ tiles decode their planes first. A tile's constant-pixel mask is honoured: the
// masked pixels get their k = 0 term only, exactly as decoding the tile would give them.
#pragma once

#include <string>
#include <vector>

#include "codec/tile_codec.h"
#include "container/constant_pixels.h"
#include "relight/relight.h"

namespace plenillum {

// data/size: the tile's codec body (after the tile header and mask; raw and vq bodies as
// stored, i.e. packed when `mask` has pixels). out: the tile's relit RGB, [y][x][3] of
// width × height, overwritten. needed: null, or [y][x] of the tile with 1 where a pixel is
// wanted; then only those pixels are sure to be written (a view's footprints): DCT blocks and
// raw row spans with no needed pixel are not relit.
void relight_coded_tile(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& config, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask = {},
                        const uint8_t* needed = nullptr);

// The same for a DCT tile whose zstd stage was already undone (dct_unpack), e.g. from a cache.
void relight_dct_stream(const std::vector<uint8_t>& stream, int width, int height, int stored,
                        const CodecConfig& config, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask = {},
                        const uint8_t* needed = nullptr);

// The same for a raw tile with constant pixels whose body was already unpacked
// (pif::unpack_body_into: its planes whole, the masked values zero), e.g. from a cache.
void relight_raw_body(const std::vector<uint8_t>& body, int width, int height, int stored,
                      const CodecConfig& config, const ChannelWeights& weights, float* out,
                      const std::string& where, const uint8_t* needed = nullptr);

}  // namespace plenillum
