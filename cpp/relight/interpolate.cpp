// Nearest / bilinear / bicubic interpolation of the raw samples over the (θ, φ) grid (Fig. 4 of
// the seed). Rows past a pole continue on the far side of it: the row "above" row 0 is row 0
// itself seen from φ + π at angle −θ_0, so stencils stay symmetric at the poles.
#include "relight/interpolate.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "util/error.h"

namespace plenillum {

namespace {

constexpr double kPi = std::numbers::pi;

std::string interp_names() { return "nearest, bilinear or bicubic"; }

// A row of the grid extended past the poles by reflection.
struct ExtendedRow {
  int row;          // actual row
  double theta;     // angle of the extended row (may be < 0 or > π)
  bool across_pole; // its samples are seen from φ + π
};

ExtendedRow extended_row(const SphereGrid& grid, int r) {
  int n = grid.n_theta();
  // Rows exactly on a pole are their own mirror image; skip them when reflecting.
  bool north_pole = grid.theta(0) < 1e-12, south_pole = grid.theta(n - 1) > kPi - 1e-12;
  if (r < 0) {
    int row = std::min(n - 1, north_pole ? -r : -r - 1);
    return {row, -grid.theta(row), true};
  }
  if (r >= n) {
    int row = std::max(0, south_pole ? 2 * n - 2 - r : 2 * n - 1 - r);
    return {row, 2 * kPi - grid.theta(row), true};
  }
  return {r, grid.theta(r), false};
}

// Catmull–Rom weights for the four knots around parameter t ∈ [0, 1).
std::array<double, 4> catmull_rom(double t) {
  double t2 = t * t, t3 = t2 * t;
  return {(-t + 2 * t2 - t3) / 2, (2 - 5 * t2 + 3 * t3) / 2, (t + 4 * t2 - 3 * t3) / 2,
          (-t2 + t3) / 2};
}

struct Tap {
  int index;
  double weight;
};

// 1-D stencil over uniform, periodic columns for angle phi.
std::vector<Tap> column_taps(int n_phi, double phi, Interp interp) {
  double u = phi / (2 * kPi) * n_phi;
  auto wrap = [n_phi](long j) { return int(((j % n_phi) + n_phi) % n_phi); };
  long j0 = long(std::floor(u));
  double t = u - j0;
  if (interp == Interp::nearest) return {{wrap(long(std::lround(u))), 1}};
  if (interp == Interp::bilinear) return {{wrap(j0), 1 - t}, {wrap(j0 + 1), t}};
  auto w = catmull_rom(t);
  return {{wrap(j0 - 1), w[0]}, {wrap(j0), w[1]}, {wrap(j0 + 1), w[2]}, {wrap(j0 + 2), w[3]}};
}

// First row r (possibly extended, i.e. negative) with theta(r) ≤ θ < theta(r + 1).
int row_below(const SphereGrid& grid, double theta) {
  const auto& t = grid.thetas();
  int r = int(std::upper_bound(t.begin(), t.end(), theta) - t.begin()) - 1;
  return r;  // −1 above the first row, n−1 below the last
}

}  // namespace

std::string to_string(Interp interp) {
  switch (interp) {
    case Interp::nearest: return "nearest";
    case Interp::bilinear: return "bilinear";
    case Interp::bicubic: return "bicubic";
  }
  return "?";
}

Interp parse_interp(const std::string& name, const std::string& field) {
  for (Interp i : {Interp::nearest, Interp::bilinear, Interp::bicubic})
    if (to_string(i) == name) return i;
  throw Error(field + ": unknown interpolation '" + name + "' (expected " + interp_names() + ")");
}

std::vector<double> interpolation_weights(const SphereGrid& grid, Vec3 dir, Interp interp) {
  SphericalAngles a = angles_from_direction(dir);
  std::vector<double> weights(grid.size(), 0.0);
  int r0 = row_below(grid, a.theta);
  ExtendedRow lo = extended_row(grid, r0), hi = extended_row(grid, r0 + 1);
  double t = (a.theta - lo.theta) / (hi.theta - lo.theta);
  std::vector<std::pair<int, double>> rows;  // extended row, weight
  if (interp == Interp::nearest) {
    rows = {{t < 0.5 ? r0 : r0 + 1, 1}};
  } else if (interp == Interp::bilinear) {
    rows = {{r0, 1 - t}, {r0 + 1, t}};
  } else {
    auto w = catmull_rom(t);
    rows = {{r0 - 1, w[0]}, {r0, w[1]}, {r0 + 1, w[2]}, {r0 + 2, w[3]}};
  }
  for (auto [r, wr] : rows) {
    ExtendedRow er = extended_row(grid, r);
    double phi = er.across_pole ? a.phi + kPi : a.phi;
    for (Tap tap : column_taps(grid.n_phi(), phi, interp))
      weights[grid.index(er.row, tap.index)] += wr * tap.weight;
  }
  return weights;
}

Image relight_samples(const CaptureStack& capture, std::span<const Light> lights, Interp interp) {
  const int n = capture.grid.size();
  std::vector<float> w(size_t(n) * 3, 0.f);  // [direction][channel]
  for (size_t i = 0; i < lights.size(); ++i) {
    if (lights[i].type != LightType::directional)
      throw Error("light " + std::to_string(i) + ": raw-sample interpolation relights only "
                  "directional lights, not '" + to_string(lights[i].type) + "'");
    auto rad = lights[i].radiance();
    auto wd = interpolation_weights(capture.grid, lights[i].direction, interp);
    for (int d = 0; d < n; ++d)
      for (int c = 0; c < 3; ++c) w[size_t(d) * 3 + c] += float(wd[d] * rad[c]);
  }
  Image out(capture.width, capture.height, 3);
  const long floats = long(capture.frame_floats());
  for (int d = 0; d < n; ++d) {
    const float* wd = &w[size_t(d) * 3];
    if (wd[0] == 0.f && wd[1] == 0.f && wd[2] == 0.f) continue;
    const float* src = capture.frame(d);
    float* dst = out.pixels.data();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < floats; ++i) dst[i] += wd[i % 3] * src[i];
  }
  return out;
}

}  // namespace plenillum
