// DCT-domain and plane-wise relighting of one coded tile (see tile_relight.h).
#include "relight/tile_relight.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "codec/dct8x8.h"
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

// Accumulates weighted DCT blocks per RGB channel, then inverse-transforms each block once.
class DctDomainRelighter : public DctBlockVisitor {
 public:
  DctDomainRelighter(int width, int height, std::vector<std::array<float, 3>> weights)
      : w_(width), h_(height), bw_((width + 7) / 8), bh_((height + 7) / 8),
        weights_(std::move(weights)), acc_(size_t(bw_) * bh_ * 3) {
    for (auto& b : acc_) b.fill(0.f);
  }
  void block(int plane, int bx, int by, const std::array<float, 64>& coeffs) override {
    const auto& pw = weights_[plane];
    for (int r = 0; r < 3; ++r) {
      if (pw[r] == 0.f) continue;
      auto& a = acc_[(size_t(by) * bw_ + bx) * 3 + r];
      for (int i = 0; i < 64; ++i) a[i] += pw[r] * coeffs[i];
    }
  }
  void sparse_block(int plane, int bx, int by, const uint8_t* positions, const float* values,
                    int n) override {
    const auto& pw = weights_[plane];
    for (int r = 0; r < 3; ++r) {
      if (pw[r] == 0.f) continue;
      auto& a = acc_[(size_t(by) * bw_ + bx) * 3 + r];
      for (int i = 0; i < n; ++i) a[positions[i]] += pw[r] * values[i];
    }
  }
  void write(float* out) const {
    Block8 pix;
    for (int by = 0; by < bh_; ++by)
      for (int bx = 0; bx < bw_; ++bx)
        for (int r = 0; r < 3; ++r) {
          dct8x8_inverse(acc_[(size_t(by) * bw_ + bx) * 3 + r], pix);
          for (int y = 0; y < 8 && by * 8 + y < h_; ++y)
            for (int x = 0; x < 8 && bx * 8 + x < w_; ++x)
              out[(size_t(by * 8 + y) * w_ + bx * 8 + x) * 3 + r] = pix[y * 8 + x];
        }
  }

 private:
  int w_, h_, bw_, bh_;
  std::vector<std::array<float, 3>> weights_;
  std::vector<Block8> acc_;
};

}  // namespace

void relight_dct_stream(const std::vector<uint8_t>& stream, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where) {
  DctDomainRelighter relighter(width, height, plane_weights(cfg, stored, weights));
  dct_visit_stream(stream, cfg.channels * stored, width, height, dct_settings_for(cfg, stored),
                   relighter, where);
  relighter.write(out);
}

void relight_coded_tile(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& cfg, const ChannelWeights& weights, float* out,
                        const std::string& where) {
  if (cfg.kind == CodecKind::dct) {
    auto stream = dct_unpack(data, size, cfg.channels * stored, width, height, where);
    relight_dct_stream(stream, width, height, stored, cfg, weights, out, where);
    return;
  }
  auto pw = plane_weights(cfg, stored, weights);
  const size_t n = size_t(width) * height;
  // Raw payloads are the planes themselves: relight them in place, without a copy.
  std::vector<float> decoded;
  const float* planes = reinterpret_cast<const float*>(data);
  if (cfg.kind != CodecKind::raw || reinterpret_cast<uintptr_t>(data) % alignof(float) != 0) {
    decoded.resize(size_t(cfg.channels) * stored * n);
    decode_tile_planes(data, size, width, height, stored, cfg, decoded.data(), where);
    planes = decoded.data();
  } else if (size != size_t(cfg.channels) * stored * n * sizeof(float)) {
    throw Error(where + ": raw payload has " + std::to_string(size) + " bytes, expected " +
                std::to_string(size_t(cfg.channels) * stored * n * sizeof(float)));
  }
  // Planar accumulators keep the inner loop a unit-stride multiply-add that vectorises.
  std::vector<float> acc(3 * n, 0.f);
  for (size_t p = 0; p < pw.size(); ++p) {
    const float* __restrict plane = planes + p * n;
    for (int r = 0; r < 3; ++r) {
      const float w = pw[p][r];
      if (w == 0.f) continue;
      float* __restrict a = acc.data() + r * n;
      for (size_t i = 0; i < n; ++i) a[i] += w * plane[i];
    }
  }
  for (size_t i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) out[i * 3 + r] = acc[r * n + i];
}

}  // namespace plenillum
