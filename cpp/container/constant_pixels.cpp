// Constant-pixel detection, tile masks and the packed raw/VQ bodies (see constant_pixels.h).
#include "container/constant_pixels.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "codec/zstd_buffer.h"
#include "container/pif_format.h"
#include "util/error.h"

namespace plenillum {

std::vector<uint8_t> constant_pixel_flags(const CoefficientMaps& maps, double fraction) {
  const size_t n = maps.pixels();
  std::vector<uint8_t> flags(n, 0);
  if (fraction <= 0 || maps.count() < 2) return flags;
  std::vector<double> e0(n, 0.0), hi(n, 0.0);
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < maps.count(); ++k) {
      const float* m = maps.map(c, k);
      double* e = k == 0 ? e0.data() : hi.data();
      for (size_t i = 0; i < n; ++i) e[i] += double(m[i]) * m[i];
    }
  for (size_t i = 0; i < n; ++i) flags[i] = hi[i] <= fraction * e0[i];
  return flags;
}

namespace pif {

namespace {

constexpr uint32_t kMaskBits = 0, kMaskZstd = 1;

bool block_masked(const TileMask& mask, int width, int height, int bx, int by) {
  for (int y = by * 4; y < std::min(by * 4 + 4, height); ++y)
    for (int x = bx * 4; x < std::min(bx * 4 + 4, width); ++x)
      if (!mask.constant[size_t(y) * width + x]) return false;
  return true;
}

// Calls keep(full_offset, bytes) for every stored run of the body, in order.
template <typename Keep>
void for_each_kept(const PifTileRect& rect, int stored, const CodecConfig& codec,
                   const TileMask& mask, Keep keep) {
  const size_t pixels = size_t(rect.width) * rect.height;
  if (codec.kind == CodecKind::raw) {
    size_t at = 0;
    for (int c = 0; c < codec.channels; ++c)
      for (int k = 0; k < stored; ++k) {
        for (size_t i = 0; i < pixels; ++i, at += 4)
          if (k == 0 || !mask.constant[i]) keep(at, 4);
      }
    return;
  }
  const int bw = (rect.width + 3) / 4, bh = (rect.height + 3) / 4;
  std::vector<uint8_t> masked(size_t(bw) * bh);
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx)
      masked[size_t(by) * bw + bx] = block_masked(mask, rect.width, rect.height, bx, by);
  size_t at = 0;
  for (int c = 0; c < codec.channels; ++c)
    for (int k = 0; k < stored; ++k)
      for (size_t b = 0; b < masked.size(); ++b, ++at)
        if (k == 0 || !masked[b]) keep(at, 1);
}

size_t full_body_bytes(const PifTileRect& rect, int stored, const CodecConfig& codec) {
  const size_t planes = size_t(codec.channels) * stored;
  if (codec.kind == CodecKind::raw) return planes * rect.width * rect.height * 4;
  return planes * ((rect.width + 3) / 4) * ((rect.height + 3) / 4);
}

}  // namespace

TileMask tile_mask(const std::vector<uint8_t>& flags, int image_width, const PifTileRect& rect) {
  TileMask m;
  if (flags.empty()) return m;
  m.constant.resize(size_t(rect.width) * rect.height);
  for (int y = 0; y < rect.height; ++y)
    for (int x = 0; x < rect.width; ++x) {
      uint8_t f = flags[size_t(rect.y0 + y) * image_width + rect.x0 + x];
      m.constant[size_t(y) * rect.width + x] = f;
      m.count += f;
    }
  return m;
}

void zero_constant_pixels(float* planes, int channels, int stored, const TileMask& mask) {
  if (mask.empty()) return;
  const size_t pixels = mask.constant.size();
  for (int c = 0; c < channels; ++c)
    for (int k = 1; k < stored; ++k) {
      float* p = planes + (size_t(c) * stored + k) * pixels;
      for (size_t i = 0; i < pixels; ++i)
        if (mask.constant[i]) p[i] = 0.f;
    }
}

