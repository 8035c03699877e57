// Block-DCT tile codec (see dct_codec.h). The run/level stream's layout and its one parser are
// codec/dct_stream.h; this file writes it, and decodes through that parser.
#include "codec/dct_codec.h"

#include <algorithm>
#include <cmath>

#include "codec/dct8x8.h"
#include "codec/dct_stream.h"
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
  const int bw = dct_blocks_along(width), bh = dct_blocks_along(height);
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
  const uint64_t max_raw =
      uint64_t(n_planes) * dct_blocks_along(width) * dct_blocks_along(height) * 1281;
  if (raw > max_raw) throw Error(where + ": DCT payload claims an impossible size");
  zstd_decompress_into(data + 8, size - 8, raw, out, where);
}

namespace {

// Gathers each block's non-zero coefficients, dequantised, for a DctBlockVisitor.
class VisitorSink : public DctStreamSink {
 public:
  VisitorSink(const DctSettings& s, int width, DctBlockVisitor& visitor)
      : s_(s), qm_(quant_matrix(s.matrix)), bw_(dct_blocks_along(width)), visitor_(visitor) {}
  float step(int p) const { return s_.plane_steps.at(p); }
  void begin_plane(int p, float step) {
    plane_ = p;
    step_ = step;
  }
  void begin_block(size_t) { n_ = 1; }  // slot 0 is the DC coefficient
  void ac(size_t, int pos, int64_t level) {
    positions_[n_] = uint8_t(pos);
    values_[n_++] = float(level) * step_ * qm_[pos];
  }
  void end_block(size_t b, int64_t dc) {
    const int bx = int(b % bw_), by = int(b / bw_);
    positions_[0] = 0;
    values_[0] = float(dc) * step_ * qm_[0];
    if (dc != 0) visitor_.sparse_block(plane_, bx, by, positions_, values_, n_);
    else if (n_ > 1) visitor_.sparse_block(plane_, bx, by, positions_ + 1, values_ + 1, n_ - 1);
  }

 private:
  const DctSettings& s_;
  const std::array<float, 64>& qm_;
  const size_t bw_;
  DctBlockVisitor& visitor_;
  int plane_ = 0, n_ = 0;
  float step_ = 0;
  uint8_t positions_[64];
  float values_[64];
};

// Bytes of the stream each plane takes.
class PlaneBytesSink : public DctStreamSink {
 public:
  PlaneBytesSink(const DctSettings& s, std::vector<size_t>& bytes) : s_(s), bytes_(bytes) {}
  float step(int p) const { return s_.plane_steps.at(p); }
  void end_plane(int p, size_t stream_bytes) { bytes_[p] = stream_bytes; }

 private:
  const DctSettings& s_;
  std::vector<size_t>& bytes_;
};

}  // namespace

void dct_visit_stream(const std::vector<uint8_t>& stream, int n_planes, int width, int height,
                      const DctSettings& s, DctBlockVisitor& visitor, const std::string& where) {
  VisitorSink sink(s, width, visitor);
  parse_dct_stream(stream.data(), stream.size(), n_planes, width, height, sink, where);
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
  std::vector<size_t> bytes(n_planes, 0);
  PlaneBytesSink sink(s, bytes);
  parse_dct_stream(stream.data(), stream.size(), n_planes, width, height, sink, where);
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
