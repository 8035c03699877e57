// Tile payloads of the .pif container (see pif_format.h): the tile header, codec dispatch,
// adaptive order, the VQ codebook section, CRC-32 via zlib, and the tile rectangles.
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>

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

bool PifHeader::tile_is_needed(int tile, const uint8_t* needed) const {
  if (!needed) return true;
  const PifTileRect r = tile_rect(tile);
  for (int y = r.y0; y < r.y0 + r.height; ++y)
    if (std::any_of(needed + size_t(y) * width + r.x0, needed + size_t(y) * width + r.x0 + r.width,
                    [](uint8_t v) { return v != 0; }))
      return true;
  return false;
}

TileHeader parse_tile_header(const uint8_t* data, size_t size, const CodecConfig& codec,
                             const std::string& where) {
  if (size < pif::kTileHeaderBytes) throw Error(where + ": payload shorter than its tile header");
  uint32_t word = pif::get_u32(data), stored = pif::get_u32(data + 4);
  uint32_t id = word & 0xff, flags = word >> 8;
  if (flags & ~kTileFlagConstantMask)
    throw Error(where + ": unknown tile flags " + std::to_string(flags) +
                " (this build knows 1: constant-pixel mask)");
  if (id != uint32_t(codec.kind))
    throw Error(where + ": tile codec id " + std::to_string(id) + " does not match the file's " +
                to_string(codec.kind) + " (id " + std::to_string(uint32_t(codec.kind)) + ")");
  if (stored > uint32_t(codec.count))
    throw Error(where + ": stores " + std::to_string(stored) + " coefficients, the header allows " +
                std::to_string(codec.count));
  if ((flags & kTileFlagConstantMask) && stored < 2)
    throw Error(where + ": a constant-pixel mask in a tile that stores " + std::to_string(stored) +
                " coefficients (it needs at least 2)");
  return {codec.kind, int(stored), flags};
}

namespace pif {

static_assert(std::endian::native == std::endian::little,
              "payloads copy float32 as they are; add byte swapping for big-endian hosts");

uint32_t crc32_of(const uint8_t* data, size_t size) {
  return uint32_t(::crc32_z(::crc32_z(0L, Z_NULL, 0), data, size));
}

uint64_t raw_tile_bytes(const PifTileRect& rect, int channels, int coefficients) {
  return kTileHeaderBytes + uint64_t(4) * channels * coefficients * rect.width * rect.height;
}

uint64_t max_tile_bytes(const PifTileRect& rect, int channels, int coefficients, CodecKind codec) {
  // A DCT level costs at most two 10-byte varints, plus a count per block; zstd adds little.
  // A constant-pixel mask only ever shortens raw and vq bodies, but adds its own section.
  const uint64_t mask = max_mask_section_bytes(rect.width * rect.height);
  if (codec == CodecKind::dct) return 8 * raw_tile_bytes(rect, channels, coefficients) + 4096 + mask;
  return raw_tile_bytes(rect, channels, coefficients) + mask;
}

std::vector<float> tile_planes(const CoefficientMaps& maps, const PifTileRect& rect, int count) {
  std::vector<float> planes(size_t(maps.channels) * count * rect.width * rect.height);
  float* dst = planes.data();
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < count; ++k) {
      const float* map = maps.map(c, k);
      for (int y = rect.y0; y < rect.y0 + rect.height; ++y, dst += rect.width)
        std::memcpy(dst, map + size_t(y) * maps.width + rect.x0, rect.width * sizeof(float));
    }
  return planes;
}

int adaptive_count(const std::vector<float>& planes, int channels, int lmax, size_t pixels,
                   double fraction) {
  const int count = sh_count(lmax);
  if (fraction <= 0) return count;
  std::vector<double> band(lmax + 1, 0.0);
  for (int c = 0; c < channels; ++c)
    for (int l = 0; l <= lmax; ++l)
      for (int k = l * l; k < (l + 1) * (l + 1); ++k) {
        const float* p = planes.data() + (size_t(c) * count + k) * pixels;
        for (size_t i = 0; i < pixels; ++i) band[l] += double(p[i]) * p[i];
      }
  double total = 0;
  for (double e : band) total += e;
  if (total == 0) return 0;  // nothing to store: the tile is black under every light
  double dropped = 0;
  int keep = lmax;
  while (keep > 0 && dropped + band[keep] <= fraction * total) dropped += band[keep--];
  return sh_count(keep);
}

