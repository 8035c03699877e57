// Block-DCT tile codec (see dct_codec.h). Stream layout before zstd, per plane with a non-zero
// step and per block in raster order: varint(n_nonzero), then n_nonzero pairs
// (varint zero-run, zigzag-varint level) in zigzag order; the DC level is coded as its
// difference from the previous block's DC in the same plane.
#include "codec/dct_codec.h"

#include <algorithm>
#include <cmath>

#include "codec/dct8x8.h"
#include "codec/zstd_buffer.h"
#include "util/error.h"

namespace plenillum {

namespace {

void put_varint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(uint8_t(v) | 0x80);
    v >>= 7;
  }
  out.push_back(uint8_t(v));
}

uint64_t zigzag(int64_t v) { return (uint64_t(v) << 1) ^ uint64_t(v >> 63); }
int64_t unzigzag(uint64_t v) { return int64_t(v >> 1) ^ -int64_t(v & 1); }

class StreamReader {
 public:
  StreamReader(const std::vector<uint8_t>& buf, const std::string& where) : b_(buf), where_(where) {}
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= b_.size()) throw Error(where_ + ": DCT stream ends early");
      uint8_t byte = b_[pos_++];
      v |= uint64_t(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    throw Error(where_ + ": DCT stream has an overlong number");
  }
  bool done() const { return pos_ == b_.size(); }
  size_t position() const { return pos_; }

 private:
  const std::vector<uint8_t>& b_;
  size_t pos_ = 0;
  const std::string& where_;
};

int blocks_along(int n) { return (n + 7) / 8; }

void load_block(const float* plane, int width, int height, int bx, int by, Block8& out) {
  for (int y = 0; y < 8; ++y) {
    int sy = std::min(by * 8 + y, height - 1);
    for (int x = 0; x < 8; ++x) out[y * 8 + x] = plane[size_t(sy) * width + std::min(bx * 8 + x, width - 1)];
  }
}

}  // namespace

const std::array<float, 64>& quant_matrix(QuantMatrix m) {
  static const std::array<float, 64> flat = [] {
    std::array<float, 64> a;
    a.fill(1.f);
    return a;
  }();
  // The JPEG luminance table (ITU T.81 Annex K) relative to its DC entry.
  static const std::array<float, 64> jpeg = [] {
    const int t[64] = {16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
                       14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
                       18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
                       49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};
    std::array<float, 64> a;
    for (int i = 0; i < 64; ++i) a[i] = t[i] / 16.f;
    return a;
  }();
  return m == QuantMatrix::jpeg ? jpeg : flat;
}

