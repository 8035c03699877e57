// Internals of the .pif byte layout shared by its writer and reader (docs/format.md §2):
// the magic, little-endian integer packing, CRC-32 (zlib), and the tile payloads — an 8-byte
// tile header (codec id, stored coefficient count) followed by the codec's data.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "container/constant_pixels.h"
#include "container/pif.h"

namespace plenillum::pif {

inline constexpr char kMagic[8] = {'\x89', 'P', 'I', 'F', '\r', '\n', '\x1a', '\n'};
inline constexpr uint64_t kFixedHeaderBytes = 16;  // magic, version, header length
inline constexpr uint64_t kIndexEntryBytes = 24;   // offset, size, crc32, flags
inline constexpr uint64_t kTileHeaderBytes = 8;    // codec id, stored coefficient count

// Sanity limits on header values, checked before anything is allocated.
inline constexpr int kMaxSide = 1 << 20;
inline constexpr int kMaxLmax = 255;
inline constexpr int kMaxChannels = 16;
inline constexpr int kMaxTileSize = 1 << 16;

inline void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
inline void put_u64(std::vector<uint8_t>& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
inline uint32_t get_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
inline uint64_t get_u64(const uint8_t* p) {
  return uint64_t(get_u32(p)) | uint64_t(get_u32(p + 4)) << 32;
}

uint32_t crc32_of(const uint8_t* data, size_t size);
inline uint32_t crc32_of(const std::vector<uint8_t>& bytes) {
  return crc32_of(bytes.data(), bytes.size());
}

// Bytes of a raw tile payload storing `coefficients` coefficients of every channel.
uint64_t raw_tile_bytes(const PifTileRect& rect, int channels, int coefficients);
// The largest payload a tile may have under `codec`: checked against the index before anything
// is read, so a corrupt index can never make the reader allocate more than this.
uint64_t max_tile_bytes(const PifTileRect& rect, int channels, int coefficients, CodecKind codec);

// A tile's planes [c][k < count][y][x], copied out of `maps`.
std::vector<float> tile_planes(const CoefficientMaps& maps, const PifTileRect& rect, int count);

// The fewest coefficients (a whole number of bands) whose dropped bands carry at most
// `fraction` of the planes' energy; fraction 0 keeps every band.
int adaptive_count(const std::vector<float>& planes, int channels, int lmax, size_t pixels,
                   double fraction);

// Tile header (+ the constant-pixel mask when `mask` has pixels and stored ≥ 2) + the codec's
// data for `stored` coefficients per channel of `planes`, whose masked pixels' k ≥ 1 values
// must already be zero (zero_constant_pixels).
std::vector<uint8_t> encode_tile(const std::vector<float>& planes, const PifTileRect& rect,
                                 int stored, const CodecConfig& codec, const TileMask& mask = {});

// A payload split into its parts: the tile header, the constant-pixel mask (empty without one)
// and the codec's body (for raw and vq as stored: see unpack_body).
struct TilePayload {
  TileHeader header;
  TileMask mask;
  const uint8_t* body = nullptr;
  size_t body_size = 0;
};
TilePayload split_tile_payload(const uint8_t* data, size_t size, const PifTileRect& rect,
                               const CodecConfig& codec, const std::string& where);

// Decodes a split payload into planes [c][k < stored][y][x] (stored colour space), the masked
// pixels' k ≥ 1 values zero.
std::vector<float> decode_tile_body(const TilePayload& tile, const PifTileRect& rect,
                                    const CodecConfig& codec, const std::string& where);

// Decodes a (checksum-verified) payload into its rectangle of `maps`, undoing the colour
// transform; coefficients the tile does not store are zero. `where` names tile and file.
void decode_tile_payload(const uint8_t* data, size_t size, const PifTileRect& rect,
                         const CodecConfig& codec, CoefficientMaps& maps, const std::string& where);

// The VQ codebook section: every plane's codebook as float32, plane by plane.
std::vector<uint8_t> encode_codebooks(const std::vector<VqCodebook>& books);
std::vector<VqCodebook> decode_codebooks(const std::vector<uint8_t>& bytes, int planes,
                                         const std::string& where);
inline uint64_t codebook_section_bytes(int planes) { return uint64_t(planes) * 256 * 16 * 4; }

}  // namespace plenillum::pif