std::vector<uint8_t> encode_tile(const std::vector<float>& planes, const PifTileRect& rect,
                                 int stored, const CodecConfig& codec, const TileMask& mask) {
  const size_t pixels = size_t(rect.width) * rect.height;
  std::vector<float> kept;  // the first `stored` planes of each channel, contiguous
  kept.reserve(size_t(codec.channels) * stored * pixels);
  for (int c = 0; c < codec.channels; ++c) {
    const float* src = planes.data() + size_t(c) * codec.count * pixels;
    kept.insert(kept.end(), src, src + size_t(stored) * pixels);
  }
  const bool masked = !mask.empty() && stored >= 2;
  std::vector<uint8_t> out;
  put_u32(out, uint32_t(codec.kind) | (masked ? kTileFlagConstantMask << 8 : 0));
  put_u32(out, uint32_t(stored));
  if (stored == 0) return out;
  auto body = encode_tile_planes(kept.data(), rect.width, rect.height, stored, codec);
  if (masked) {
    auto section = encode_mask_section(mask);
    out.insert(out.end(), section.begin(), section.end());
    body = pack_body(body, rect, stored, codec, mask);
  }
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

TilePayload split_tile_payload(const uint8_t* data, size_t size, const PifTileRect& rect,
                               const CodecConfig& codec, const std::string& where) {
  TilePayload t;
  t.header = parse_tile_header(data, size, codec, where);
  size_t at = kTileHeaderBytes;
  if (t.header.flags & kTileFlagConstantMask)
    at += decode_mask_section(data + at, size - at, rect.width * rect.height, t.mask, where);
  if (t.header.stored == 0 && size != at)
    throw Error(where + ": an empty tile has " + std::to_string(size - at) + " bytes of data");
  t.body = data + at;
  t.body_size = size - at;
  return t;
}

std::vector<float> decode_tile_body(const TilePayload& t, const PifTileRect& rect,
                                    const CodecConfig& codec, const std::string& where) {
  const int stored = t.header.stored;
  std::vector<float> planes(size_t(codec.channels) * stored * rect.width * rect.height, 0.f);
  if (stored == 0) return planes;
  if (t.mask.empty() || codec.kind == CodecKind::dct) {
    decode_tile_planes(t.body, t.body_size, rect.width, rect.height, stored, codec, planes.data(),
                       where);
  } else {
    auto full = unpack_body(t.body, t.body_size, rect, stored, codec, t.mask, where);
    decode_tile_planes(full.data(), full.size(), rect.width, rect.height, stored, codec,
                       planes.data(), where);
  }
  zero_constant_pixels(planes.data(), codec.channels, stored, t.mask);
  return planes;
}

void decode_tile_payload(const uint8_t* data, size_t size, const PifTileRect& rect,
                         const CodecConfig& codec, CoefficientMaps& maps,
                         const std::string& where) {
  const TilePayload tile = split_tile_payload(data, size, rect, codec, where);
  const TileHeader& th = tile.header;
  const size_t pixels = size_t(rect.width) * rect.height;
  const std::vector<float> planes = decode_tile_body(tile, rect, codec, where);
  const Mat3& inv = inverse_matrix(codec.color);
  const bool rgb = codec.color == ColorSpace::rgb || maps.channels != 3;
  for (int k = 0; k < maps.count(); ++k) {
    float* dst[3] = {};
    for (int c = 0; c < maps.channels; ++c) {
      float* map = maps.map(c, k);
      const float* src = k < th.stored ? planes.data() + (size_t(c) * th.stored + k) * pixels : nullptr;
      for (int y = 0; y < rect.height; ++y) {
        float* row = map + size_t(rect.y0 + y) * maps.width + rect.x0;
        if (src) std::memcpy(row, src + size_t(y) * rect.width, rect.width * sizeof(float));
        else std::fill(row, row + rect.width, 0.f);
      }
      if (c < 3) dst[c] = map;
    }
    if (rgb || k >= th.stored) continue;
    for (int y = 0; y < rect.height; ++y) {
      size_t o = size_t(rect.y0 + y) * maps.width + rect.x0;
      transform_planes(inv, dst[0] + o, dst[1] + o, dst[2] + o, rect.width);
    }
  }
}

std::vector<uint8_t> encode_codebooks(const std::vector<VqCodebook>& books) {
  std::vector<uint8_t> out;
  for (const VqCodebook& b : books) {
    const uint8_t* p = reinterpret_cast<const uint8_t*>(b.codewords.data());
    out.insert(out.end(), p, p + b.codewords.size() * sizeof(float));
  }
  return out;
}

std::vector<VqCodebook> decode_codebooks(const std::vector<uint8_t>& bytes, int planes,
                                         const std::string& where) {
  if (bytes.size() != codebook_section_bytes(planes))
    throw Error(where + ": the VQ codebook section has " + std::to_string(bytes.size()) +
                " bytes, expected " + std::to_string(codebook_section_bytes(planes)));
  std::vector<VqCodebook> books(planes);
  for (int p = 0; p < planes; ++p) {
    books[p].codewords.resize(256 * 16);
    std::memcpy(books[p].codewords.data(), bytes.data() + size_t(p) * 256 * 16 * 4, 256 * 16 * 4);
  }
  return books;
}

}  // namespace pif
}  // namespace plenillum
