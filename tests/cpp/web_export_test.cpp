// The web export's planes (cpp/export/web_planes.h) against closed forms, and export_web's
// refusals and its replacing of an earlier export.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "container/pif.h"
#include "export/web_export.h"
#include "export/web_planes.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

using nlohmann::json;

TEST(WebPlanes, RatioBoundIsMaxOfYOverY00) {
  // max|Y_lm|/Y_00 in closed form: Y_10 = √(3/4π) cosθ → √3; Y_20 peaks at the pole,
  // √(5/16π)·2 → √5; Y_40 = (3/16)√(1/π)(35cos⁴ − 30cos² + 3) peaks at 8·(3/16)/√π·... → 3;
  // Y_11 = √(3/4π) sinθ cosφ → √3; Y_22 = (1/4)√(15/π) sin²θ cos2φ → √15/2.
  EXPECT_NEAR(sh_ratio_bound(1, 0), std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(sh_ratio_bound(1, 1), std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(sh_ratio_bound(1, -1), std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(sh_ratio_bound(2, 0), std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(sh_ratio_bound(2, 2), std::sqrt(15.0) / 2, 1e-6);
  EXPECT_NEAR(sh_ratio_bound(4, 0), 3.0, 1e-6);
}

// Maps of a non-negative radiance per pixel: a clamped cosine lobe around a random direction
// times a random albedo, projected by its closed-form zonal coefficients (l ≤ 2).
CoefficientMaps lobe_maps(int w, int h) {
  CoefficientMaps maps(w, h, 2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const double pi = std::numbers::pi;
  const double zonal[3] = {std::sqrt(pi) / 2, std::sqrt(pi / 3), std::sqrt(5 * pi) / 8};
  ShBasis basis(2);
  double y[9];
  for (size_t p = 0; p < maps.pixels(); ++p) {
    double z = 2 * u(rng) - 1, phi = 2 * pi * u(rng), s = std::sqrt(1 - z * z);
    basis.eval(s * std::cos(phi), z, s * std::sin(phi), y);
    for (int c = 0; c < 3; ++c) {
      double albedo = p == 0 ? 0.0 : 0.01 + 10 * u(rng) * u(rng);  // pixel 0 black
      for (int l = 0; l <= 2; ++l)
        for (int m = -l; m <= l; ++m) {
          const int k = sh_index(l, m);
          maps.map(c, k)[p] = float(albedo * std::sqrt(4 * pi / (2 * l + 1)) * zonal[l] * y[k]);
        }
    }
  }
  return maps;
}

TEST(WebPlanes, DecodedCoefficientsErrRelativeToTheirPixel) {
  CoefficientMaps maps = lobe_maps(32, 16);
  WebPlane dc = quantise_web_plane(maps, 0);
  for (int k = 1; k < maps.count(); ++k) {
    WebPlane plane = quantise_web_plane(maps, k);
    for (int c = 0; c < 3; ++c) {
      const double scale = plane.scale[c];
      EXPECT_LE(scale, sh_ratio_bound(int(std::sqrt(k)), 0) + 1e-9);
      for (size_t p = 0; p < maps.pixels(); ++p) {
        const double c0 = maps.map(c, 0)[p];
        const double got = decode_web_dc(dc.rgb[p * 3 + c], dc.scale[c]) *
                           decode_web_ratio(plane.rgb[p * 3 + c], scale);
        // Half a ratio step times the DC, plus the DC's own relative step (γ/b) on the ratio.
        const double step = scale / 127, b = std::max<int>(1, dc.rgb[p * 3 + c]);
        EXPECT_NEAR(got, maps.map(c, k)[p],
                    c0 * (0.5 * step + 1.2 * kWebDcGamma / b * scale) + 1e-6 * dc.scale[c])
            << "k " << k << " c " << c << " pixel " << p;
      }
    }
  }
  EXPECT_EQ(dc.rgb[0], 0);  // the black pixel
  EXPECT_EQ(quantise_web_plane(maps, 3).rgb[0], 128);
}

TEST(WebPlanes, DepthRoundTripsAndMarksTheBackground) {
  std::vector<float> depth = {0.f, 1.5f, 3.f, 2e9f};
  WebDepth d = quantise_web_depth(depth);
  EXPECT_DOUBLE_EQ(d.max_depth, 3.0);
  auto decode = [&](int p) {
    uint32_t v = (uint32_t(d.rgb[p * 3]) << 16) | (uint32_t(d.rgb[p * 3 + 1]) << 8) | d.rgb[p * 3 + 2];
    return v;
  };
  EXPECT_EQ(decode(0), 0u);
  EXPECT_NEAR(decode(1) / 16777214.0 * 3, 1.5, 3 / 16777214.0);
  EXPECT_EQ(decode(2), 16777214u);
  EXPECT_EQ(decode(3), 16777215u);
}

// The static layer through plane 0's power curve: each value back within half a byte step of
// the curve, i.e. relative to its own brightness (γ/255/t² ≈ 0.4 % at a tenth of the peak).
TEST(WebPlanes, StaticLayerRoundTripsRelativeToItsPixel) {
  const int w = 5, h = 2;
  std::vector<float> layer(w * h * 3);
  for (size_t i = 0; i < layer.size(); ++i) layer[i] = float(0.01 + 0.3 * i);
  layer[4] = -0.5f;  // below 0 (half-float rounding of a dark frame): stored as 0
  WebPlane p = quantise_web_static(layer, w, h);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(float(p.scale[c]), layer[size_t(w * h - 1) * 3 + c]);
  for (size_t i = 0; i < layer.size(); ++i) {
    const double v = std::max(0.f, layer[i]), s = p.scale[i % 3];
    const double t = std::pow(v / s, 1 / kWebDcGamma), step = 0.5 / 255;
    const double lo = s * std::pow(std::max(0.0, t - step), kWebDcGamma);
    const double hi = s * std::pow(std::min(1.0, t + step), kWebDcGamma);
    const double got = decode_web_dc(p.rgb[i], s);
    EXPECT_GE(got, lo - 1e-12) << i;
    EXPECT_LE(got, hi + 1e-12) << i;
  }
  EXPECT_THROW(quantise_web_static(layer, w + 1, h), Error);
}

struct ExportScratch {
  TempFolder tmp;
  std::filesystem::path pif = tmp.path / "a.pif";
  explicit ExportScratch(const std::string& name, int lmax = 2) : tmp("web-export-" + name) {
    CoefficientMaps maps = lobe_maps(16, 8);
    if (lmax != 2) maps = CoefficientMaps(16, 8, lmax);
    json meta = {{"world_frame", "povray"},
                 {"camera", {{"model", "equirect"}, {"eye", {0, 1, 0}}, {"look_at", {0, 1, 1}},
                             {"up", {0, 1, 0}}}}};
    write_pif(pif, maps, meta, {8});
  }
};

TEST(WebExport, WritesThePageAndTheData) {
  ExportScratch s("writes");
  WebExportReport r = export_web(s.pif, s.tmp.path / "site");
  EXPECT_EQ(r.planes, 9);
  std::ifstream in(s.tmp.path / "site" / "scene.json");
  json scene = json::parse(in);
  EXPECT_EQ(scene["format"], "plenillum-web");
  EXPECT_EQ(scene["planes"].size(), 9u);
  EXPECT_TRUE(std::filesystem::is_regular_file(s.tmp.path / "site" / "index.html"));
  for (const auto& p : scene["planes"])
    EXPECT_EQ(std::filesystem::file_size(s.tmp.path / "site" / p["file"].get<std::string>()),
              scene["files"][p["file"].get<std::string>()].get<uint64_t>());
  // A second export replaces the first; nothing temporary stays beside it.
  export_web(s.pif, s.tmp.path / "site", {1});
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(s.tmp.path),
                          std::filesystem::directory_iterator()), 2);
  std::ifstream again(s.tmp.path / "site" / "scene.json");
  EXPECT_EQ(json::parse(again)["lmax"], 1);
}

TEST(WebExport, RefusesToReplaceAnotherFolderOrTooManyBands) {
  ExportScratch s("refuses");
  std::filesystem::create_directories(s.tmp.path / "mine");
  std::ofstream(s.tmp.path / "mine" / "notes.txt") << "keep me";
  EXPECT_THROW(
      {
        try {
          export_web(s.pif, s.tmp.path / "mine");
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("not an earlier web export"), std::string::npos);
          throw;
        }
      },
      Error);
  EXPECT_TRUE(std::filesystem::is_regular_file(s.tmp.path / "mine" / "notes.txt"));
  EXPECT_THROW(export_web(s.pif, s.tmp.path / "x", {3}), Error);  // above the file's l_max
  ExportScratch deep("deep", 10);
  EXPECT_THROW(export_web(deep.pif, deep.tmp.path / "y"), Error);  // above the shader's 9
}

}  // namespace
}  // namespace plenillum
