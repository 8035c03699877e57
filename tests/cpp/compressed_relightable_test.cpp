// Relighting from compressed memory: equals relighting the decoded maps, a window touches only
// its tiles and equals the crop of the full image, memory stays near the compressed size, and
// the cache respects its bound.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "relight/compressed_relightable.h"
#include "relight/relight.h"
#include "two_lights.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

CoefficientMaps test_maps(int w, int h, int lmax) {
  CoefficientMaps m(w, h, lmax);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < m.count(); ++k)
      for (int i = 0; i < w * h; ++i)
        m.map(c, k)[i] = float((1 + c) * std::sin(0.02 * i + k) / (1 + k));
  return m;
}

fs::path write_coded(const CoefficientMaps& maps, CodecKind kind, const std::string& name) {
  PifWriteOptions opt;
  opt.tile_size = 32;
  opt.codec.kind = kind;
  opt.codec.color = kind == CodecKind::raw ? ColorSpace::rgb : ColorSpace::ycocg;
  if (kind == CodecKind::dct)
    opt.codec.plane_steps = steps_for_target_psnr(3.0, 45, 3, maps.count(), opt.codec.color);
  fs::path p = fs::temp_directory_path() / ("plenillum_cr_" + std::to_string(::getpid()) + name);
  write_pif(p, maps, nlohmann::json::object(), opt);
  return p;
}

TEST(CompressedRelightable, EqualsRelightingTheDecodedMapsForEveryCodec) {
  CoefficientMaps maps = test_maps(100, 70, 3);
  auto lights = two_lights();
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct, CodecKind::vq}) {
    fs::path p = write_coded(maps, kind, to_string(kind) + ".pif");
    Image expect = relight(read_pif(p).maps, lights);
    CompressedRelightable cr(p);
    for (int threads : {1, 2}) {  // cold on one thread, then warm on two
      Image got = cr.relight(lights, {}, threads);
      ASSERT_EQ(got.pixels.size(), expect.pixels.size());
      for (size_t i = 0; i < got.pixels.size(); ++i)
        ASSERT_NEAR(got.pixels[i], expect.pixels[i], 1e-5 * (1 + std::abs(expect.pixels[i])))
            << to_string(kind) << " threads " << threads << " at " << i;
      EXPECT_EQ(cr.last_stats().tiles_touched, 4 * 3);
    }
    cr.clear_cache();  // and cold on two
    Image cold2 = cr.relight(lights, {}, 2);
    for (size_t i = 0; i < cold2.pixels.size(); ++i)
      ASSERT_NEAR(cold2.pixels[i], expect.pixels[i], 1e-5 * (1 + std::abs(expect.pixels[i])));
    fs::remove(p);
  }
}

TEST(CompressedRelightable, WindowTouchesOnlyItsTilesAndEqualsTheCrop) {
  CoefficientMaps maps = test_maps(128, 96, 2);
  fs::path p = write_coded(maps, CodecKind::dct, "window.pif");
  CompressedRelightable cr(p);
  auto lights = two_lights();
  Image full = cr.relight(lights);
  Image win = cr.relight(lights, {40, 10, 20, 30});  // inside tile columns 1, rows 0..1
  EXPECT_EQ(cr.last_stats().tiles_touched, 2);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 20; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(win.at(x, y, c), full.at(40 + x, 10 + y, c));
  EXPECT_THROW(cr.relight(lights, {120, 0, 20, 10}), Error);
  fs::remove(p);
}

TEST(CompressedRelightable, MemoryStaysNearTheCompressedSizeAndTheCacheIsBounded) {
  CoefficientMaps maps = test_maps(256, 128, 4);
  fs::path p = write_coded(maps, CodecKind::dct, "memory.pif");
  const size_t decoded = maps.data.size() * sizeof(float);
  for (size_t limit : {size_t(1000), size_t(1) << 20}) {
    CompressedRelightable cr(p, limit);
    cr.relight(two_lights());
    EXPECT_LE(cr.memory_in_use(), cr.compressed_bytes() + limit);
    EXPECT_LT(cr.memory_in_use(), decoded / 2);
    // A tile's first relight unpacks into scratch, its second caches the stream, the third hits.
    cr.relight(two_lights());
    EXPECT_EQ(cr.last_stats().cache_hits, 0);
    cr.relight(two_lights());
    if (limit > 1000) EXPECT_GT(cr.last_stats().cache_hits, 0);   // everything fits
    else EXPECT_EQ(cr.last_stats().cache_hits, 0);                // nothing fits
  }
  fs::remove(p);
}

}  // namespace
}  // namespace plenillum
