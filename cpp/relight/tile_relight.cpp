// DCT-domain and plane-wise relighting of one coded tile (see tile_relight.h). The DCT path
// walks the run/level stream with the codec's one parser (codec/dct_stream.h) and a sink that
// accumulates each level straight into its block's RGB accumulators: no virtual call, no scatter
// buffers, and planes whose light weights are all zero are only skipped over. Scratch memory is
// per thread and reused from tile to tile.
#include "relight/tile_relight.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "codec/dct8x8.h"
#include "codec/dct_stream.h"
#include "container/pif_format.h"
#include "relight/relight_kernel.h"
#include "util/error.h"

namespace plenillum {

namespace {

// Weight of stored plane (j, k) in RGB channel r: w_r[k]·inv(r, j).
std::vector<std::array<float, 3>> plane_weights(const CodecConfig& cfg, int stored,
                                                const ChannelWeights& w) {
  const Mat3& inv = inverse_matrix(cfg.color);
  std::vector<std::array<float, 3>> pw(size_t(cfg.channels) * stored);
  for (int j = 0; j < cfg.channels; ++j)
    for (int k = 0; k < stored; ++k)
      for (int r = 0; r < 3; ++r)
        pw[size_t(j) * stored + k][r] =
            k < int(w.w[r].size()) ? w.w[r][k] * (j < 3 ? float(inv(r, j)) : 0.f) : 0.f;
  return pw;
}

// Per block, how its pixels stand in the mask, and whether any of them is needed.
enum BlockMask : uint8_t { kNoneMasked = 0, kPartlyMasked = 1, kAllMasked = 2, kNotNeeded = 3 };

std::vector<uint8_t> block_masks(const pif::TileMask& mask, const uint8_t* needed, int w, int h) {
  const int bw = (w + 7) / 8, bh = (h + 7) / 8;
  std::vector<uint8_t> out(size_t(bw) * bh, kNoneMasked);
  if (mask.empty() && !needed) return out;
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      int on = 0, all = 0, wanted = 0;
      for (int y = by * 8; y < std::min(by * 8 + 8, h); ++y)
        for (int x = bx * 8; x < std::min(bx * 8 + 8, w); ++x, ++all) {
          const size_t i = size_t(y) * w + x;
          if (!mask.empty()) on += mask.constant[i];
          wanted += !needed || needed[i];
        }
      out[size_t(by) * bw + bx] = wanted == 0 ? kNotNeeded
                                  : on == 0   ? kNoneMasked
                                  : on == all ? kAllMasked
                                              : kPartlyMasked;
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
  std::vector<uint8_t> body;     // an unpacked raw or VQ body (a tile with constant pixels)
  std::vector<float> planes;     // decoded planes of a VQ tile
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
      if (masks[b] == kNotNeeded) continue;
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

// Accumulates each level, weighted for every RGB channel, into its block's accumulator: the
// main one, or for the k ≥ 1 planes of a partly masked block the one its unmasked pixels add.
class RelightSink : public DctStreamSink {
 public:
  RelightSink(const CodecConfig& cfg, int stored, const std::vector<std::array<float, 3>>& pw,
              const std::vector<uint8_t>& masks, Scratch& s)
      : cfg_(cfg), stored_(stored), pw_(pw), qm_(quant_matrix(cfg.matrix)), masks_(masks), s_(s) {}

  float step(int p) const {
    return cfg_.plane_steps.at(size_t(p / stored_) * cfg_.count + p % stored_);
  }
  void begin_plane(int p, float step) {
    high_band_ = p % stored_ > 0;
    weighted_ = pw_[p][0] != 0.f || pw_[p][1] != 0.f || pw_[p][2] != 0.f;
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < 64; ++i) wq_[r][i] = pw_[p][r] * step * qm_[i];
  }
  void begin_block(size_t b) {
    const uint8_t m = masks_[b];
    acc_ = !weighted_ || m == kNotNeeded      ? nullptr
           : !high_band_ || m == kNoneMasked ? &s_.main[b]
           : m == kPartlyMasked              ? &s_.high[b]
                                             : nullptr;  // all masked: k ≥ 1 is zero
    any_ = acc_ == &s_.main[b] ? 1 : 4;
    ac_ = acc_ == &s_.main[b] ? 2 : 4;
  }
  void ac(size_t b, int pos, int64_t level) {
    if (!acc_) return;
    const float l = float(level);
    acc_->a[0][pos] += wq_[0][pos] * l;
    acc_->a[1][pos] += wq_[1][pos] * l;
    acc_->a[2][pos] += wq_[2][pos] * l;
    s_.touched[b] |= any_ | ac_;
  }
  void end_block(size_t b, int64_t dc) {
    if (!acc_ || dc == 0) return;
    const float l = float(dc);
    for (int r = 0; r < 3; ++r) acc_->a[r][0] += wq_[r][0] * l;
    s_.touched[b] |= any_;
  }

 private:
  const CodecConfig& cfg_;
  const int stored_;
  const std::vector<std::array<float, 3>>& pw_;
  const std::array<float, 64>& qm_;
  const std::vector<uint8_t>& masks_;
  Scratch& s_;
  bool high_band_ = false, weighted_ = false;
  Acc3* acc_ = nullptr;
  uint8_t any_ = 0, ac_ = 0;
  alignas(32) float wq_[3][64];  // the plane's weight × step × matrix entry, per position
};

void relight_stream(const std::vector<uint8_t>& stream, int w, int h, int stored,
                    const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                    const std::string& where, const pif::TileMask& mask, const uint8_t* needed) {
  const auto pw = plane_weights(cfg, stored, weights);
  const size_t blocks = size_t(dct_blocks_along(w)) * dct_blocks_along(h);
  const std::vector<uint8_t> masks = block_masks(mask, needed, w, h);
  Scratch& s = scratch();
  s.main.resize(blocks);
  s.high.resize(blocks);
  s.touched.assign(blocks, 0);
  std::memset(s.main.data(), 0, blocks * sizeof(Acc3));
  if (!mask.empty()) std::memset(s.high.data(), 0, blocks * sizeof(Acc3));
  RelightSink sink(cfg, stored, pw, masks, s);
  parse_dct_stream(stream.data(), stream.size(), cfg.channels * stored, w, h, sink, where);
  write_blocks(s, masks, mask, w, h, out);
}

// out[i·3 + r] = Σ_p pw[p][r]·planes[p][i], with the relight kernel; with `needed`, row by
// row over the span of each row's needed pixels.
void relight_planes(const float* planes, int n_planes, int w, int h,
                    const std::vector<std::array<float, 3>>& pw, float* out,
                    const uint8_t* needed) {
  const size_t n = size_t(w) * h;
  kernel::RgbTerms<float> terms;
  for (int r = 0; r < 3; ++r)
    for (int p = 0; p < n_planes; ++p) terms.add(r, planes + size_t(p) * n, pw[p][r]);
  if (!needed) return kernel::weighted_sum_rgb(terms, 0, long(n), out, false);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = needed + size_t(y) * w;
    int x0 = 0, x1 = w;
    while (x0 < w && !row[x0]) ++x0;
    while (x1 > x0 && !row[x1 - 1]) --x1;
    if (x0 == x1) continue;
    const long first = long(y) * w + x0;
    kernel::weighted_sum_rgb(terms, first, x1 - x0, out + first * 3, false);
  }
}

}  // namespace

