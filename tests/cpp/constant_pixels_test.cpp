// Constant pixels (docs/format.md §2.4): pixels whose radiance does not change with the light
// are found, counted, stored as their constant and decoded with exactly zero k ≥ 1 coefficients
// by every codec; a pixel with small but real light dependence is left alone; relighting from
// compressed memory honours the mask; corrupt masks are clean Errors.
#include "container/constant_pixels.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <fstream>

#include "container/pif_format.h"
#include "relight/compressed_relightable.h"
#include "relight/relight.h"
#include "pif_bytes.h"
#include "two_lights.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kW = 40, kH = 24, kLmax = 2, kTile = 16;

// Constant: the band x < 20 (tile column 0 wholly, column 1 in part) and pixel (30, 5), whose
// k ≥ 1 coefficients are zero; "noise" pixel (33, 9) has k ≥ 1 energy 1e-9 of its k = 0 energy
// (constant too); "weak" pixel (35, 20) has 1e-4, a real light dependence of 1% (not constant).
bool is_constant_pixel(int x, int y) { return x < 20 || (x == 30 && y == 5) || (x == 33 && y == 9); }
int expected_constant() { return 20 * kH + 2; }

CoefficientMaps test_maps() {
  CoefficientMaps m(kW, kH, kLmax);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < m.count(); ++k)
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          float v = k == 0 ? 1.0f + 0.3f * c + 0.2f * std::sin(0.3f * x + 0.2f * y)
                           : 0.4f * std::sin(0.7f * x + 1.3f * k + c) * std::cos(0.45f * y);
          if (k > 0 && is_constant_pixel(x, y)) v = 0;
          m.map(c, k)[y * kW + x] = v;
        }
  auto set_ratio = [&](int x, int y, double ratio) {  // Σ_{c,k≥1} c_k² = ratio · Σ_c c_0²
    double e0 = 0;
    for (int c = 0; c < 3; ++c) e0 += std::pow(m.map(c, 0)[y * kW + x], 2);
    const float v = float(std::sqrt(ratio * e0 / (3.0 * (m.count() - 1))));
    for (int c = 0; c < 3; ++c)
      for (int k = 1; k < m.count(); ++k) m.map(c, k)[y * kW + x] = (k % 2 ? v : -v);
  };
  set_ratio(33, 9, 1e-9);
  set_ratio(35, 20, 1e-4);
  return m;
}

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("plenillum_const_" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() { fs::remove_all(dir); }
};

PifWriteOptions options(CodecKind kind, double fraction, int count) {
  PifWriteOptions o;
  o.tile_size = kTile;
  o.codec.kind = kind;
  o.codec.color = kind == CodecKind::raw ? ColorSpace::rgb : ColorSpace::ycocg;
  if (kind == CodecKind::dct) o.codec.plane_steps = steps_for_target_psnr(2.0, 50, 3, count, o.codec.color);
  o.constant_fraction = fraction;
  return o;
}

TEST(ConstantPixels, DetectionFollowsTheEnergyFraction) {
  CoefficientMaps maps = test_maps();
  auto flags = constant_pixel_flags(maps, kDefaultConstantFraction);
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      EXPECT_EQ(flags[y * kW + x], is_constant_pixel(x, y) ? 1 : 0) << x << "," << y;
      n += flags[y * kW + x];
    }
  EXPECT_EQ(n, expected_constant());
  // A threshold above the weak pixel's 1e-4 takes it too; 0 takes nothing.
  EXPECT_EQ(constant_pixel_flags(maps, 1e-3)[20 * kW + 35], 1);
  for (uint8_t f : constant_pixel_flags(maps, 0)) ASSERT_EQ(f, 0);
}

TEST(ConstantPixels, EveryCodecStoresThemExactlyAndCountsThem) {
  Scratch s;
  CoefficientMaps maps = test_maps();
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct, CodecKind::vq}) {
    SCOPED_TRACE(to_string(kind));
    fs::path on = s.dir / "on.pif", off = s.dir / "off.pif";
    PifWriteReport r_on = write_pif(on, maps, json::object(), options(kind, 1e-6, maps.count()));
    PifWriteReport r_off = write_pif(off, maps, json::object(), options(kind, 0, maps.count()));
    EXPECT_EQ(r_on.constant_pixels, uint64_t(expected_constant()));
    EXPECT_EQ(r_off.constant_pixels, 0u);
    // Raw and vq bodies leave out what the mask makes redundant; a dct body already codes the
    // zeros for almost nothing, so there the masks (and the header's count) are a small cost.
    if (kind == CodecKind::dct) EXPECT_LE(r_on.bytes, r_off.bytes * 1.03);
    else EXPECT_LT(r_on.bytes, r_off.bytes);
    PifReader reader(on);
    EXPECT_EQ(count_constant_pixels(reader), uint64_t(expected_constant()));
    EXPECT_EQ(describe_pif(reader)["constant_threshold"], 1e-6);
    json contents = describe_pif_contents(reader);
    // Tile column 0 is wholly constant (stored as k = 0 only, no mask); the masks of the others
    // hold the remaining 4·24 + 2 pixels.
    EXPECT_EQ(contents["constant_masks"]["pixels"], 4 * kH + 2);
    EXPECT_EQ(contents["stored_coefficients"]["min"], 1);
    CoefficientMaps got = read_pif(on).maps;
    CoefficientMaps got_off = read_pif(off).maps;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < maps.count(); ++k)
        for (int y = 0; y < kH; ++y)
          for (int x = 0; x < kW; ++x) {
            const float v = got.map(c, k)[y * kW + x], want = maps.map(c, k)[y * kW + x];
            if (k > 0 && is_constant_pixel(x, y)) ASSERT_EQ(v, 0.f) << c << " " << k << " " << x << "," << y;
            if (kind == CodecKind::raw) {
              if (!(k > 0 && is_constant_pixel(x, y))) ASSERT_EQ(v, want) << x << "," << y;
              ASSERT_EQ(got_off.map(c, k)[y * kW + x], want);  // off: bit-exact, noise and all
            }
          }
    // The weak pixel keeps its light dependence.
    if (kind == CodecKind::raw) EXPECT_NE(got.map(0, 1)[20 * kW + 35], 0.f);
    // Relit under two different lights, a constant pixel is the same multiple of its k = 0 term.
    const ChannelWeights w = fold_directional_lights(two_lights(), kLmax);
    Image img = relight(got, two_lights());
    for (int y = 0; y < kH; y += 5)
      for (int x = 0; x < 20; x += 3)
        for (int c = 0; c < 3; ++c)
          ASSERT_FLOAT_EQ(img.at(x, y, c), w.w[c][0] * got.map(c, 0)[y * kW + x]);
  }
}

