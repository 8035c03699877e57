// Numerical stress: radiance over twelve decades in one capture, denormals, an all-denormal
// capture, isolated fireflies. The fit keeps each pixel's relative error at float precision;
// every codec decodes finite values within its documented bound (raw: exact; dct: noise relative
// to the capture's peak; vq: bounded by the peak); no NaN/Inf reaches the maps or a relit image.
// Expected values are closed forms: the band-limited test function evaluated directly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "capture/capture_stack.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "encode/write_options.h"
#include "relight/relight.h"
#include "sh/basis.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

// A band-limited (l ≤ 2), positive function of the direction: 1 + 0.5·y + 0.3·x·z.
double shape(const Vec3& v) { return 1 + 0.5 * v.y + 0.3 * v.x * v.z; }
constexpr double kColour[3] = {1.0, 0.5, 0.25};

// An in-memory capture: sample(pixel, channel, direction) for every direction of an 8×16 grid.
CaptureStack make_stack(int w, int h, const std::function<float(int, int, int, const Vec3&)>& f) {
  CaptureStack s;
  s.manifest.width = w;
  s.manifest.height = h;
  s.manifest.grid = GridSpec{8, 16, GridLayout::gauss_legendre};
  s.grid = SphereGrid(s.manifest.grid);
  s.width = w;
  s.height = h;
  s.samples.assign(size_t(s.grid.size()) * s.frame_floats(), 0.f);
  for (int i = 0; i < s.grid.size(); ++i)
    for (int p = 0; p < w * h; ++p)
      for (int c = 0; c < 3; ++c) s.frame(i)[p * 3 + c] = f(p, c, i, s.grid.direction(i));
  return s;
}

// Pixel p's scale: log-spaced from 1e-6 (first pixel) to 1e6 (last).
double decade_scale(int p, int pixels) { return std::pow(10.0, -6 + 12.0 * p / (pixels - 1)); }

double evaluate(const CoefficientMaps& m, int c, int p, const Vec3& v) {
  std::vector<double> y = sh_eval(m.lmax, std::acos(std::clamp(v.y, -1.0, 1.0)),
                                  std::atan2(v.z, v.x));
  double sum = 0;
  for (int k = 0; k < m.count(); ++k) sum += y[k] * m.map(c, k)[p];
  return sum;
}

bool all_finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

const Vec3 kProbes[] = {{0, 1, 0}, {0, -1, 0}, {0.6, 0.48, 0.64}, {-0.8, 0.0, 0.6},
                        {0.36, -0.48, -0.8}};

CoefficientMaps fit(const CaptureStack& s, int lmax) {
  return project_capture(s, make_projector(s.grid, FitOptions{lmax}));
}

CoefficientMaps coded(const CoefficientMaps& maps, const CaptureStack& s, const std::string& codec,
                      const std::string& name) {
  CodecChoice choice;
  choice.codec = codec;
  choice.tile_size = 16;
  fs::path p = fs::temp_directory_path() /
               ("plenillum_stress_" + std::to_string(::getpid()) + "_" + name + ".pif");
  write_pif(p, maps, nlohmann::json::object(),
            pif_write_options(choice, maps.count(), capture_peak(s)));
  CoefficientMaps back = read_pif(p).maps;
  fs::remove(p);
  return back;
}

double max_abs(const CoefficientMaps& m) {
  double most = 0;
  for (float v : m.data) most = std::max(most, double(std::fabs(v)));
  return most;
}

