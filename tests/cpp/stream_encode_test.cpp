// The streamed encode: the incremental .pif writer gives the same bytes whatever order or
// grouping the tiles come in; the projection kernel's results do not depend on how the pixels
// are chunked (and match a double-precision sum); captures encoded under tight memory budgets
// (several strips, bands shorter than a tile) are byte-identical to the unbounded encode.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "capture/manifest.h"
#include "codec/tile_codec.h"
#include "container/pif_stream.h"
#include "encode/apply_projector.h"
#include "encode/stream_encoder.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

CoefficientMaps random_maps(int w, int h, int lmax, unsigned seed) {
  CoefficientMaps m(w, h, lmax);
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0, 1);
  for (float& v : m.data) v = d(rng);
  return m;
}

// Rows [y0, y0 + rows) and columns [x0, x0 + cols) of `maps` as maps of their own.
CoefficientMaps crop(const CoefficientMaps& maps, int x0, int y0, int cols, int rows) {
  CoefficientMaps out(cols, rows, maps.lmax, maps.channels);
  for (int c = 0; c < maps.channels; ++c)
    for (int k = 0; k < maps.count(); ++k)
      for (int y = 0; y < rows; ++y)
        std::copy_n(maps.map(c, k) + size_t(y0 + y) * maps.width + x0, cols,
                    out.map(c, k) + size_t(y) * cols);
  return out;
}

std::vector<PifWriteOptions> codec_options(int count) {
  PifWriteOptions raw;
  raw.tile_size = 8;
  PifWriteOptions dct = raw;
  dct.codec.kind = CodecKind::dct;
  dct.codec.color = ColorSpace::ycocg;
  dct.codec.plane_steps = steps_for_target_psnr(3.0, 40, 3, count, ColorSpace::ycocg);
  dct.order_energy_fraction = 0.05;
  PifWriteOptions vq = raw;
  vq.codec.kind = CodecKind::vq;
  std::vector<float> train(16 * 300);
  std::mt19937 rng(3);
  std::normal_distribution<float> d(0, 1);
  for (float& v : train) v = d(rng);
  vq.codec.codebooks.assign(3 * count, train_codebook(train.data(), 300, 16, {}));
  vq.depth.assign(21 * 19, 2.5f);
  return {raw, dct, vq};
}

TEST(PifStreamWriter, TilesInAnyOrderOrByStripGiveTheSameFile) {
  TempFolder t("order");
  const CoefficientMaps maps = random_maps(21, 19, 2, 7);  // 3 × 3 tiles of 8, ragged edges
  const nlohmann::json meta = {{"renderer", "test"}};
  for (const PifWriteOptions& o : codec_options(maps.count())) {
    SCOPED_TRACE(to_string(o.codec.kind));
    write_pif(t.path / "whole.pif", maps, meta, o);
    const std::string whole = bytes_of(t.path / "whole.pif");
    PifStreamSpec spec{maps.width, maps.height, maps.lmax, 3, meta, o, 2};
    write_pif_streamed(t.path / "strips.pif", spec, [&](PifTileSink& sink) {
      for (int y0 = 0; y0 < maps.height; y0 += 8)
        sink.add_region(crop(maps, 0, y0, maps.width, std::min(8, maps.height - y0)), 0, y0);
    });
    EXPECT_EQ(bytes_of(t.path / "strips.pif"), whole);
    std::vector<int> order = {8, 3, 0, 7, 5, 1, 4, 2, 6};
    size_t most_pending = 0;
    write_pif_streamed(t.path / "shuffled.pif", spec, [&](PifTileSink& sink) {
      for (int tile : order) {
        const int x0 = tile % 3 * 8, y0 = tile / 3 * 8;
        sink.add_region(crop(maps, x0, y0, std::min(8, 21 - x0), std::min(8, 19 - y0)), x0, y0);
        most_pending = std::max(most_pending, sink.pending_bytes());
      }
      EXPECT_EQ(sink.pending_bytes(), 0u);
    });
    EXPECT_EQ(bytes_of(t.path / "shuffled.pif"), whole);
    EXPECT_GT(most_pending, 0u);  // tile 8 came first and had to wait
  }
}