TEST(ConstantPixels, CompressedRelightHonoursTheMaskOnTwoThreads) {
  Scratch s;
  CoefficientMaps maps = test_maps();
  auto lights = two_lights();
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct, CodecKind::vq}) {
    fs::path p = s.dir / ("cr_" + to_string(kind) + ".pif");
    write_pif(p, maps, json::object(), options(kind, 1e-6, maps.count()));
    Image expect = relight(read_pif(p).maps, lights);
    CompressedRelightable cr(p);
    for (int threads : {1, 2}) {
      Image got = cr.relight(lights, {}, threads);
      for (size_t i = 0; i < got.pixels.size(); ++i)
        ASSERT_NEAR(got.pixels[i], expect.pixels[i], 1e-5 * (1 + std::abs(expect.pixels[i])))
            << to_string(kind) << " threads " << threads << " at " << i;
    }
  }
}

// The file's bytes, and where tile t's payload and index entry are.
struct FileBytes {
  std::vector<uint8_t> b;
  size_t index_at = 0;
  explicit FileBytes(const fs::path& p) : b(file_bytes(p)) {
    index_at = 20 + pif::get_u32(b.data() + 12);
  }
  size_t entry(int t) const { return index_at + 8 + 24 * size_t(t); }
  size_t offset(int t) const { return pif::get_u64(b.data() + entry(t)); }
  size_t size(int t) const { return pif::get_u64(b.data() + entry(t) + 8); }
  void set_u32(size_t at, uint32_t v) { plenillum::set_u32(b, at, v); }
  // Recomputes tile t's checksum and the index's, so the parsers behind them see the change.
  void reseal(int t) {
    set_u32(entry(t) + 16, pif::crc32_of(b.data() + offset(t), size(t)));
    const uint64_t count = pif::get_u64(b.data() + index_at);
    const size_t n = 8 + 24 * count;
    set_u32(index_at + n, pif::crc32_of(b.data() + index_at, n));
  }
  void write(const fs::path& p) const { put_bytes(p, b); }
};


TEST(ConstantPixels, CorruptMasksAreCleanErrors) {
  Scratch s;
  fs::path good = s.dir / "good.pif", bad = s.dir / "bad.pif";
  CoefficientMaps maps = test_maps();
  write_pif(good, maps, json::object(), options(CodecKind::raw, 1e-6, maps.count()));
  FileBytes f(good);
  const int t = 1;  // tile column 1 of row 0: partly constant, so it has a mask
  const size_t at = f.offset(t);
  ASSERT_EQ(pif::get_u32(f.b.data() + at) >> 8, kTileFlagConstantMask);
  const uint32_t count = pif::get_u32(f.b.data() + at + 8);
  ASSERT_EQ(count, 4u * kTile + 1);  // x = 16..19, and (30, 5)
  auto corrupt = [&](size_t offset, uint32_t value, const std::string& message) {
    FileBytes c = f;
    c.set_u32(at + offset, value);
    c.reseal(t);
    c.write(bad);
    std::string e = read_error(bad);
    EXPECT_NE(e.find("tile 1 of " + bad.string() + ": constant-pixel mask: " + message),
              std::string::npos) << e;
  };
  corrupt(8, count + 1, "has 65 bits set but counts 66");
  corrupt(8, 0, "counts 0 constant pixels in a tile of 256");
  corrupt(12, 7, "unknown encoding 7");
  corrupt(16, 1u << 30, "claims 1073741824 bytes");
  // A mask bit flipped inside the zstd or raw bits: either the mask's own checks or the body's
  // size against the mask catch it; never a crash or a silent wrong decode.
  FileBytes c = f;
  c.b[at + 20] ^= 0x10;
  c.reseal(t);
  c.write(bad);
  EXPECT_NE(read_error(bad).find("tile 1 of " + bad.string()), std::string::npos)
      << read_error(bad);
  // A mask flag on a tile that stores one coefficient.
  FileBytes one = f;
  one.set_u32(f.offset(0), uint32_t(CodecKind::raw) | kTileFlagConstantMask << 8);
  one.reseal(0);
  one.write(bad);
  EXPECT_NE(read_error(bad).find("a constant-pixel mask in a tile that stores 1 coefficients"),
            std::string::npos) << read_error(bad);
}

}  // namespace
}  // namespace plenillum
