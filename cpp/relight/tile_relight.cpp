// DCT-domain and plane-wise relighting of one coded tile (see tile_relight.h). The DCT path
// parses the run/level stream itself (the format is dct_codec.cpp's) instead of going through a
// DctBlockVisitor: no virtual call, no scatter buffers, and planes whose light weights are all
// zero are only skipped over. Scratch memory is per thread and reused from tile to tile.
#include "relight/tile_relight.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "codec/dct8x8.h"
#include "container/pif_format.h"
#include "relight/relight_kernel.h"
#include "util/error.h"

namespace plenillum {

namespace {

// Weight of stored plane (j, k) in RGB channel r: w_r[k]·inv[r][j].
std::vector<std::array<float, 3>> plane_weights(const CodecConfig& cfg, int stored,
                                                const ChannelWeights& w) {
  const Matrix3& inv = inverse_matrix(cfg.color);
  std::vector<std::array<float, 3>> pw(size_t(cfg.channels) * stored);
  for (int j = 0; j < cfg.channels; ++j)
    for (int k = 0; k < stored; ++k)
      for (int r = 0; r < 3; ++r)
        pw[size_t(j) * stored + k][r] =
            k < int(w.w[r].size()) ? w.w[r][k] * (j < 3 ? inv[r][j] : 0.f) : 0.f;
  return pw;
}

// The run/level stream, read with the checks dct_visit_stream makes.
class Stream {
 public:
  Stream(const std::vector<uint8_t>& b, const std::string& where)
      : p_(b.data()), end_(b.data() + b.size()), where_(where) {}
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

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  const std::string& where_;
};

int64_t unzigzag(uint64_t v) { return int64_t(v >> 1) ^ -int64_t(v & 1); }

// Per block, how its pixels stand in the mask.
enum BlockMask : uint8_t { kNoneMasked = 0, kPartlyMasked = 1, kAllMasked = 2 };

std::vector<uint8_t> block_masks(const pif::TileMask& mask, int w, int h) {
  const int bw = (w + 7) / 8, bh = (h + 7) / 8;
  std::vector<uint8_t> out(size_t(bw) * bh, kNoneMasked);
  if (mask.empty()) return out;
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      int on = 0, all = 0;
      for (int y = by * 8; y < std::min(by * 8 + 8, h); ++y)
        for (int x = bx * 8; x < std::min(bx * 8 + 8, w); ++x, ++all)
          on += mask.constant[size_t(y) * w + x];
      out[size_t(by) * bw + bx] = on == 0 ? kNoneMasked : on == all ? kAllMasked : kPartlyMasked;
    }
  return out;
}

// A block's three RGB accumulators, [r][v·8 + u].
struct Acc3 {
  float a[3][64];
};

struct Scratch {
  std::vector<Acc3> main, high;  // high: k ≥ 1 terms of partly masked blocks
  std::vector<uint8_t> touched;  // per block: 1 main has a term, 2 main has AC, 4 high has one
  std::vector<uint8_t> stream;   // an unpacked stream when none is given
  std::vector<float> planes, acc;
};
Scratch& scratch() {
  static thread_local Scratch s;
  return s;
}

void idct_or_dc(const float* coeffs, bool ac, float* pix) {
  if (!ac) {
    std::fill(pix, pix + 64, coeffs[0] * 0.125f);  // the orthonormal DC basis is 1/8
    return;
  }
  Block8 in, out;
  std::memcpy(in.data(), coeffs, sizeof(in));
  dct8x8_inverse(in, out);
  std::memcpy(pix, out.data(), sizeof(out));
}

void write_blocks(const Scratch& s, const std::vector<uint8_t>& masks, const pif::TileMask& mask,
                  int w, int h, float* out) {
  const int bw = (w + 7) / 8, bh = (h + 7) / 8;
  float pix[64], high[64];
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      const size_t b = size_t(by) * bw + bx;
      const uint8_t t = s.touched[b];
      for (int r = 0; r < 3; ++r) {
        if (t & 1) idct_or_dc(s.main[b].a[r], t & 2, pix);
        else std::fill(pix, pix + 64, 0.f);
        const bool add_high = masks[b] == kPartlyMasked && (t & 4);
        if (add_high) idct_or_dc(s.high[b].a[r], true, high);
        for (int y = 0; y < 8 && by * 8 + y < h; ++y)
          for (int x = 0; x < 8 && bx * 8 + x < w; ++x) {
            const size_t i = size_t(by * 8 + y) * w + bx * 8 + x;
            float v = pix[y * 8 + x];
            if (add_high && !mask.constant[i]) v += high[y * 8 + x];
            out[i * 3 + r] = v;
          }
      }
    }
}

