// Environment lights folded into SH weights (see environment.h).
#include "relight/environment.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace plenillum {

void fold_environment(const Light& light, const Image& image, ChannelWeights& weights) {
  ShBasis basis(weights.lmax);
  const int K = basis.count();
  const auto& m = light.rotation;
  auto rad = light.radiance();
  // Each block of rows sums into its own partial, and the partials are added in block order:
  // the weights are the same bits whatever the number of threads (a reduction in completion
  // order would not be).
  constexpr int kRowsPerBlock = 8;
  const int blocks = (image.height + kRowsPerBlock - 1) / kRowsPerBlock;
  std::vector<double> partial(size_t(blocks) * 3 * K, 0.0);
#pragma omp parallel
  {
    std::vector<double> y(K);
#pragma omp for schedule(static)
    for (int b = 0; b < blocks; ++b) {
      double* local = partial.data() + size_t(b) * 3 * K;
      for (int row = b * kRowsPerBlock; row < std::min(image.height, (b + 1) * kRowsPerBlock);
           ++row) {
        const double solid = environment_pixel_solid_angle(image.width, image.height, row);
        for (int col = 0; col < image.width; ++col) {
          Vec3 e = environment_direction(image.width, image.height, col + 0.5, row + 0.5);
          const Vec3 d = m * e;
          basis.eval(d, y.data());
          for (int c = 0; c < 3; ++c) {
            const double l = image.at(col, row, c) * solid;
            if (l == 0) continue;
            for (int k = 0; k < K; ++k) local[size_t(c) * K + k] += l * y[k];
          }
        }
      }
    }
  }
  std::vector<double> acc(size_t(3) * K, 0.0);
  for (int b = 0; b < blocks; ++b)
    for (size_t i = 0; i < acc.size(); ++i) acc[i] += partial[size_t(b) * 3 * K + i];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < K; ++k) weights.w[c][k] += float(rad[c] * acc[size_t(c) * K + k]);
}

EnvironmentSplit split_environment(const Light& light, int lmax, double sun_ratio, int max_suns) {
  Image image = read_environment(light);
  // Each pixel's luminance radiance, and the solid-angle weighted mean over the sphere.
  struct Candidate {
    float radiance;
    int col, row;
  };
  std::vector<Candidate> bright;
  double mean = 0;
  for (int row = 0; row < image.height; ++row) {
    const double solid = environment_pixel_solid_angle(image.width, image.height, row);
    for (int col = 0; col < image.width; ++col) {
      const float r = 0.2126f * image.at(col, row, 0) + 0.7152f * image.at(col, row, 1) +
                      0.0722f * image.at(col, row, 2);
      mean += r * solid / (4 * std::numbers::pi);
      bright.push_back({r, col, row});
    }
  }
  std::sort(bright.begin(), bright.end(),
            [](const Candidate& a, const Candidate& b) { return a.radiance > b.radiance; });
  EnvironmentSplit out;
  const auto& m = light.rotation;
  const auto rad = light.radiance();
  for (const Candidate& c : bright) {
    if (int(out.suns.size()) >= max_suns || !(c.radiance > sun_ratio * mean)) break;
    const double solid = environment_pixel_solid_angle(image.width, image.height, c.row);
    const Vec3 e = environment_direction(image.width, image.height, c.col + 0.5, c.row + 0.5);
    Light l;
    l.direction = normalize(m * e);
    for (int ch = 0; ch < 3; ++ch) {
      l.color[ch] = float(image.at(c.col, c.row, ch) * solid * rad[ch]);
      image.at(c.col, c.row, ch) = 0;
    }
    out.suns.push_back(l);
  }
  out.sky.lmax = lmax;
  for (auto& w : out.sky.w) w.assign(size_t((lmax + 1) * (lmax + 1)), 0.f);
  fold_environment(light, image, out.sky);
  return out;
}

ChannelWeights fold_distant_lights(std::span<const Light> lights, int lmax) {
  std::vector<Light> directional;
  for (const Light& l : lights)
    if (l.type == LightType::directional) directional.push_back(l);
  ChannelWeights w = fold_directional_lights(directional, lmax);
  for (const Light& l : lights) {
    if (l.type != LightType::environment) continue;
    fold_environment(l, read_environment(l), w);
  }
  return w;
}

}  // namespace plenillum