TEST(PifStreamWriter, MissingDuplicateOrMisalignedTilesAreErrorsAndLeaveNoFile) {
  TempFolder t("bad");
  const CoefficientMaps maps = random_maps(16, 16, 1, 9);
  PifStreamSpec spec{16, 16, 1, 3, nlohmann::json::object(), {}};
  spec.options.tile_size = 8;
  const fs::path out = t.path / "a.pif";
  auto error_of = [&](const std::function<void(PifTileSink&)>& produce) {
    try {
      write_pif_streamed(out, spec, produce);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of([&](PifTileSink& s) { s.add_region(crop(maps, 0, 0, 16, 8), 0, 0); })
                .find("tile 2 was never given (2 tiles not written)"),
            std::string::npos);
  EXPECT_NE(error_of([&](PifTileSink& s) {
              s.add_region(crop(maps, 0, 0, 16, 8), 0, 0);
              s.add_region(crop(maps, 8, 0, 8, 8), 8, 0);
            }).find("tile 1 was given twice"),
            std::string::npos);
  EXPECT_NE(error_of([&](PifTileSink& s) { s.add_region(crop(maps, 0, 4, 16, 8), 0, 4); })
                .find("is not a whole number of tiles"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(std::distance(fs::directory_iterator(t.path), fs::directory_iterator()), 0);
}

TEST(ApplyProjector, ResultsDoNotDependOnChunkingAndMatchADoubleSum) {
  const int K = 49, N = 37;
  const size_t m = 1000;
  Projector proj;
  proj.matrix = Eigen::MatrixXd::Random(K, N);
  std::vector<bool> keep(N + 3, true);
  keep[5] = keep[17] = keep[30] = false;  // skipped directions: dropped columns
  proj.matrix = Eigen::MatrixXd::Random(K, N + 3);
  const FloatProjector p = float_projector(proj, keep);
  ASSERT_EQ(p.cols, N);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<std::vector<float>> s(N, std::vector<float>(m));
  for (auto& row : s)
    for (float& v : row) v = u(rng);
  auto project = [&](size_t j0, size_t w, std::vector<std::vector<float>>& out) {
    std::vector<const float*> rows(N);
    std::vector<float*> dst(K);
    for (int n = 0; n < N; ++n) rows[n] = s[n].data() + j0;
    for (int k = 0; k < K; ++k) dst[k] = out[k].data() + j0;
    apply_projector(p, rows.data(), w, dst.data());
  };
  std::vector<std::vector<float>> whole(K, std::vector<float>(m)), pieces = whole;
  project(0, m, whole);
  for (size_t j0 = 0, w = 1; j0 < m; j0 += w, w = w * 3 % 71 + 1)
    project(j0, std::min(w, m - j0), pieces);
  EXPECT_EQ(pieces, whole);
  for (int k = 0; k < K; ++k)
    for (size_t j = 0; j < m; j += 37) {
      double ref = 0;
      for (int n = 0; n < N; ++n) ref += double(p.by_column[size_t(n) * K + k]) * s[n][j];
      EXPECT_NEAR(whole[k][j], ref, 1e-5 * N);
    }
}

// Every plan a shrinking budget gives, from the unbounded one down to the last that fits.
std::vector<StreamPlan> plans_down_to_the_smallest(int w, int h, int loaded, int lmax,
                                                   const CodecChoice& codec) {
  std::vector<StreamPlan> plans = {plan_stream(w, h, loaded, lmax, codec, uint64_t(w) * h * 4, 0)};
  for (uint64_t b = plans[0].bytes - 1;; b = b * 99 / 100) {
    try {
      StreamPlan p = plan_stream(w, h, loaded, lmax, codec, uint64_t(w) * h * 4, b);
      EXPECT_LE(p.bytes, b);
      if (p.strip_rows != plans.back().strip_rows || p.band_rows != plans.back().band_rows)
        plans.push_back(p);
    } catch (const Error&) {
      return plans;
    }
  }
}

// The depth and the static layer (whole-image buffers held beside the strips) count against the
// budget: the same budget gives a smaller plan when they are held, and each plan's bytes hold them.
TEST(StreamPlan, CountsTheBuffersHeldBesideIt) {
  CodecChoice codec;
  codec.tile_size = 16;
  const uint64_t depth_and_static = uint64_t(64) * 50 * 4 * 4;  // depth: 1 float, static: 3
  const StreamPlan free_plan = plan_stream(64, 50, 30, 2, codec, 0, 0);
  const StreamPlan held = plan_stream(64, 50, 30, 2, codec, depth_and_static, 0);
  EXPECT_EQ(held.bytes, free_plan.bytes + depth_and_static);
  const StreamPlan tight = plan_stream(64, 50, 30, 2, codec, depth_and_static, free_plan.bytes);
  EXPECT_LE(tight.bytes, free_plan.bytes);
  EXPECT_LT(uint64_t(tight.strip_rows) * tight.band_rows,
            uint64_t(free_plan.strip_rows) * free_plan.band_rows);
}

TEST(StreamPlan, FitsTheBudgetOrNamesTheSmallestThatWorks) {
  CodecChoice codec;
  codec.tile_size = 16;
  const auto plans = plans_down_to_the_smallest(64, 50, 30, 2, codec);
  EXPECT_EQ(plans[0].strips, 1);
  EXPECT_EQ(plans[0].band_rows, 50);
  EXPECT_EQ(plan_stream(1024, 256, 200, 6, codec, 0, 0).band_rows, 32);  // ~96 MiB of frames
  ASSERT_GE(plans.size(), 3u);
  for (const StreamPlan& p : plans) {
    EXPECT_TRUE(p.strip_rows % 16 == 0 || p.strips == 1);
    EXPECT_LE(p.band_rows, p.strip_rows);
    EXPECT_EQ(p.strips, (50 + p.strip_rows - 1) / p.strip_rows);
  }
  EXPECT_EQ(plans.back().strip_rows, 16);
  EXPECT_LT(plans.back().band_rows, 16);  // the smallest plans read less than a tile row at once
  try {
    plan_stream(8192, 4096, 200, 4, codec, 0, uint64_t(64) << 20);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot hold even one row"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("lower --tile-size"), std::string::npos);
  }
  EXPECT_EQ(parse_memory_size("512M", "b"), uint64_t(512) << 20);
  EXPECT_EQ(parse_memory_size("48k", "b"), uint64_t(48) << 10);
  EXPECT_EQ(parse_memory_size("2GB", "b"), uint64_t(2) << 30);
  EXPECT_EQ(parse_memory_size("1000", "b"), 1000u);
  EXPECT_THROW(parse_memory_size("12X", "b"), Error);
  EXPECT_THROW(parse_memory_size("M", "b"), Error);
  EXPECT_THROW(parse_memory_size("-5M", "b"), Error);
}

// A capture of 40 × 30 pixels, 4 × 8 directions (frame 3 skipped), half and float frames,
// scanline and tiled EXR, radiance varying with the light so every coefficient matters.
struct StreamCapture {
  TempFolder t{"cap"};
  Manifest manifest;
  StreamCapture() {
    manifest.width = 40;
    manifest.height = 30;
    manifest.grid = {4, 8, GridLayout::gauss_legendre};
    manifest.depth_file = "depth.exr";
    SphereGrid grid(manifest.grid);
    manifest.frames = frame_entries_for_grid(grid, manifest.world_frame);
    manifest.frames[3].skipped = true;
    manifest.frames[3].skip_reason = "probe was black";
    write_manifest(manifest, t.path);
    for (int i = 0; i < grid.size(); ++i) {
      if (i == 3) continue;
      std::vector<float> px(40 * 30 * 3);
      const Vec3 d = grid.direction(i);
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
          for (int c = 0; c < 3; ++c)
            px[(y * 40 + x) * 3 + c] = float(std::max(0.0, d.x * (x - 20) + d.y * (y - 15) + c)) *
                                       (1 + 0.1f * float((x * 7 + y * 3 + i) % 5));
      write(t.path / manifest.frames[i].file, 3, px, i % 2 ? OIIO::TypeDesc::HALF
                                                          : OIIO::TypeDesc::FLOAT, i % 3 == 0);
    }
    write(t.path / "depth.exr", 1, std::vector<float>(40 * 30, 3.f), OIIO::TypeDesc::FLOAT, false);
  }
  void write(const fs::path& path, int channels, const std::vector<float>& px, OIIO::TypeDesc type,
             bool tiled) {
    auto out = OIIO::ImageOutput::create(path.string());
    OIIO::ImageSpec spec(40, 30, channels, type);
    if (tiled) spec.tile_width = spec.tile_height = 16;
    ASSERT_TRUE(out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
  }
};

TEST(StreamEncode, TightBudgetsGiveTheSameFileAsNoBudget) {
  StreamCapture cap;
  for (const char* codec : {"raw", "dct", "vq"}) {
    SCOPED_TRACE(codec);
    StreamEncodeOptions o;
    o.fit.lmax = 3;
    o.codec.codec = codec;
    o.codec.tile_size = 8;
    const fs::path ref = cap.t.path / "ref.pif";
    StreamEncodeReport r0 = encode_capture_to_pif(cap.t.path, ref, o);
    EXPECT_EQ(r0.plan.strips, 1);
    EXPECT_EQ(r0.plan.band_rows, 30);
    EXPECT_EQ(r0.loaded, 31);
    const std::string expected = bytes_of(ref);
    const auto plans = plans_down_to_the_smallest(40, 30, 31, 3, o.codec);
    ASSERT_GE(plans.size(), 2u);
    for (size_t i : {size_t(1), plans.size() / 2, plans.size() - 1}) {
      if (i == 0) continue;
      o.memory_budget = plans[i].bytes;
      const fs::path out = cap.t.path / "streamed.pif";
      StreamEncodeReport r = encode_capture_to_pif(cap.t.path, out, o);
      EXPECT_EQ(r.plan.strip_rows, plans[i].strip_rows);
      EXPECT_EQ(r.plan.band_rows, plans[i].band_rows);
      EXPECT_EQ(r.plan.passes, r.plan.strips > 1 && std::string(codec) != "raw" ? 2 : 1);
      EXPECT_TRUE(bytes_of(out) == expected)
          << "strips " << r.plan.strips << ", band " << r.plan.band_rows;
    }
    o.memory_budget = 1000;
    EXPECT_THROW(encode_capture_to_pif(cap.t.path, cap.t.path / "none.pif", o), Error);
    EXPECT_FALSE(fs::exists(cap.t.path / "none.pif"));
  }
}

TEST(StreamEncode, BadPixelsAndFramesAreNamedAndLeaveNoFile) {
  StreamCapture cap;
  std::vector<float> px(40 * 30 * 3, 1.f);
  px[(25 * 40 + 13) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  cap.write(cap.t.path / cap.manifest.frames[6].file, 3, px, OIIO::TypeDesc::FLOAT, false);
  StreamEncodeOptions o;
  o.fit.lmax = 2;
  o.codec.tile_size = 8;
  o.memory_budget = 400 << 10;
  const fs::path out = cap.t.path / "out.pif";
  try {
    encode_capture_to_pif(cap.t.path, out, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0006.exr: pixel (x=13, y=25) channel G is NaN"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  o.allow_nonfinite = true;
  StreamEncodeReport r = encode_capture_to_pif(cap.t.path, out, o);
  EXPECT_EQ(r.nonfinite_replaced, 1u);
  cap.write(cap.t.path / cap.manifest.frames[9].file, 3, std::vector<float>(40 * 30 * 3, 1.f),
            OIIO::TypeDesc::FLOAT, false);
  auto small = OIIO::ImageOutput::create((cap.t.path / "frame_0009.exr").string());
  OIIO::ImageSpec spec(39, 30, 3, OIIO::TypeDesc::FLOAT);
  std::vector<float> px2(39 * 30 * 3, 1.f);
  ASSERT_TRUE(small->open((cap.t.path / "frame_0009.exr").string(), spec));
  ASSERT_TRUE(small->write_image(OIIO::TypeDesc::FLOAT, px2.data()));
  small->close();
  try {
    encode_capture_to_pif(cap.t.path, cap.t.path / "out2.pif", o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "frame_0009.exr: frame is 39x30 but the manifest's image size is 40x30"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(cap.t.path / "out2.pif"));
}

}  // namespace
}  // namespace plenillum
