// load_capture: tiny EXR captures (with and without the unshadowed pass) written with
// OpenImageIO directly, loaded back, and every inconsistency reported with the file and the
// direction or pixel at fault.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "capture/capture_stack.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 5, kH = 4;

// The value every test frame holds at (i, x, y, c): exact in float and in half for small i.
float expected_value(int i, int x, int y, int c) {
  return i * 8.f + y * 2.f + x * 0.25f + c * 0.125f;
}

void write_exr(const fs::path& path, int w, int h, int channels, const std::vector<float>& px,
               OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT) {
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(w, h, channels, type);
  ASSERT_TRUE(out->open(path.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  ASSERT_TRUE(out->close());
}

std::vector<float> frame_pixels(int i, int w, int h, int channels) {
  std::vector<float> px(size_t(w) * h * channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        px[(size_t(y) * w + x) * channels + c] = c < 3 ? expected_value(i, x, y, c) : 1.f;
  return px;
}

// A 2x3-direction capture; frame 4 is skipped (no file), frame 1 is RGBA, frame 2 half float.
struct TinyCapture {
  fs::path dir;
  Manifest manifest;
  explicit TinyCapture(const std::string& name)
      : dir(fs::temp_directory_path() /
            ("plenillum_capture_" + name + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    manifest.width = kW;
    manifest.height = kH;
    manifest.grid = {2, 3, GridLayout::fejer};
    manifest.frames = frame_entries_for_grid(SphereGrid(manifest.grid), manifest.world_frame);
    manifest.frames[4].skipped = true;
    manifest.frames[4].skip_reason = "probe was black";
    write_manifest(manifest, dir);
    for (int i = 0; i < 6; ++i) {
      if (i == 4) continue;
      int channels = i == 1 ? 4 : 3;
      write_exr(file(i), kW, kH, channels, frame_pixels(i, kW, kH, channels),
                i == 2 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    }
  }
  ~TinyCapture() { fs::remove_all(dir); }
  fs::path file(int i) const { return dir / manifest.frames[i].file; }
};

std::string load_error(const fs::path& dir, LoadOptions options = {}) {
  try {
    load_capture(dir, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_CONTAINS(msg, text) \
  EXPECT_NE(std::string(msg).find(text), std::string::npos) << "got: " << (msg)

TEST(Capture, LoadsEveryFrameAndKeepsSkippedOnesZero) {
  TinyCapture cap("ok");
  CaptureStack s = load_capture(cap.dir);
  ASSERT_EQ(s.width, kW);
  ASSERT_EQ(s.height, kH);
  ASSERT_EQ(s.grid.size(), 6);
  ASSERT_EQ(s.samples.size(), size_t(6) * kW * kH * 3);
  for (int i = 0; i < 6; ++i)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) {
          float want = i == 4 ? 0.f : expected_value(i, x, y, c);
          ASSERT_EQ(s.frame(i)[(size_t(y) * kW + x) * 3 + c], want)
              << "frame " << i << " x " << x << " y " << y << " c " << c;
        }
  EXPECT_EQ(s.nonfinite_replaced, 0u);
  EXPECT_EQ(s.manifest.frames[4].skip_reason, "probe was black");
}

TEST(Capture, ReportsProgressAndCancels) {
  TinyCapture cap("progress");
  long last_done = -1, last_total = -1, calls = 0;
  LoadOptions opt;
  opt.progress = [&](long done, long total, const std::string&) {
    EXPECT_GE(done, last_done);
    last_done = done;
    last_total = total;
    ++calls;
    return true;
  };
  load_capture(cap.dir, opt);
  EXPECT_EQ(last_total, 5);  // the skipped frame is not read
  EXPECT_EQ(last_done, 5);
  EXPECT_GE(calls, 2);
  opt.progress = [](long, long, const std::string&) { return false; };
  EXPECT_THROW(load_capture(cap.dir, opt), Cancelled);
}

TEST(Capture, MissingFrameNamesFileAndDirection) {
  TinyCapture cap("missing");
  fs::remove(cap.file(3));
  std::string e = load_error(cap.dir);
  EXPECT_CONTAINS(e, "frame_0003.exr: missing frame for grid direction 3 (row 1, column 0");
}

TEST(Capture, WrongSizeNamesFileExpectedAndGot) {
  TinyCapture cap("size");
  write_exr(cap.file(2), kW + 1, kH, 3, frame_pixels(2, kW + 1, kH, 3));
  EXPECT_CONTAINS(load_error(cap.dir),
                  "frame_0002.exr: frame is 6x4 but the manifest's image size is 5x4");
}

TEST(Capture, TooFewChannels) {
  TinyCapture cap("channels");
  write_exr(cap.file(5), kW, kH, 2, frame_pixels(5, kW, kH, 2));
  std::string e = load_error(cap.dir);
  EXPECT_CONTAINS(e, "frame_0005.exr: has 2 channels, needs at least 3");
}

TEST(Capture, NonFinitePixelIsNamedOrReplaced) {
  TinyCapture cap("nan");
  auto px = frame_pixels(3, kW, kH, 3);
  px[(2 * kW + 3) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();  // x=3, y=2, G
  px[(0 * kW + 4) * 3 + 2] = std::numeric_limits<float>::infinity();   // x=4, y=0, B
  write_exr(cap.file(3), kW, kH, 3, px);
  std::string e = load_error(cap.dir);
  // The first bad value in scanline order is the +Inf at (4, 0).
  EXPECT_CONTAINS(e, "frame_0003.exr: pixel (x=4, y=0) channel B is +Inf");

  px[(0 * kW + 4) * 3 + 2] = 1.f;
  write_exr(cap.file(3), kW, kH, 3, px);
  EXPECT_CONTAINS(load_error(cap.dir), "frame_0003.exr: pixel (x=3, y=2) channel G is NaN");

  px[(1 * kW + 0) * 3 + 0] = -std::numeric_limits<float>::infinity();
  write_exr(cap.file(3), kW, kH, 3, px);
  LoadOptions allow;
  allow.allow_nonfinite = true;
  CaptureStack s = load_capture(cap.dir, allow);
  EXPECT_EQ(s.nonfinite_replaced, 2u);
  EXPECT_EQ(s.frame(3)[(2 * kW + 3) * 3 + 1], 0.f);
  EXPECT_EQ(s.frame(3)[(1 * kW + 0) * 3 + 0], 0.f);
  EXPECT_EQ(s.frame(3)[(2 * kW + 3) * 3 + 0], expected_value(3, 3, 2, 0));
}

TEST(Capture, TruncatedOrJunkFrameIsAnError) {
  TinyCapture cap("trunc");
  fs::resize_file(cap.file(0), fs::file_size(cap.file(0)) / 2);
  std::string e = load_error(cap.dir);
  EXPECT_CONTAINS(e, "frame_0000.exr");
  std::ofstream(cap.file(0), std::ios::trunc) << "garbage, not an EXR";
  EXPECT_CONTAINS(load_error(cap.dir), "frame_0000.exr");
}

TEST(Capture, FirstFailingFrameInGridOrderIsReported) {
  TinyCapture cap("order");
  fs::remove(cap.file(5));
  fs::remove(cap.file(1));
  EXPECT_CONTAINS(load_error(cap.dir), "frame_0001.exr: missing frame");
}

TEST(Capture, BadManifestIsReportedBeforeAnyFrame) {
  TinyCapture cap("manifest");
  std::ofstream(cap.dir / "manifest.json", std::ios::trunc) << R"({"format": "plenillum-capture",
      "version": 9})";
  EXPECT_CONTAINS(load_error(cap.dir), "manifest.json: unsupported manifest version 9");
  fs::remove(cap.dir / "manifest.json");
  EXPECT_CONTAINS(load_error(cap.dir), "manifest.json: cannot open the capture manifest");
}

// TinyCapture plus the unshadowed pass: twin i holds the values of frame i + 10; twin 2 is skipped.
struct TinyCaptureWithTwins : TinyCapture {
  explicit TinyCaptureWithTwins(const std::string& name) : TinyCapture(name) {
    add_unshadowed_entries(manifest.frames);
    manifest.frames[2].unshadowed->skipped = true;
    manifest.frames[2].unshadowed->skip_reason = "probe: black";
    write_manifest(manifest, dir);
    for (int i = 0; i < 6; ++i)
      if (i != 2) write_exr(twin(i), kW, kH, 3, frame_pixels(i + 10, kW, kH, 3));
  }
  fs::path twin(int i) const { return dir / manifest.frames[i].unshadowed->file; }
};

TEST(Capture, LoadsTheUnshadowedPassWhenAsked) {
  TinyCaptureWithTwins cap("twins");
  EXPECT_FALSE(load_capture(cap.dir).has_unshadowed());  // not asked: not read
  LoadOptions opt;
  opt.unshadowed = true;
  long last_total = 0;
  opt.progress = [&](long, long total, const std::string&) { return last_total = total, true; };
  CaptureStack s = load_capture(cap.dir, opt);
  EXPECT_EQ(last_total, 5 + 5);  // the skipped frame and the skipped twin are not read
  ASSERT_EQ(s.unshadowed.size(), s.samples.size());
  for (int i = 0; i < 6; ++i)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        for (int c = 0; c < 3; ++c) {
          size_t at = (size_t(y) * kW + x) * 3 + c;
          ASSERT_EQ(s.unshadowed_frame(i)[at], i == 2 ? 0.f : expected_value(i + 10, x, y, c));
          ASSERT_EQ(s.frame(i)[at], i == 4 ? 0.f : expected_value(i, x, y, c));
        }
  // A capture without the pass loads as before, with no unshadowed stack.
  TinyCapture plain("plain");
  EXPECT_FALSE(load_capture(plain.dir, opt).has_unshadowed());
}

TEST(Capture, UnshadowedFramesAreCheckedLikeFrames) {
  TinyCaptureWithTwins cap("twin_errors");
  LoadOptions opt;
  opt.unshadowed = true;
  fs::remove(cap.twin(3));
  EXPECT_CONTAINS(load_error(cap.dir, opt),
                  "unshadowed_0003.exr: missing unshadowed frame for grid direction 3 (row 1");
  EXPECT_EQ(load_error(cap.dir), "(no error)");  // frames alone are whole
  write_exr(cap.twin(3), kW, kH + 1, 3, frame_pixels(3, kW, kH + 1, 3));
  EXPECT_CONTAINS(load_error(cap.dir, opt),
                  "unshadowed_0003.exr: frame is 5x5 but the manifest's image size is 5x4");
  auto px = frame_pixels(13, kW, kH, 3);
  px[(1 * kW + 2) * 3 + 0] = std::numeric_limits<float>::quiet_NaN();  // x=2, y=1, R
  write_exr(cap.twin(3), kW, kH, 3, px);
  EXPECT_CONTAINS(load_error(cap.dir, opt),
                  "unshadowed_0003.exr: pixel (x=2, y=1) channel R is NaN");
  opt.allow_nonfinite = true;
  CaptureStack s = load_capture(cap.dir, opt);
  EXPECT_EQ(s.nonfinite_replaced, 1u);
  EXPECT_EQ(s.unshadowed_frame(3)[(1 * kW + 2) * 3 + 0], 0.f);
}

}  // namespace
}  // namespace plenillum