void relight_stream(const std::vector<uint8_t>& stream, int w, int h, int stored,
                    const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                    const std::string& where, const pif::TileMask& mask) {
  const auto pw = plane_weights(cfg, stored, weights);
  const auto& qm = quant_matrix(cfg.matrix);
  const int bw = (w + 7) / 8, bh = (h + 7) / 8;
  const size_t blocks = size_t(bw) * bh;
  const std::vector<uint8_t> masks = block_masks(mask, w, h);
  Scratch& s = scratch();
  s.main.resize(blocks);
  s.high.resize(blocks);
  s.touched.assign(blocks, 0);
  std::memset(s.main.data(), 0, blocks * sizeof(Acc3));
  if (!mask.empty()) std::memset(s.high.data(), 0, blocks * sizeof(Acc3));
  Stream in(stream, where);
  alignas(32) float wq[3][64];  // the plane's weight × step × matrix entry, per position
  for (int p = 0; p < cfg.channels * stored; ++p) {
    const float step = cfg.plane_steps.at(size_t(p / stored) * cfg.count + p % stored);
    if (!(step > 0)) continue;
    const bool high_band = p % stored > 0;
    const bool weighted = pw[p][0] != 0.f || pw[p][1] != 0.f || pw[p][2] != 0.f;
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < 64; ++i) wq[r][i] = pw[p][r] * step * qm[i];
    int64_t prev_dc = 0;
    for (size_t b = 0; b < blocks; ++b) {
      const uint64_t nnz = in.varint();
      if (nnz > 64) throw Error(where + ": DCT block with more than 64 levels");
      Acc3* acc = !weighted                         ? nullptr
                  : !high_band                      ? &s.main[b]
                  : masks[b] == kNoneMasked         ? &s.main[b]
                  : masks[b] == kPartlyMasked       ? &s.high[b]
                                                    : nullptr;  // all masked: k ≥ 1 is zero
      const uint8_t any = acc == &s.main[b] ? 1 : 4, ac = acc == &s.main[b] ? 2 : 4;
      int i = -1;
      for (uint64_t n = 0; n < nnz; ++n) {
        i += int(std::min<uint64_t>(in.varint(), 64)) + 1;
        if (i >= 64) throw Error(where + ": DCT block runs past 64 coefficients");
        const int64_t level = unzigzag(in.varint());
        if (i == 0) {
          // A forged stream can carry any 64-bit delta: overflow is corruption.
          if (__builtin_add_overflow(prev_dc, level, &prev_dc))
            throw Error(where + ": DCT DC level overflows (corrupt stream)");
          continue;
        }
        if (!acc) continue;
        const int pos = kZigzag[i];
        const float l = float(level);
        acc->a[0][pos] += wq[0][pos] * l;
        acc->a[1][pos] += wq[1][pos] * l;
        acc->a[2][pos] += wq[2][pos] * l;
        s.touched[b] |= any | ac;
      }
      if (acc && prev_dc != 0) {
        const float l = float(prev_dc);
        for (int r = 0; r < 3; ++r) acc->a[r][0] += wq[r][0] * l;
        s.touched[b] |= any;
      }
    }
  }
  if (!in.done()) throw Error(where + ": DCT stream has trailing bytes");
  write_blocks(s, masks, mask, w, h, out);
}

// out[i·3 + r] = Σ_p pw[p][r]·planes[p][i], with the relight kernel.
void relight_planes(const float* planes, int n_planes, size_t n,
                    const std::vector<std::array<float, 3>>& pw, float* out) {
  Scratch& s = scratch();
  s.acc.resize(3 * n);
  std::vector<const float*> maps;
  std::vector<float> w;
  for (int r = 0; r < 3; ++r) {
    maps.clear();
    w.clear();
    for (int p = 0; p < n_planes; ++p)
      if (pw[p][r] != 0.f) {
        maps.push_back(planes + size_t(p) * n);
        w.push_back(pw[p][r]);
      }
    kernel::weighted_sum_f32(s.acc.data() + r * n, maps.data(), w.data(), int(maps.size()),
                             long(n));
  }
  kernel::interleave_rgb(s.acc.data(), s.acc.data() + n, s.acc.data() + 2 * n, out, long(n));
}

}  // namespace

void relight_dct_stream(const std::vector<uint8_t>& stream, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask) {
  relight_stream(stream, width, height, stored, cfg, weights, out, where, mask);
}

void relight_coded_tile(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask) {
  const size_t n = size_t(width) * height;
  if (stored == 0) {
    std::fill(out, out + 3 * n, 0.f);
    return;
  }
  Scratch& s = scratch();
  if (cfg.kind == CodecKind::dct) {
    std::vector<uint8_t> stream = std::move(s.stream);  // relight_stream reuses scratch too
    dct_unpack_into(data, size, cfg.channels * stored, width, height, stream, where);
    relight_stream(stream, width, height, stored, cfg, weights, out, where, mask);
    s.stream = std::move(stream);
    return;
  }
  const int n_planes = cfg.channels * stored;
  const size_t floats = size_t(n_planes) * n;
  const float* planes = reinterpret_cast<const float*>(data);
  const bool in_place = cfg.kind == CodecKind::raw && mask.empty() &&
                        reinterpret_cast<uintptr_t>(data) % alignof(float) == 0;
  std::vector<float> decoded;
  if (in_place) {
    if (size != floats * sizeof(float))
      throw Error(where + ": raw payload has " + std::to_string(size) + " bytes, expected " +
                  std::to_string(floats * sizeof(float)));
  } else {
    PifTileRect rect{0, 0, width, height};
    decoded.resize(floats);
    if (mask.empty()) {
      decode_tile_planes(data, size, width, height, stored, cfg, decoded.data(), where);
    } else {
      auto full = pif::unpack_body(data, size, rect, stored, cfg, mask, where);
      decode_tile_planes(full.data(), full.size(), width, height, stored, cfg, decoded.data(),
                         where);
      pif::zero_constant_pixels(decoded.data(), cfg.channels, stored, mask);
    }
    planes = decoded.data();
  }
  relight_planes(planes, n_planes, n, plane_weights(cfg, stored, weights), out);
}

}  // namespace plenillum
