// Pixels whose radiance does not change with the light (sky, background, emitters): only their
// Y00 coefficient carries energy, so a .pif stores them as their constant (docs/format.md §2.4).
// The writer flags a pixel when the energy of its coefficients k ≥ 1 is at most a set fraction
// of its k = 0 energy (all channels together), zeroes those coefficients before coding, and
// stores a per-tile mask; every decoder forces the masked pixels' k ≥ 1 coefficients to zero,
// so relighting them is exact whatever the codec did to their neighbours. Raw tiles omit the
// masked pixels' k ≥ 1 floats and VQ tiles the k ≥ 1 indices of 4×4 blocks wholly masked.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/coefficient_maps.h"
#include "codec/tile_codec.h"
#include "container/pif.h"

namespace plenillum {

// Per pixel of `maps` ([y][x]), 1 when Σ_c Σ_{k≥1} c_k² ≤ fraction · Σ_c c_0²; all zero when
// fraction ≤ 0 or the maps store only k = 0.
std::vector<uint8_t> constant_pixel_flags(const CoefficientMaps& maps, double fraction);

namespace pif {

// A tile's constant pixels: constant[i] is 1 or 0 for pixel i of the tile ([y][x]).
struct TileMask {
  int count = 0;
  std::vector<uint8_t> constant;
  bool empty() const { return count == 0; }
};

TileMask tile_mask(const std::vector<uint8_t>& flags, int image_width, const PifTileRect& rect);

// Sets the masked pixels' k ≥ 1 values of planes [c][k < stored][pixel] to zero.
void zero_constant_pixels(float* planes, int channels, int stored, const TileMask& mask);

// The mask section that follows a flagged tile header: u32 count, u32 encoding (0: bits,
// 1: zstd of the bits), u32 length, then the bits (LSB first, raster order).
std::vector<uint8_t> encode_mask_section(const TileMask& mask);
// Parses the section at data (size bytes left in the payload); returns the bytes it took.
size_t decode_mask_section(const uint8_t* data, size_t size, int pixels, TileMask& mask,
                           const std::string& where);
// The most bytes a mask section of a tile of `pixels` can take.
uint64_t max_mask_section_bytes(int pixels);

// Raw and VQ bodies leave out what the mask makes redundant (see above); these convert between
// the full body encode_tile_planes writes and the stored one. DCT bodies are stored in full.
std::vector<uint8_t> pack_body(const std::vector<uint8_t>& full, const PifTileRect& rect,
                               int stored, const CodecConfig& codec, const TileMask& mask);
std::vector<uint8_t> unpack_body(const uint8_t* data, size_t size, const PifTileRect& rect,
                                 int stored, const CodecConfig& codec, const TileMask& mask,
                                 const std::string& where);
// The same into `full` (its memory reused: a relight unpacks tile after tile). Masked raw
// values come out zero.
void unpack_body_into(const uint8_t* data, size_t size, const PifTileRect& rect, int stored,
                      const CodecConfig& codec, const TileMask& mask, std::vector<uint8_t>& full,
                      const std::string& where);

}  // namespace pif
}  // namespace plenillum