std::vector<uint8_t> encode_mask_section(const TileMask& mask) {
  std::vector<uint8_t> bits((mask.constant.size() + 7) / 8, 0);
  for (size_t i = 0; i < mask.constant.size(); ++i)
    if (mask.constant[i]) bits[i / 8] |= uint8_t(1u << (i % 8));
  std::vector<uint8_t> packed = zstd_compress(bits.data(), bits.size(), 9);
  const bool zstd = packed.size() < bits.size();
  const std::vector<uint8_t>& body = zstd ? packed : bits;
  std::vector<uint8_t> out;
  put_u32(out, uint32_t(mask.count));
  put_u32(out, zstd ? kMaskZstd : kMaskBits);
  put_u32(out, uint32_t(body.size()));
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

uint64_t max_mask_section_bytes(int pixels) {
  return 12 + uint64_t(pixels + 7) / 8;  // the bits are stored as they are when zstd is larger
}

size_t decode_mask_section(const uint8_t* data, size_t size, int pixels, TileMask& mask,
                           const std::string& where) {
  const std::string what = where + ": constant-pixel mask: ";
  if (size < 12) throw Error(what + "the payload ends inside its 12-byte header");
  const uint32_t count = get_u32(data), encoding = get_u32(data + 4), length = get_u32(data + 8);
  const size_t bit_bytes = (size_t(pixels) + 7) / 8;
  if (count < 1 || count > uint32_t(pixels))
    throw Error(what + "counts " + std::to_string(count) + " constant pixels in a tile of " +
                std::to_string(pixels));
  if (encoding != kMaskBits && encoding != kMaskZstd)
    throw Error(what + "unknown encoding " + std::to_string(encoding) + " (0: bits, 1: zstd)");
  if (length > size - 12)
    throw Error(what + "claims " + std::to_string(length) + " bytes, the payload has " +
                std::to_string(size - 12) + " left");
  std::vector<uint8_t> bits;
  if (encoding == kMaskZstd) {
    bits = zstd_decompress(data + 12, length, bit_bytes, what.substr(0, what.size() - 2));
  } else {
    if (length != bit_bytes)
      throw Error(what + "has " + std::to_string(length) + " bytes of bits, a tile of " +
                  std::to_string(pixels) + " pixels needs " + std::to_string(bit_bytes));
    bits.assign(data + 12, data + 12 + length);
  }
  mask.constant.assign(pixels, 0);
  int set = 0;
  for (size_t i = 0; i < bit_bytes * 8; ++i) {
    const bool on = bits[i / 8] >> (i % 8) & 1;
    if (on && i >= size_t(pixels)) throw Error(what + "has bits set past the tile's last pixel");
    if (on) mask.constant[i] = 1;
    set += on;
  }
  if (set != int(count))
    throw Error(what + "has " + std::to_string(set) + " bits set but counts " +
                std::to_string(count));
  mask.count = set;
  return 12 + length;
}

std::vector<uint8_t> pack_body(const std::vector<uint8_t>& full, const PifTileRect& rect,
                               int stored, const CodecConfig& codec, const TileMask& mask) {
  if (mask.empty() || codec.kind == CodecKind::dct) return full;
  std::vector<uint8_t> out;
  out.reserve(full.size());
  for_each_kept(rect, stored, codec, mask, [&](size_t at, size_t n) {
    out.insert(out.end(), full.begin() + at, full.begin() + at + n);
  });
  return out;
}

std::vector<uint8_t> unpack_body(const uint8_t* data, size_t size, const PifTileRect& rect,
                                 int stored, const CodecConfig& codec, const TileMask& mask,
                                 const std::string& where) {
  std::vector<uint8_t> full;
  unpack_body_into(data, size, rect, stored, codec, mask, full, where);
  return full;
}

void unpack_body_into(const uint8_t* data, size_t size, const PifTileRect& rect, int stored,
                      const CodecConfig& codec, const TileMask& mask, std::vector<uint8_t>& full,
                      const std::string& where) {
  if (mask.empty() || codec.kind == CodecKind::dct) {
    full.assign(data, data + size);
    return;
  }
  size_t expected = 0;
  for_each_kept(rect, stored, codec, mask, [&](size_t, size_t n) { expected += n; });
  if (size != expected)
    throw Error(where + ": " + to_string(codec.kind) + " payload has " + std::to_string(size) +
                " bytes, with its constant-pixel mask it must have " + std::to_string(expected));
  full.assign(full_body_bytes(rect, stored, codec), 0);
  size_t from = 0;
  for_each_kept(rect, stored, codec, mask, [&](size_t at, size_t n) {
    std::memcpy(full.data() + at, data + from, n);
    from += n;
  });
}

}  // namespace pif
}  // namespace plenillum