void relight_dct_stream(const std::vector<uint8_t>& stream, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask,
                        const uint8_t* needed) {
  relight_stream(stream, width, height, stored, cfg, weights, out, where, mask, needed);
}

void relight_raw_body(const std::vector<uint8_t>& body, int width, int height, int stored,
                      const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                      const std::string& where, const uint8_t* needed) {
  const int n_planes = cfg.channels * stored;
  const size_t floats = size_t(n_planes) * width * height;
  if (body.size() != floats * sizeof(float))
    throw Error(where + ": raw payload has " + std::to_string(body.size()) + " bytes, expected " +
                std::to_string(floats * sizeof(float)));
  relight_planes(reinterpret_cast<const float*>(body.data()), n_planes, width, height,
                 plane_weights(cfg, stored, weights), out, needed);
}

void relight_coded_tile(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where, const pif::TileMask& mask,
                        const uint8_t* needed) {
  const size_t n = size_t(width) * height;
  if (stored == 0) {
    std::fill(out, out + 3 * n, 0.f);
    return;
  }
  Scratch& s = scratch();
  if (cfg.kind == CodecKind::dct) {
    std::vector<uint8_t> stream = std::move(s.stream);  // relight_stream reuses scratch too
    dct_unpack_into(data, size, cfg.channels * stored, width, height, stream, where);
    relight_stream(stream, width, height, stored, cfg, weights, out, where, mask, needed);
    s.stream = std::move(stream);
    return;
  }
  const int n_planes = cfg.channels * stored;
  const size_t floats = size_t(n_planes) * n;
  const float* planes = reinterpret_cast<const float*>(data);
  const bool in_place = cfg.kind == CodecKind::raw && mask.empty() &&
                        reinterpret_cast<uintptr_t>(data) % alignof(float) == 0;
  if (in_place) {
    if (size != floats * sizeof(float))
      throw Error(where + ": raw payload has " + std::to_string(size) + " bytes, expected " +
                  std::to_string(floats * sizeof(float)));
  } else if (cfg.kind == CodecKind::raw) {
    // Unpacked in place of the masked values (zeros); the floats are then read where they are.
    pif::unpack_body_into(data, size, PifTileRect{0, 0, width, height}, stored, cfg, mask,
                          s.body, where);
    return relight_raw_body(s.body, width, height, stored, cfg, weights, out, where, needed);
  } else {
    s.planes.resize(floats);
    if (mask.empty()) {
      decode_tile_planes(data, size, width, height, stored, cfg, s.planes.data(), where);
    } else {
      pif::unpack_body_into(data, size, PifTileRect{0, 0, width, height}, stored, cfg, mask,
                            s.body, where);
      decode_tile_planes(s.body.data(), s.body.size(), width, height, stored, cfg,
                         s.planes.data(), where);
      pif::zero_constant_pixels(s.planes.data(), cfg.channels, stored, mask);
    }
    planes = s.planes.data();
  }
  relight_planes(planes, n_planes, width, height, plane_weights(cfg, stored, weights), out,
                 needed);
}

}  // namespace plenillum
