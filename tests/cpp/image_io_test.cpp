// image_io: EXR through OpenEXR and other formats through the OpenImageIO module, checked against
// OpenImageIO read or written directly (an independent implementation).
#include "image/image_io.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "error_text.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

struct ScratchDir {
  fs::path path;
  explicit ScratchDir(const std::string& name)
      : path(fs::temp_directory_path() / ("plenillum_imgio_" + name + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDir() { fs::remove_all(path); }
};

Image ramp(int w, int h, int c) {
  Image im(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) im.at(x, y, k) = 0.1f * x - 0.37f * y + 1.5f * k + 0.001f;
  return im;
}

TEST(ImageIo, FloatExrRoundTripIsBitExact) {
  ScratchDir dir("float");
  Image im = ramp(7, 5, 3);
  write_image(dir.path / "a.exr", im);
  Image back = read_image(dir.path / "a.exr");
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  ASSERT_EQ(back.channels, 3);
  EXPECT_EQ(back.pixels, im.pixels);
  ImageSpecInfo spec = read_image_spec(dir.path / "a.exr");
  EXPECT_EQ(spec.format, "openexr");
  EXPECT_EQ(spec.channels, 3);
}

TEST(ImageIo, HalfExrKeepsHalfPrecision) {
  ScratchDir dir("half");
  Image im = ramp(4, 3, 3);
  write_image(dir.path / "h.exr", im, ExrPixelType::half);
  auto in = OIIO::ImageInput::open((dir.path / "h.exr").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::HALF);
  Image back = read_image(dir.path / "h.exr");
  for (size_t i = 0; i < im.pixels.size(); ++i)
    EXPECT_NEAR(back.pixels[i], im.pixels[i], std::abs(im.pixels[i]) * 1e-3 + 1e-6);
}

// EXR is read with OpenEXR; OpenImageIO, an independent reader, writes the files: tiled, half,
// with an offset data window and extra channels, which must come back in OpenImageIO's channel
// order (R, G, B, A first, whatever the file's alphabetical order), row band by row band.
TEST(ImageIo, ExrWrittenByOpenImageIoReadsBackTiledHalfAndOffset) {
  ScratchDir dir("oiio");
  const int w = 21, h = 13;
  OIIO::ImageSpec spec(w, h, 5, OIIO::TypeDesc::HALF);
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.x = 3;
  spec.y = -2;
  spec.tile_width = spec.tile_height = 8;
  std::vector<float> px(size_t(w) * h * 5);
  for (size_t i = 0; i < px.size(); ++i) px[i] = float(int(i % 977)) / 8;  // exact in half
  auto out = OIIO::ImageOutput::create((dir.path / "t.exr").string());
  ASSERT_TRUE(out && out->open((dir.path / "t.exr").string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  ASSERT_TRUE(out->close());
  Image all = read_image(dir.path / "t.exr");
  ASSERT_EQ(all.width, w);
  ASSERT_EQ(all.height, h);
  ASSERT_EQ(all.channels, 5);
  EXPECT_EQ(all.pixels, px);
  std::vector<float> rows(size_t(3) * w * 3);  // 3 rows of RGB
  read_image_rows(dir.path / "t.exr", 7, 10, 3, rows.data());
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(rows[(size_t(y) * w + x) * 3 + c], px[(size_t(y + 7) * w + x) * 5 + c]);
}

TEST(ImageIo, RgbFromRgbaAndRefusesTooFewChannels) {
  ScratchDir dir("chan");
  Image rgba = ramp(3, 2, 4);
  write_image(dir.path / "rgba.exr", rgba);
  Image rgb = read_image_channels(dir.path / "rgba.exr", 3);
  ASSERT_EQ(rgb.channels, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(rgb.at(x, y, c), rgba.at(x, y, c));
  write_image(dir.path / "grey.exr", ramp(3, 2, 1));
  std::string e = error_of([&] { read_image_channels(dir.path / "grey.exr", 3); });
  EXPECT_NE(e.find("grey.exr"), std::string::npos) << e;
  EXPECT_NE(e.find("has 1 channel, needs at least 3"), std::string::npos) << e;
}

TEST(ImageIo, PngIsAnSrgbViewOfLinearValuesClamped) {
  ScratchDir dir("png");
  Image im(4, 1, 3);
  float values[4] = {0.5f, 0.0f, 2.0f, -1.0f};
  for (int x = 0; x < 4; ++x)
    for (int c = 0; c < 3; ++c) im.at(x, 0, c) = values[x];
  write_image(dir.path / "v.png", im);
  auto in = OIIO::ImageInput::open((dir.path / "v.png").string());
  ASSERT_TRUE(in);
  std::vector<uint8_t> bytes(12);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, bytes.data()));
  // sRGB(0.5) = 1.055·0.5^(1/2.4) − 0.055 = 0.735357 → 187.5 → 188.
  EXPECT_EQ(bytes[0], 188);
  EXPECT_EQ(bytes[3], 0);
  EXPECT_EQ(bytes[6], 255);
  EXPECT_EQ(bytes[9], 0);
  // Reading an sRGB PNG gives linear values back, within 8-bit quantisation.
  Image back = read_image(dir.path / "v.png");
  EXPECT_NEAR(back.at(0, 0, 0), 0.5f, 3e-3f);
  EXPECT_EQ(back.at(2, 0, 1), 1.0f);
}

TEST(ImageIo, SrgbTransferMatchesClosedForm) {
  EXPECT_NEAR(linear_to_srgb(0.5f), 1.055 * std::pow(0.5, 1 / 2.4) - 0.055, 1e-6);
  EXPECT_NEAR(linear_to_srgb(0.002f), 12.92 * 0.002, 1e-7);
  EXPECT_EQ(linear_to_srgb(7.f), 1.f);
  EXPECT_EQ(linear_to_srgb(-7.f), 0.f);
  EXPECT_EQ(linear_to_srgb(NAN), 0.f);
  for (float v : {0.001f, 0.2f, 0.9f}) EXPECT_NEAR(srgb_to_linear(linear_to_srgb(v)), v, 1e-6);
}

TEST(ImageIo, JpegWritesRgb) {
  ScratchDir dir("jpg");
  write_image(dir.path / "v.jpg", ramp(8, 8, 4));
  EXPECT_EQ(read_image_spec(dir.path / "v.jpg").channels, 3);
}

TEST(ImageIo, ErrorsNameTheFile) {
  ScratchDir dir("err");
  std::string e = error_of([&] { read_image(dir.path / "nothere.exr"); });
  EXPECT_NE(e.find("nothere.exr: no such file"), std::string::npos) << e;

  std::ofstream(dir.path / "junk.exr") << "this is not an image at all";
  e = error_of([&] { read_image(dir.path / "junk.exr"); });
  EXPECT_NE(e.find("junk.exr"), std::string::npos) << e;

  write_image(dir.path / "full.exr", ramp(64, 64, 3));
  fs::resize_file(dir.path / "full.exr", fs::file_size(dir.path / "full.exr") / 2);
  e = error_of([&] { read_image(dir.path / "full.exr"); });
  EXPECT_NE(e.find("full.exr"), std::string::npos) << e;

  e = error_of([&] { write_image(dir.path / "x.bmpx", ramp(2, 2, 3)); });
  EXPECT_NE(e.find("unsupported image extension"), std::string::npos) << e;
}

TEST(ImageIo, WriteLeavesNoTemporaryBehind) {
  ScratchDir dir("atomic");
  write_image(dir.path / "out.exr", ramp(3, 3, 3));
  write_image(dir.path / "out.png", ramp(3, 3, 3));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 2);
}

}  // namespace
}  // namespace plenillum