TEST(Stress, TwelveDecadesInOneCaptureKeepEachPixelsRelativeError) {
  const int w = 32, h = 16, pixels = w * h;
  CaptureStack s = make_stack(w, h, [&](int p, int c, int, const Vec3& v) {
    return float(decade_scale(p, pixels) * kColour[c] * shape(v));
  });
  CoefficientMaps maps = fit(s, 2);
  ASSERT_TRUE(all_finite(maps.data));
  double worst = 0;
  for (int p = 0; p < pixels; ++p)
    for (int c = 0; c < 3; ++c)
      for (const Vec3& v : kProbes) {
        double truth = decade_scale(p, pixels) * kColour[c] * shape(v);
        worst = std::max(worst, std::fabs(evaluate(maps, c, p, v) - truth) / truth);
      }
  EXPECT_LT(worst, 1e-5) << "worst relative error of the fit over 1e-6..1e6";

  // raw stores the fit bit for bit, at every scale.
  CoefficientMaps raw = coded(maps, s, "raw", "decades_raw");
  EXPECT_EQ(raw.data, maps.data);

  // dct: quantisation noise is set against the capture's peak (docs: --quality), so the error of
  // every coefficient is bounded relative to the peak, dim pixels included; never amplified.
  const double peak = max_abs(maps);
  for (const char* codec : {"dct", "vq"}) {
    CoefficientMaps back = coded(maps, s, codec, std::string("decades_") + codec);
    ASSERT_TRUE(all_finite(back.data)) << codec;
    double err = 0;
    for (size_t i = 0; i < maps.data.size(); ++i)
      err = std::max(err, double(std::fabs(back.data[i] - maps.data[i])));
    // dct at the default 50 dB: the worst coefficient is a few noise steps, ≪ 1 % of the peak;
    // vq: a codeword is a mean of trained blocks, so it never leaves the data's range.
    EXPECT_LT(err / peak, std::string(codec) == "dct" ? 1e-2 : 1.0) << codec;
    EXPECT_LE(max_abs(back), 1.01 * peak) << codec;
  }
}

TEST(Stress, DenormalsAndZerosStayFiniteAndExactThroughEveryCodec) {
  const int w = 16, h = 8;
  const float values[] = {0.f, -0.f, FLT_TRUE_MIN, 1e-40f, FLT_MIN, 1e-30f, 1.f, 3e38f / 16};
  CaptureStack s = make_stack(w, h, [&](int p, int c, int, const Vec3& v) {
    return float(values[p % 8] * shape(v) / 2);
  });
  CoefficientMaps maps = fit(s, 2);
  ASSERT_TRUE(all_finite(maps.data));
  for (int p = 0; p < w * h; ++p)
    for (const Vec3& v : kProbes) {
      double truth = double(values[p % 8]) * shape(v) / 2;
      // A denormal has at most 23 significant bits and as few as 1: its error is absolute.
      EXPECT_NEAR(evaluate(maps, 0, p, v), truth, 1e-5 * truth + 1e-44) << "pixel " << p;
    }
  EXPECT_EQ(coded(maps, s, "raw", "denormal_raw").data, maps.data);
  for (const char* codec : {"dct", "vq"})
    EXPECT_TRUE(all_finite(coded(maps, s, codec, std::string("denormal_") + codec).data)) << codec;
}

TEST(Stress, AnAllDenormalCaptureCodesToFiniteValues) {
  // The dct steps scale with the peak: a peak of 1e-40 must not make a step of 0 or 1/step Inf.
  CaptureStack s = make_stack(16, 16, [](int p, int, int, const Vec3& v) {
    return float(1e-40 * (1 + p % 5) * shape(v));
  });
  CoefficientMaps maps = fit(s, 2);
  ASSERT_TRUE(all_finite(maps.data));
  for (const char* codec : {"raw", "dct", "vq"}) {
    CoefficientMaps back = coded(maps, s, codec, std::string("all_denormal_") + codec);
    ASSERT_TRUE(all_finite(back.data)) << codec;
    EXPECT_LE(max_abs(back), 2 * max_abs(maps) + 1e-44) << codec;
  }
  s = make_stack(16, 16, [](int, int, int, const Vec3&) { return 0.f; });
  maps = fit(s, 2);
  for (const char* codec : {"raw", "dct", "vq"})
    EXPECT_EQ(max_abs(coded(maps, s, codec, std::string("black_") + codec)), 0.0) << codec;
}

