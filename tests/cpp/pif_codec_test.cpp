// Coded .pif files: dct and vq round trips within their error bounds, the colour transform undone
// on read, per-tile adaptive order, empty tiles, and corrupt coded tiles as clean errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "container/pif.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

// Smooth maps whose energy falls with the band, like a real capture's.
CoefficientMaps smooth_maps(int w, int h, int lmax) {
  CoefficientMaps m(w, h, lmax);
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l <= lmax; ++l)
      for (int k = l * l; k <= l * l + 2 * l; ++k)
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            m.map(c, k)[y * w + x] = float((1.0 + 0.3 * c) / (1 + l * l) *
                                           std::sin(0.05 * x * (1 + k % 3) + 0.08 * y + k));
  return m;
}

double rms_error(const CoefficientMaps& a, const CoefficientMaps& b) {
  double s = 0;
  for (size_t i = 0; i < a.data.size(); ++i) s += std::pow(double(a.data[i]) - b.data[i], 2);
  return std::sqrt(s / a.data.size());
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("plenillum_codec_" + std::to_string(::getpid()) + name);
}

TEST(PifCodec, DctRoundTripMeetsItsStepsInEveryColourSpace) {
  CoefficientMaps maps = smooth_maps(100, 70, 3);
  for (ColorSpace color : {ColorSpace::rgb, ColorSpace::ycocg}) {
    PifWriteOptions opt;
    opt.tile_size = 32;
    opt.codec.kind = CodecKind::dct;
    opt.codec.color = color;
    opt.codec.plane_steps = steps_for_target_psnr(1.0, 50, 3, maps.count(), color);
    fs::path p = temp_file("dct.pif");
    PifWriteReport r = write_pif(p, maps, nlohmann::json::object(), opt);
    CoefficientMaps back = read_pif(p).maps;
    // Quantisation noise of each plane is ≤ step/√12 in RMS; RGB adds the colour gains back.
    double step = opt.codec.plane_steps[0] * (color == ColorSpace::rgb ? 1.0 : std::sqrt(3.0));
    EXPECT_LT(rms_error(maps, back), step / std::sqrt(12.0) * 1.5) << to_string(color);
    EXPECT_LT(r.bytes, maps.data.size() * sizeof(float) / 4) << to_string(color);
    fs::remove(p);
  }
}

TEST(PifCodec, VqRoundTripAndCodebookSection) {
  CoefficientMaps maps = smooth_maps(64, 48, 2);
  PifWriteOptions opt;
  opt.codec.kind = CodecKind::vq;
  fs::path p = temp_file("vq.pif");
  PifWriteReport r = write_pif(p, maps, nlohmann::json::object(), opt);
  PifReader reader(p);
  EXPECT_EQ(reader.codec().codebooks.size(), size_t(3 * maps.count()));
  CoefficientMaps back = reader.read_all();
  double signal = 0;
  for (float v : maps.data) signal += double(v) * v;
  signal = std::sqrt(signal / maps.data.size());
  EXPECT_LT(rms_error(maps, back), 0.2 * signal);
  // One byte per 4×4 block and plane, plus the codebooks.
  EXPECT_LT(r.bytes, 3u * maps.count() * (64 * 48 / 16 + 256 * 16 * 4) + 4096);
  fs::remove(p);
}

TEST(PifCodec, AdaptiveOrderDropsOnlyNegligibleBandsAndEmptyTilesCostNothing) {
  CoefficientMaps maps = smooth_maps(64, 64, 4);
  // The right half responds to light only through its DC term, and a corner is black.
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < maps.count(); ++k)
      for (int y = 0; y < 64; ++y)
        for (int x = 32; x < 64; ++x)
          if (k > 0 || y >= 32) maps.map(c, k)[y * 64 + x] = 0.f;
  PifWriteOptions opt;
  opt.tile_size = 32;
  opt.order_energy_fraction = 1e-6;
  fs::path p = temp_file("adaptive.pif");
  PifWriteReport r = write_pif(p, maps, nlohmann::json::object(), opt);
  EXPECT_EQ(r.tiles, 4);
  EXPECT_EQ(r.reduced_order_tiles, 2);  // both right-hand tiles
  EXPECT_EQ(r.empty_tiles, 1);          // the black corner
  EXPECT_EQ(read_pif(p).maps.data, maps.data);  // raw: nothing that was stored was changed
  fs::remove(p);
}

TEST(PifCodec, CorruptCodedTilesAreCleanErrors) {
  CoefficientMaps maps = smooth_maps(40, 40, 2);
  PifWriteOptions opt;
  opt.tile_size = 16;
  opt.codec.kind = CodecKind::dct;
  opt.codec.plane_steps = steps_for_target_psnr(1.0, 40, 3, maps.count(), ColorSpace::rgb);
  fs::path p = temp_file("corrupt.pif");
  write_pif(p, maps, nlohmann::json::object(), opt);
  std::vector<uint8_t> good;
  {
    std::ifstream in(p, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  PifReader reader(p);
  const uint64_t start = reader.index()[0].offset;
  int errors = 0;
  for (uint64_t at = start; at < good.size(); at += 7) {
    auto bad = good;
    bad[at] ^= 0x5a;
    { std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bad.data()), bad.size()); }
    try {
      read_pif(p);
    } catch (const Error& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(errors, int((good.size() - start + 6) / 7));
  fs::remove(p);
}

}  // namespace
}  // namespace plenillum

namespace plenillum {
namespace {

TEST(PifCodec, ContentsAccountForEveryPayloadByte) {
  CoefficientMaps maps = smooth_maps(70, 40, 3);
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct}) {
    PifWriteOptions opt;
    opt.tile_size = 32;
    opt.codec.kind = kind;
    if (kind == CodecKind::dct)
      opt.codec.plane_steps = steps_for_target_psnr(1.0, 45, 3, maps.count(), ColorSpace::rgb);
    fs::path p = temp_file("contents.pif");
    write_pif(p, maps, nlohmann::json::object(), opt);
    PifReader reader(p);
    nlohmann::json c = describe_pif_contents(reader);
    double bands = 0, channels = 0, body = 0;
    for (double b : c["bytes_by_band"]) bands += b;
    for (double b : c["bytes_by_channel"]) channels += b;
    for (int t = 0; t < reader.tile_count(); ++t) body += double(reader.index()[t].size) - 8;
    EXPECT_NEAR(bands, body, 1e-6 * body) << to_string(kind);
    EXPECT_NEAR(channels, body, 1e-6 * body) << to_string(kind);
    // Smooth maps whose energy falls with l: the DC band is not the costliest to code.
    if (kind == CodecKind::raw) EXPECT_NEAR(c["bytes_by_band"][1].get<double>(), 3 * c["bytes_by_band"][0].get<double>(), 1e-6 * body);
    fs::remove(p);
  }
}

}  // namespace
}  // namespace plenillum
