// The 8×8 block-DCT codec for a tile of coefficient maps (the seed's §VII-B, done with a modern
// entropy coder): each plane (one channel's coefficient map over the tile) is cut into 8×8
// blocks (edges padded by replication), transformed, quantised with the plane's step times the
// quantisation matrix, and the non-zero levels are written as (zero run, level) varints in
// zigzag order, DC predicted from the previous block, the whole tile compressed with zstd.
// Decoding work is proportional to the non-zero levels, not to the tile's size.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace plenillum {

enum class QuantMatrix { flat, jpeg };  // flat is MSE-optimal for an orthonormal transform

struct DctSettings {
  std::vector<float> plane_steps;  // quantiser step of each plane (≤ 0: plane stored as zero)
  QuantMatrix matrix = QuantMatrix::flat;
  int zstd_level = 6;
};

// The 64 relative steps of a quantisation matrix, row-major [v][u], DC = 1.
const std::array<float, 64>& quant_matrix(QuantMatrix m);

// planes: [plane][y][x] floats of a width × height tile.
std::vector<uint8_t> dct_encode_planes(const float* planes, int n_planes, int width, int height,
                                       const DctSettings& settings);

// Receives the dequantised DCT coefficients of one 8×8 block of one plane.
struct DctBlockVisitor {
  virtual ~DctBlockVisitor() = default;
  // bx, by: block position in the tile; coeffs: row-major [v][u] (zero where nothing stored)
  virtual void block(int plane, int bx, int by, const std::array<float, 64>& coeffs) = 0;
  // The same block as its n non-zero coefficients (row-major positions and values). The default
  // scatters them and calls block(); visitors that only accumulate override it to do n steps
  // instead of 64.
  virtual void sparse_block(int plane, int bx, int by, const uint8_t* positions,
                            const float* values, int n);
};

// The zstd stage alone: the tile's run/level stream, checked against its stated size. Worth
// caching: it is what every relight of the tile parses.
std::vector<uint8_t> dct_unpack(const uint8_t* data, size_t size, int n_planes, int width,
                                int height, const std::string& where);
// The same into `out` (resized), reusing its memory and the thread's zstd context.
void dct_unpack_into(const uint8_t* data, size_t size, int n_planes, int width, int height,
                     std::vector<uint8_t>& out, const std::string& where);
// Parses an unpacked stream, calling the visitor for every block with a non-zero level.
void dct_visit_stream(const std::vector<uint8_t>& stream, int n_planes, int width, int height,
                      const DctSettings& settings, DctBlockVisitor& visitor,
                      const std::string& where);

// Bytes of an unpacked stream that each plane takes (zero for planes with step ≤ 0).
std::vector<size_t> dct_stream_plane_bytes(const std::vector<uint8_t>& stream, int n_planes,
                                           int width, int height, const DctSettings& settings,
                                           const std::string& where);

// Parses an encoded tile, calling the visitor for every block that has a non-zero level.
void dct_visit_blocks(const uint8_t* data, size_t size, int n_planes, int width, int height,
                      const DctSettings& settings, DctBlockVisitor& visitor,
                      const std::string& where);

// Decodes into [plane][y][x] floats (every plane fully written).
void dct_decode_planes(const uint8_t* data, size_t size, int n_planes, int width, int height,
                       const DctSettings& settings, float* planes, const std::string& where);

}  // namespace plenillum
