// The DCT tile codec's run/level stream (what dct_codec.cpp writes before zstd), parsed in one
// place for every reader: decoding to planes, the byte accounting of `plenillum info`, and the
// relight in the DCT domain (relight/tile_relight.cpp) all walk a stream with
// parse_dct_stream and differ only in the sink that receives the levels. Every check a forged
// stream needs is here: numbers running past the end or past 64 bits, blocks of more than 64
// levels or runs past the 64th coefficient, a DC prediction that overflows, trailing bytes.
//
// Stream layout, per plane with a step > 0 and per 8×8 block in raster order: varint(n_nonzero),
// then n_nonzero pairs (varint zero-run, zigzag-varint level) in zigzag order; the DC level is
// coded as its difference from the previous block's DC in the same plane.
//
// A template, so a sink's calls inline into the parsing loop (the relight's inner loop is one
// multiply-add per level and channel; a virtual call per level would cost more than that).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "codec/dct8x8.h"
#include "util/error.h"

namespace plenillum {

// Varints of a run/level stream, bounds-checked; errors name `where`.
class DctStreamReader {
 public:
  DctStreamReader(const uint8_t* data, size_t size, const std::string& where)
      : begin_(data), p_(data), end_(data + size), where_(where) {}
  uint64_t varint() {
    if (p_ < end_ && *p_ < 0x80) return *p_++;  // almost every number is one byte
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ >= end_) throw Error(where_ + ": DCT stream ends early");
      const uint8_t byte = *p_++;
      v |= uint64_t(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    throw Error(where_ + ": DCT stream has an overlong number");
  }
  bool done() const { return p_ == end_; }
  size_t position() const { return size_t(p_ - begin_); }

 private:
  const uint8_t* begin_;
  const uint8_t* p_;
  const uint8_t* end_;
  const std::string& where_;
};

inline int64_t dct_unzigzag(uint64_t v) { return int64_t(v >> 1) ^ -int64_t(v & 1); }
inline int dct_blocks_along(int n) { return (n + 7) / 8; }

// What parse_dct_stream calls; a sink derives from this and hides the calls it needs.
struct DctStreamSink {
  // The quantiser step of plane p: planes with a step ≤ 0 are not in the stream.
  float step(int p) const { return 0.f; }
  void begin_plane(int p, float step) {}
  void begin_block(size_t block) {}
  // An AC level (zigzag index 1..63; `pos` its row-major [v][u] position).
  void ac(size_t block, int pos, int64_t level) {}
  // The block's DC level after prediction (0 when the block stores none).
  void end_block(size_t block, int64_t dc) {}
  void end_plane(int p, size_t stream_bytes) {}
};

// Walks the stream of n_planes planes of a width × height tile; blocks are numbered in raster
// order, by · ⌈width/8⌉ + bx.
template <class Sink>
void parse_dct_stream(const uint8_t* data, size_t size, int n_planes, int width, int height,
                      Sink& sink, const std::string& where) {
  DctStreamReader in(data, size, where);
  const size_t blocks = size_t(dct_blocks_along(width)) * dct_blocks_along(height);
  for (int p = 0; p < n_planes; ++p) {
    const float step = sink.step(p);
    if (!(step > 0)) continue;
    const size_t start = in.position();
    sink.begin_plane(p, step);
    int64_t prev_dc = 0;
    for (size_t b = 0; b < blocks; ++b) {
      const uint64_t nnz = in.varint();
      if (nnz > 64) throw Error(where + ": DCT block with more than 64 levels");
      sink.begin_block(b);
      int i = -1;
      for (uint64_t n = 0; n < nnz; ++n) {
        i += int(std::min<uint64_t>(in.varint(), 64)) + 1;
        if (i >= 64) throw Error(where + ": DCT block runs past 64 coefficients");
        const int64_t level = dct_unzigzag(in.varint());
        if (i == 0) {
          // A forged stream can carry any 64-bit delta: overflow is corruption, not arithmetic.
          if (__builtin_add_overflow(prev_dc, level, &prev_dc))
            throw Error(where + ": DCT DC level overflows (corrupt stream)");
          continue;
        }
        sink.ac(b, kZigzag[i], level);
      }
      sink.end_block(b, prev_dc);
    }
    sink.end_plane(p, in.position() - start);
  }
  if (!in.done()) throw Error(where + ": DCT stream has trailing bytes");
}

}  // namespace plenillum
