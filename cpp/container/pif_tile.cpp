// Tile payloads of the .pif container (see pif_format.h): the raw codec, CRC-32 via zlib, and
// the tile rectangles of the header's grid.
#include <zlib.h>

#include <algorithm>
#include <bit>

#include "container/pif_format.h"
#include "util/error.h"

namespace plenillum {

PifTileRect PifHeader::tile_rect(int tile) const {
  int tx = tile % tiles_x(), ty = tile / tiles_x();
  PifTileRect r;
  r.x0 = tx * tile_size;
  r.y0 = ty * tile_size;
  r.width = std::min(tile_size, width - r.x0);
  r.height = std::min(tile_size, height - r.y0);
  return r;
}

namespace pif {

static_assert(std::endian::native == std::endian::little,
              "the raw codec copies float32 as they are; add byte swapping for big-endian hosts");

uint32_t crc32_of(const uint8_t* data, size_t size) {
  return uint32_t(::crc32_z(::crc32_z(0L, Z_NULL, 0), data, size));
}

uint64_t raw_tile_bytes(const PifTileRect& rect, int channels, int coefficients) {
  return kTileHeaderBytes + uint64_t(4) * channels * coefficients * rect.width * rect.height;
}

std::vector<uint8_t> encode_raw_tile(const CoefficientMaps& maps, const PifTileRect& rect) {
  std::vector<uint8_t> out;
  out.reserve(raw_tile_bytes(rect, maps.channels, maps.count()));
  put_u32(out, uint32_t(TileCodecId::raw));
  put_u32(out, uint32_t(maps.count()));
  size_t row_bytes = size_t(rect.width) * sizeof(float);
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < maps.count(); ++k) {
      const float* map = maps.map(c, k);
      for (int y = rect.y0; y < rect.y0 + rect.height; ++y) {
        const uint8_t* row =
            reinterpret_cast<const uint8_t*>(map + size_t(y) * maps.width + rect.x0);
        out.insert(out.end(), row, row + row_bytes);
      }
    }
  return out;
}

void decode_tile_payload(const uint8_t* data, size_t size, const PifTileRect& rect,
                         CoefficientMaps& maps, const std::string& where) {
  if (size < kTileHeaderBytes) throw Error(where + ": payload shorter than its tile header");
  uint32_t codec = get_u32(data), stored = get_u32(data + 4);
  if (codec != uint32_t(TileCodecId::raw))
    throw Error(where + ": unknown tile codec id " + std::to_string(codec) +
                " (this build knows 0 = raw)");
  if (stored != uint32_t(maps.count()))
    throw Error(where + ": holds " + std::to_string(stored) + " coefficients, the header says " +
                std::to_string(maps.count()));
  if (size != raw_tile_bytes(rect, maps.channels, maps.count()))
    throw Error(where + ": raw payload is " + std::to_string(size) + " bytes, expected " +
                std::to_string(raw_tile_bytes(rect, maps.channels, maps.count())));
  const uint8_t* p = data + kTileHeaderBytes;
  size_t row_bytes = size_t(rect.width) * sizeof(float);
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < maps.count(); ++k) {
      float* map = maps.map(c, k);
      for (int y = rect.y0; y < rect.y0 + rect.height; ++y, p += row_bytes)
        std::memcpy(map + size_t(y) * maps.width + rect.x0, p, row_bytes);
    }
}

}  // namespace pif
}  // namespace plenillum