TEST(Stress, AnIsolatedFireflyStaysInItsPixelAndEveryOutputIsFinite) {
  const int w = 32, h = 32, firefly_pixel = 17 * w + 9, firefly_dir = 37;
  auto background = [](int p, int c, const Vec3& v) {
    return float((0.5 + 0.01 * (p % 7)) * kColour[c] * shape(v));
  };
  CaptureStack clean = make_stack(w, h, [&](int p, int c, int, const Vec3& v) {
    return background(p, c, v);
  });
  CaptureStack s = make_stack(w, h, [&](int p, int c, int i, const Vec3& v) {
    return p == firefly_pixel && i == firefly_dir ? 1e6f : background(p, c, v);
  });
  CoefficientMaps base = fit(clean, 4), maps = fit(s, 4);
  ASSERT_TRUE(all_finite(maps.data));
  // Each pixel is its own column of one matrix product: no other pixel moves by a single bit.
  size_t changed = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < maps.count(); ++k)
      for (int p = 0; p < w * h; ++p)
        if (p != firefly_pixel && maps.map(c, k)[p] != base.map(c, k)[p]) ++changed;
  EXPECT_EQ(changed, 0u);
  // The firefly's own coefficients are its quadrature weight × Y_k(its direction) × 1e6: bounded.
  const double weight = s.grid.weight(firefly_dir);
  std::vector<double> y = sh_eval(4, s.grid.theta(firefly_dir / 16), s.grid.phi(firefly_dir % 16));
  for (int k = 0; k < maps.count(); ++k)
    EXPECT_NEAR(maps.map(0, k)[firefly_pixel] - base.map(0, k)[firefly_pixel],
                weight * y[k] * (1e6 - background(firefly_pixel, 0, s.grid.direction(firefly_dir))),
                1e6 * 1e-5);

  // Every codec and the relit image stay finite, and the relit images match the clean ones at
  // every other pixel. dct's step follows the capture's peak, which ignores the firefly
  // (sample_peak.h): with the brightest sample as the peak, the step was ~1e6·10^(-50/20) and
  // every other pixel's relative error ~1 (~1e4 inside the firefly's tile, from its ringing).
  std::vector<Light> lights = {directional_light(povray_frame(), {0.3, 0.8, -0.5}, {1, 1, 1})};
  const Image ref = relight(base, lights);
  // Over the pixels outside the firefly's 8×8 DCT block, or inside it (the firefly excepted).
  auto in_firefly_block = [&](int p) {
    return (p % w) / 8 == (firefly_pixel % w) / 8 && (p / w) / 8 == (firefly_pixel / w) / 8;
  };
  auto worst_relative_error = [&](const Image& relit, bool inside = false) {
    double worst = 0;
    for (int p = 0; p < w * h; ++p)
      if (p != firefly_pixel && in_firefly_block(p) == inside)
        worst = std::max(worst, std::fabs(double(relit.pixels[p * 3]) - ref.pixels[p * 3]) /
                                    ref.pixels[p * 3]);
    return worst;
  };
  // What dct loses on the clean capture: the firefly may not make any other pixel worse.
  const double dct_clean = worst_relative_error(relight(coded(base, clean, "dct", "clean"), lights));
  for (const char* codec : {"raw", "dct", "vq"}) {
    CoefficientMaps back = coded(maps, s, codec, std::string("firefly_") + codec);
    ASSERT_TRUE(all_finite(back.data)) << codec;
    EXPECT_LE(max_abs(back), 1.01 * max_abs(maps)) << codec;
    Image relit = relight(back, lights);
    EXPECT_TRUE(all_finite(relit.pixels)) << codec;
    const double worst = worst_relative_error(relit), in_block = worst_relative_error(relit, true);
    if (std::string(codec) == "dct") {
      EXPECT_LE(worst, 1.5 * dct_clean) << codec;
      EXPECT_LT(in_block, 0.02) << codec;  // measured 0.0095: the spike rings in its block
    } else {
      EXPECT_LT(std::max(worst, in_block), std::string(codec) == "raw" ? 1e-6 : 1e-3) << codec;
    }
  }
}

}  // namespace
}  // namespace plenillum