std::vector<uint8_t> dct_encode_planes(const float* planes, int n_planes, int width, int height,
                                       const DctSettings& s) {
  const auto& qm = quant_matrix(s.matrix);
  const int bw = blocks_along(width), bh = blocks_along(height);
  std::vector<uint8_t> stream;
  Block8 pix, freq;
  for (int p = 0; p < n_planes; ++p) {
    const float step = s.plane_steps.at(p);
    if (!(step > 0)) continue;
    const float* plane = planes + size_t(p) * width * height;
    int64_t prev_dc = 0;
    for (int by = 0; by < bh; ++by)
      for (int bx = 0; bx < bw; ++bx) {
        load_block(plane, width, height, bx, by, pix);
        dct8x8_forward(pix, freq);
        int64_t levels[64];
        int nnz = 0;
        for (int i = 0; i < 64; ++i) {
          int pos = kZigzag[i];
          levels[i] = std::llround(double(freq[pos]) / (double(step) * qm[pos]));
          if (i == 0) {
            int64_t dc = levels[0];
            levels[0] = dc - prev_dc;
            prev_dc = dc;
          }
          nnz += levels[i] != 0;
        }
        put_varint(stream, nnz);
        for (int i = 0, run = 0; i < 64; ++i) {
          if (levels[i] == 0) {
            ++run;
            continue;
          }
          put_varint(stream, run);
          put_varint(stream, zigzag(levels[i]));
          run = 0;
        }
      }
  }
  std::vector<uint8_t> out;
  uint64_t raw = stream.size();
  for (int i = 0; i < 8; ++i) out.push_back(uint8_t(raw >> (8 * i)));
  auto packed = zstd_compress(stream.data(), stream.size(), s.zstd_level);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

std::vector<uint8_t> dct_unpack(const uint8_t* data, size_t size, int n_planes, int width,
                                int height, const std::string& where) {
  std::vector<uint8_t> out;
  dct_unpack_into(data, size, n_planes, width, height, out, where);
  return out;
}

void dct_unpack_into(const uint8_t* data, size_t size, int n_planes, int width, int height,
                     std::vector<uint8_t>& out, const std::string& where) {
  if (size < 8) throw Error(where + ": DCT payload too short");
  uint64_t raw = 0;
  for (int i = 0; i < 8; ++i) raw |= uint64_t(data[i]) << (8 * i);
  // A block costs at most 1 + 64·20 bytes of varints; anything larger is corrupt.
  const uint64_t max_raw = uint64_t(n_planes) * blocks_along(width) * blocks_along(height) * 1281;
  if (raw > max_raw) throw Error(where + ": DCT payload claims an impossible size");
  zstd_decompress_into(data + 8, size - 8, raw, out, where);
}

void dct_visit_stream(const std::vector<uint8_t>& stream, int n_planes, int width, int height,
                      const DctSettings& s, DctBlockVisitor& visitor, const std::string& where) {
  StreamReader in(stream, where);
  const auto& qm = quant_matrix(s.matrix);
  const int bw = blocks_along(width), bh = blocks_along(height);
  uint8_t positions[64];
  float values[64];
  for (int p = 0; p < n_planes; ++p) {
    const float step = s.plane_steps.at(p);
    if (!(step > 0)) continue;
    int64_t prev_dc = 0;
    for (int by = 0; by < bh; ++by)
      for (int bx = 0; bx < bw; ++bx) {
        uint64_t nnz = in.varint();
        if (nnz > 64) throw Error(where + ": DCT block with more than 64 levels");
        int i = -1, n = 1;  // slot 0 is the DC coefficient
        int64_t dc_delta = 0;
        for (uint64_t k = 0; k < nnz; ++k) {
          i += int(std::min<uint64_t>(in.varint(), 64)) + 1;
          if (i >= 64) throw Error(where + ": DCT block runs past 64 coefficients");
          int64_t level = unzigzag(in.varint());
          if (i == 0) {
            dc_delta = level;
            continue;
          }
          positions[n] = uint8_t(kZigzag[i]);
          values[n++] = float(level) * step * qm[kZigzag[i]];
        }
        // A forged stream can carry any 64-bit delta: overflow is corruption, not arithmetic.
        if (__builtin_add_overflow(prev_dc, dc_delta, &prev_dc))
          throw Error(where + ": DCT DC level overflows (corrupt stream)");
        positions[0] = 0;
        values[0] = float(prev_dc) * step * qm[0];
        if (prev_dc != 0) visitor.sparse_block(p, bx, by, positions, values, n);
        else if (n > 1) visitor.sparse_block(p, bx, by, positions + 1, values + 1, n - 1);
      }
  }
  if (!in.done()) throw Error(where + ": DCT stream has trailing bytes");
}

void DctBlockVisitor::sparse_block(int plane, int bx, int by, const uint8_t* positions,
                                   const float* values, int n) {
  std::array<float, 64> coeffs;
  coeffs.fill(0.f);
  for (int i = 0; i < n; ++i) coeffs[positions[i]] = values[i];
  block(plane, bx, by, coeffs);
}

std::vector<size_t> dct_stream_plane_bytes(const std::vector<uint8_t>& stream, int n_planes,
                                           int width, int height, const DctSettings& s,
                                           const std::string& where) {
  StreamReader in(stream, where);
  std::vector<size_t> bytes(n_planes, 0);
  const long blocks = long(blocks_along(width)) * blocks_along(height);
  for (int p = 0; p < n_planes; ++p) {
    if (!(s.plane_steps.at(p) > 0)) continue;
    size_t start = in.position();
    for (long b = 0; b < blocks; ++b) {
      uint64_t nnz = in.varint();
      if (nnz > 64) throw Error(where + ": DCT block with more than 64 levels");
      for (uint64_t n = 0; n < 2 * nnz; ++n) in.varint();
    }
    bytes[p] = in.position() - start;
  }
  return bytes;
}

void dct_visit_blocks(const uint8_t* data, size_t size, int n_planes, int width, int height,
                      const DctSettings& s, DctBlockVisitor& visitor, const std::string& where) {
  auto stream = dct_unpack(data, size, n_planes, width, height, where);
  dct_visit_stream(stream, n_planes, width, height, s, visitor, where);
}

namespace {

// Inverse-transforms each visited block into its place in the planes.
class PlaneWriter : public DctBlockVisitor {
 public:
  PlaneWriter(float* planes, int width, int height) : planes_(planes), w_(width), h_(height) {}
  void block(int plane, int bx, int by, const std::array<float, 64>& coeffs) override {
    Block8 pix;
    dct8x8_inverse(coeffs, pix);
    float* dst = planes_ + size_t(plane) * w_ * h_;
    for (int y = 0; y < 8 && by * 8 + y < h_; ++y)
      for (int x = 0; x < 8 && bx * 8 + x < w_; ++x)
        dst[size_t(by * 8 + y) * w_ + bx * 8 + x] = pix[y * 8 + x];
  }

 private:
  float* planes_;
  int w_, h_;
};

}  // namespace

void dct_decode_planes(const uint8_t* data, size_t size, int n_planes, int width, int height,
                       const DctSettings& s, float* planes, const std::string& where) {
  std::fill(planes, planes + size_t(n_planes) * width * height, 0.f);
  PlaneWriter writer(planes, width, height);
  dct_visit_blocks(data, size, n_planes, width, height, s, writer, where);
}

}  // namespace plenillum
