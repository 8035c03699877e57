// Tile codecs and their header parameters (see tile_codec.h).
#include "codec/tile_codec.h"

#include <cmath>
#include <cstring>
#include <numbers>

#include "util/error.h"

namespace plenillum {

std::string to_string(CodecKind kind) {
  switch (kind) {
    case CodecKind::raw: return "raw";
    case CodecKind::dct: return "dct";
    case CodecKind::vq: return "vq";
  }
  return "?";
}

CodecKind parse_codec_kind(const std::string& name, const std::string& field) {
  for (CodecKind k : {CodecKind::raw, CodecKind::dct, CodecKind::vq})
    if (to_string(k) == name) return k;
  throw Error(field + ": unknown codec '" + name + "' (expected raw, dct or vq)");
}

nlohmann::json CodecConfig::to_json() const {
  nlohmann::json j = {{"kind", to_string(kind)}, {"color", to_string(color)}};
  if (kind == CodecKind::dct) {
    j["matrix"] = matrix == QuantMatrix::flat ? "flat" : "jpeg";
    j["plane_steps"] = plane_steps;
  }
  return j;
}

CodecConfig CodecConfig::from_json(const nlohmann::json& j, int channels, int count,
                                   const std::string& where) {
  CodecConfig c;
  c.channels = channels;
  c.count = count;
  try {
    c.kind = parse_codec_kind(j.value("kind", "raw"), where + ": codec_params.kind");
    c.color = parse_color_space(j.value("color", "rgb"), where + ": codec_params.color");
    if (c.kind == CodecKind::dct) {
      c.matrix = j.value("matrix", "flat") == "jpeg" ? QuantMatrix::jpeg : QuantMatrix::flat;
      c.plane_steps = j.at("plane_steps").get<std::vector<float>>();
      if (int(c.plane_steps.size()) != c.planes())
        throw Error(where + ": codec_params.plane_steps has " +
                    std::to_string(c.plane_steps.size()) + " entries, expected " +
                    std::to_string(c.planes()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": codec_params: " + e.what());
  }
  return c;
}

std::vector<float> steps_for_target_psnr(double peak, double target_db, int channels, int count,
                                         ColorSpace color) {
  double delta = peak * std::pow(10.0, -target_db / 20) / std::sqrt(count / (48 * std::numbers::pi));
  // A stored plane j reaches RGB channel r with gain inv(r, j), so its noise adds
  // g_j = Σ_r inv(r, j)² times to the RGB total. Equal g_j·σ_j² (the high-rate optimum) with
  // the RGB mean kept at the target gives Δ_j = Δ/√g_j.
  const Mat3& inv = inverse_matrix(color);
  std::vector<float> steps(size_t(channels) * count);
  for (int c = 0; c < channels; ++c) {
    double gain = 0;
    for (int r = 0; r < 3; ++r) gain += c < 3 ? double(inv(r, c)) * inv(r, c) : 1.0 / 3;
    for (int k = 0; k < count; ++k) steps[size_t(c) * count + k] = float(delta / std::sqrt(gain));
  }
  return steps;
}

namespace {

std::vector<uint8_t> encode_raw(const float* planes, size_t floats) {
  std::vector<uint8_t> out(floats * sizeof(float));
  std::memcpy(out.data(), planes, out.size());
  return out;
}

// VQ payload: for each stored plane, one codeword index per 4×4 block in raster order.
std::vector<uint8_t> encode_vq(const float* planes, int w, int h, int stored, const CodecConfig& cfg) {
  std::vector<uint8_t> out;
  for (int c = 0; c < cfg.channels; ++c)
    for (int k = 0; k < stored; ++k) {
      const float* plane = planes + (size_t(c) * stored + k) * w * h;
      auto blocks = plane_blocks4(plane, w, h);
      auto idx = assign_codewords(cfg.codebooks.at(size_t(c) * cfg.count + k), blocks.data(),
                                  blocks.size() / 16);
      out.insert(out.end(), idx.begin(), idx.end());
    }
  return out;
}

void decode_vq(const uint8_t* data, size_t size, int w, int h, int stored, const CodecConfig& cfg,
               float* planes, const std::string& where) {
  const int bw = (w + 3) / 4, bh = (h + 3) / 4;
  if (size != size_t(cfg.channels) * stored * bw * bh)
    throw Error(where + ": VQ payload has " + std::to_string(size) + " bytes, expected " +
                std::to_string(size_t(cfg.channels) * stored * bw * bh));
  for (int c = 0; c < cfg.channels; ++c)
    for (int k = 0; k < stored; ++k) {
      const VqCodebook& book = cfg.codebooks.at(size_t(c) * cfg.count + k);
      float* plane = planes + (size_t(c) * stored + k) * w * h;
      for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx, ++data) {
          const float* cw = book.codeword(*data);
          for (int y = 0; y < 4 && by * 4 + y < h; ++y)
            for (int x = 0; x < 4 && bx * 4 + x < w; ++x)
              plane[size_t(by * 4 + y) * w + bx * 4 + x] = cw[y * 4 + x];
        }
    }
}

}  // namespace

DctSettings dct_settings_for(const CodecConfig& cfg, int stored) {
  DctSettings s;
  s.matrix = cfg.matrix;
  s.zstd_level = cfg.zstd_level;
  for (int c = 0; c < cfg.channels; ++c)
    for (int k = 0; k < stored; ++k)
      s.plane_steps.push_back(cfg.plane_steps.at(size_t(c) * cfg.count + k));
  return s;
}

std::vector<uint8_t> encode_tile_planes(const float* planes, int w, int h, int stored,
                                        const CodecConfig& cfg) {
  const int n = cfg.channels * stored;
  switch (cfg.kind) {
    case CodecKind::raw: return encode_raw(planes, size_t(n) * w * h);
    case CodecKind::dct: return dct_encode_planes(planes, n, w, h, dct_settings_for(cfg, stored));
    case CodecKind::vq: return encode_vq(planes, w, h, stored, cfg);
  }
  throw Error("unknown codec");
}

void decode_tile_planes(const uint8_t* data, size_t size, int w, int h, int stored,
                        const CodecConfig& cfg, float* planes, const std::string& where) {
  const int n = cfg.channels * stored;
  switch (cfg.kind) {
    case CodecKind::raw:
      if (size != size_t(n) * w * h * sizeof(float))
        throw Error(where + ": raw payload has " + std::to_string(size) + " bytes, expected " +
                    std::to_string(size_t(n) * w * h * sizeof(float)));
      std::memcpy(planes, data, size);
      return;
    case CodecKind::dct:
      dct_decode_planes(data, size, n, w, h, dct_settings_for(cfg, stored), planes, where);
      return;
    case CodecKind::vq: decode_vq(data, size, w, h, stored, cfg, planes, where); return;
  }
  throw Error(where + ": unknown codec");
}

}  // namespace plenillum
