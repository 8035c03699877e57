// Tile codecs: how one tile's coefficient planes ([plane][y][x], plane = channel·K + k, in the
// stored colour space) become bytes and back. The container frames each payload with its own
// tile header (codec id, stored coefficient count) and checksum; this layer only codes planes.
//   raw: float32 as they are;
//   dct: 8×8 block DCT, quantised, run/level varints, zstd (dct_codec.h);
//   vq:  one byte per 4×4 block per plane, indexing that plane's codebook (vq_codebook.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "codec/color_transform.h"
#include "codec/dct_codec.h"
#include "codec/vq_codebook.h"

namespace plenillum {

enum class CodecKind : uint32_t { raw = 0, dct = 1, vq = 2 };
std::string to_string(CodecKind kind);
CodecKind parse_codec_kind(const std::string& name, const std::string& field);

struct CodecConfig {
  CodecKind kind = CodecKind::raw;
  ColorSpace color = ColorSpace::rgb;
  QuantMatrix matrix = QuantMatrix::flat;
  int zstd_level = 6;
  int channels = 3, count = 1;     // planes = channels × count (the file's full order)
  std::vector<float> plane_steps;  // dct: step of each plane (≤ 0: stored as zero)
  std::vector<VqCodebook> codebooks;  // vq: one per plane

  int planes() const { return channels * count; }
  // Everything but the codebooks, for the .pif header's codec_params.
  nlohmann::json to_json() const;
  static CodecConfig from_json(const nlohmann::json& j, int channels, int count,
                               const std::string& where);
};

// Plane steps for a target quantisation-noise PSNR (dB, relative to `peak`) of an image relit by
// one unit light: with uniform steps Δ the relit noise is Δ·√(K/(48π)) (addition theorem), and
// each stored colour plane's step is scaled so every RGB channel gets the same noise.
std::vector<float> steps_for_target_psnr(double peak, double target_db, int channels, int count,
                                         ColorSpace color);

// The DCT settings of a tile that stores `stored` coefficients per channel: the matrix, and
// the steps of its planes [c][k < stored] picked out of the file's full plane list.
DctSettings dct_settings_for(const CodecConfig& config, int stored);

// planes_in: `stored` coefficients per channel ([c][k<stored][y][x]) of a width × height tile.
std::vector<uint8_t> encode_tile_planes(const float* planes_in, int width, int height, int stored,
                                        const CodecConfig& config);
// Decodes into planes_out ([c][k<stored][y][x]), every value written.
void decode_tile_planes(const uint8_t* data, size_t size, int width, int height, int stored,
                        const CodecConfig& config, float* planes_out, const std::string& where);

}  // namespace plenillum
