// Perspective views of panoramas (see panorama_view.h).
#include "views/panorama_view.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numbers>

#include "camera/camera_model.h"
#include "relight/pif_scene.h"
#include "relight/scene_relight.h"
#include "util/error.h"

namespace plenillum {

namespace {

constexpr double kDeg = std::numbers::pi / 180;

bool is_panorama(const CameraModel& c) { return c.model == "equirect" || c.model == "cylindrical"; }

// The four panorama pixels (with weights) a bilinear sample at (px, py) reads; x wraps. A
// warp's positions lie within one period, so a step of one width wraps them; the two integer
// divisions of a modulo (most of a footprint's time) are left for anything farther out.
struct Footprint {
  int x[2], y[2];
  float tx, ty;
};
inline Footprint footprint(float px, float py, int w, int h) {
  float fx = px - 0.5f, fy = std::clamp(py - 0.5f, 0.f, float(h - 1));
  int x0 = int(std::floor(fx)), y0 = int(fy);
  Footprint f;
  f.tx = fx - float(x0);
  f.ty = fy - float(y0);
  if (x0 < 0) x0 += w;
  else if (x0 >= w) x0 -= w;
  if (x0 < 0 || x0 >= w) x0 = ((x0 % w) + w) % w;
  f.x[0] = x0;
  f.x[1] = x0 + 1 == w ? 0 : x0 + 1;
  f.y[0] = y0;
  f.y[1] = std::min(y0 + 1, h - 1);
  return f;
}

// atan2(y, x) in float without a call, so that the warp's loop vectorises: atan of the ratio
// t = min/max ∈ [0, 1], reduced once more about tan(π/8) and evaluated by Cephes' atanf
// polynomial (error ≤ 2 ulp of π, 1e-7 rad), then put in its quadrant. Mostly selects, no
// branches. Measured against std::atan2 in tests/cpp/views_test.cpp.
[[gnu::always_inline]] inline float fast_atan2(float y, float x) {
  constexpr float kPi = std::numbers::pi_v<float>;
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  const float ratio = lo / std::max(hi, 1e-30f);  // both computed, then selected: no branch
  const float reduced = (ratio - 1) / (ratio + 1);
  const bool reduce = ratio > 0.41421356f;  // tan(π/8)
  const float t = reduce ? reduced : ratio;
  const float z = t * t;
  float r = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
             3.33329491539e-1f) * z * t + t;
  r += reduce ? kPi / 4 : 0.f;
  r = ay > ax ? kPi / 2 - r : r;
  r = x < 0 ? kPi - r : r;
  return std::copysign(r, y);
}

// view_warp for an equirect panorama, in float (the positions are floats): each view ray
// unnormalised (its angles do not need the length), longitude and latitude by atan2, i.e.
// CameraRays::position's asin(d·up) as atan2(d·up, |d − (d·up)·up|). Most of a view's time
// was here, in double and through the general mapping.
// One row of the equirect warp: the ray of view pixel x is (a, b, c) = row + x0·dx in the
// panorama's (right, forward, up), x0 its screen coordinate.
struct WarpRow {
  float ra, rb, rc;  // the row's ray at x0 = 0
  float xa, xb, xc;  // its change per unit of x0
  int width;
  float pw, ph;      // the panorama's size
};
[[gnu::always_inline]] inline void warp_row(const WarpRow& r, float* out_x, float* out_y) {
  const float inv_two_pi = float(0.5 / std::numbers::pi), inv_pi = float(1 / std::numbers::pi);
  for (int x = 0; x < r.width; ++x) {
    const float x0 = (x + 0.5f) / float(r.width) - 0.5f;
    const float a = r.ra + r.xa * x0, b = r.rb + r.xb * x0, c = r.rc + r.xc * x0;
    const float lon = fast_atan2(a, b), lat = fast_atan2(c, std::sqrt(a * a + b * b));
    out_x[x] = (lon * inv_two_pi + 0.5f) * r.pw;
    out_y[x] = (0.5f - lat * inv_pi) * r.ph;
  }
}
// The same loop built for AVX2 too (8 pixels a step instead of 4), chosen at run time as the
// relight kernel's is. No FMA: both builds round alike, so a view does not depend on the CPU.
__attribute__((target("avx2"))) void warp_row_avx2(const WarpRow& r, float* x, float* y) {
  warp_row(r, x, y);
}
void warp_row_generic(const WarpRow& r, float* x, float* y) { warp_row(r, x, y); }

void equirect_warp(const CameraVectors& view, const CameraBasis& pano, ViewWarp& w) {
  auto f3 = [](Vec3 v) { return std::array<float, 3>{float(v.x), float(v.y), float(v.z)}; };
  auto dot3 = [](const std::array<float, 3>& a, const std::array<float, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  // The ray of view pixel (x0, y0) (screen coordinates) in the panorama's basis is
  // base + x0·dx + y0·dy: the basis change done once, and plain float values (no loads through
  // the warp that might alias its outputs) let the row loop vectorise.
  const auto d = f3(view.direction), r = f3(view.right), u = f3(view.up);
  const auto pr = f3(pano.right), pu = f3(pano.up), pf = f3(pano.forward);
  const float ba = dot3(d, pr), bb = dot3(d, pf), bc = dot3(d, pu);
  const float ya = dot3(u, pr), yb = dot3(u, pf), yc = dot3(u, pu);
  WarpRow row{0, 0, 0, dot3(r, pr), dot3(r, pf), dot3(r, pu), w.width, float(w.pano_width),
              float(w.pano_height)};
  static const bool avx2 = __builtin_cpu_supports("avx2");
  const auto warp = avx2 ? warp_row_avx2 : warp_row_generic;
  const int height = w.height;
#pragma omp parallel for schedule(static) firstprivate(row)
  for (int y = 0; y < height; ++y) {
    const float y0 = 0.5f - (y + 0.5f) / float(height);
    row.ra = ba + ya * y0;
    row.rb = bb + yb * y0;
    row.rc = bc + yc * y0;
    warp(row, w.px.data() + size_t(y) * row.width, w.py.data() + size_t(y) * row.width);
  }
}

}  // namespace

CameraModel view_camera(const CameraModel& panorama, const ViewSpec& view) {
  if (!(view.fov_deg > 0 && view.fov_deg < 180))
    throw Error("view: field of view must be in (0, 180) degrees, got " +
                std::to_string(view.fov_deg));
  if (std::abs(view.pitch_deg) >= 89.9)
    throw Error("view: pitch must be within ±89.9 degrees (the panorama's up is the view's sky)");
  if (view.width < 1 || view.height < 1) throw Error("view: size must be positive");
  CameraBasis b = camera_basis(panorama);
  double yaw = view.yaw_deg * kDeg, pitch = view.pitch_deg * kDeg;
  Vec3 forward = (b.right * std::sin(yaw) + b.forward * std::cos(yaw)) * std::cos(pitch) +
                 b.up * std::sin(pitch);
  CameraModel c;
  c.model = "perspective";
  c.eye = panorama.eye;
  c.look_at = panorama.eye + forward;
  c.up = b.up;
  c.fov_deg = view.fov_deg;
  c.right_handed = panorama.right_handed;
  return c;
}

namespace {

// view_warp into `w`, reusing its memory.
void warp_into(const CameraModel& panorama, int pano_width, int pano_height, const ViewSpec& view,
               ViewWarp& w) {
  if (!is_panorama(panorama))
    throw Error("view: the capture's camera is '" + panorama.model +
                "'; views are extracted from equirect or cylindrical panoramas");
  CameraModel cam = view_camera(panorama, view);
  w.width = view.width;
  w.height = view.height;
  w.pano_width = pano_width;
  w.pano_height = pano_height;
  w.px.resize(size_t(view.width) * view.height);
  w.py.resize(w.px.size());
  if (panorama.model == "equirect") {
    equirect_warp(camera_vectors(cam, view.width, view.height), camera_basis(panorama), w);
    return;
  }
  const CameraRays view_rays(cam, view.width, view.height);
  const CameraRays pano_rays(panorama, pano_width, pano_height);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < view.height; ++y)
    for (int x = 0; x < view.width; ++x) {
      Vec3 ray = view_rays.ray(x + 0.5, y + 0.5);
      auto pos = pano_rays.position(ray);
      size_t i = size_t(y) * view.width + x;
      w.px[i] = pos ? float(pos->px) : NAN;
      w.py[i] = pos ? float(pos->py) : NAN;
    }
}

// needed_pixels into `mask`, reusing its memory. The view's rows are shared among the threads;
// two may mark the same panorama pixel, hence the (relaxed, on x86 plain) atomic byte stores.
void mark_needed(const ViewWarp& w, std::vector<uint8_t>& mask) {
  mask.assign(size_t(w.pano_width) * w.pano_height, 0);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < w.height; ++y) {
    int last_x = -1, last_y = -1;  // neighbours mostly share a footprint (a view magnifies)
    for (size_t i = size_t(y) * w.width; i < size_t(y + 1) * w.width; ++i) {
      if (std::isnan(w.px[i])) continue;
      const Footprint f = footprint(w.px[i], w.py[i], w.pano_width, w.pano_height);
      if (f.x[0] == last_x && f.y[0] == last_y) continue;
      last_x = f.x[0];
      last_y = f.y[0];
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          uint8_t& m = mask[size_t(f.y[b]) * w.pano_width + f.x[a]];
          if (!std::atomic_ref<uint8_t>(m).load(std::memory_order_relaxed))
            std::atomic_ref<uint8_t>(m).store(1, std::memory_order_relaxed);
        }
    }
  }
}

}  // namespace

ViewWarp view_warp(const CameraModel& panorama, int pano_width, int pano_height,
                   const ViewSpec& view) {
  ViewWarp w;
  warp_into(panorama, pano_width, pano_height, view, w);
  return w;
}

std::vector<uint8_t> needed_pixels(const ViewWarp& w) {
  std::vector<uint8_t> mask;
  mark_needed(w, mask);
  return mask;
}

Image sample_view(const Image& pano, const ViewWarp& w) {
  if (pano.width != w.pano_width || pano.height != w.pano_height || pano.channels < 3)
    throw Error("view: the panorama image does not match the warp");
  Image out(w.width, w.height, 3);
  const size_t stride = size_t(pano.width) * pano.channels;
  const int ch = pano.channels;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x) {
      size_t i = size_t(y) * w.width + x;
      if (std::isnan(w.px[i])) continue;
      const Footprint f = footprint(w.px[i], w.py[i], pano.width, pano.height);
      const float* top = pano.pixels.data() + size_t(f.y[0]) * stride;
      const float* bottom = pano.pixels.data() + size_t(f.y[1]) * stride;
      const size_t a = size_t(f.x[0]) * ch, b = size_t(f.x[1]) * ch;
      float* o = &out.pixels[i * 3];
      for (int c = 0; c < 3; ++c) {
        const float t = top[a + c] * (1 - f.tx) + top[b + c] * f.tx;
        const float u = bottom[a + c] * (1 - f.tx) + bottom[b + c] * f.tx;
        o[c] = t * (1 - f.ty) + u * f.ty;
      }
    }
  return out;
}

Image relight_view(const std::filesystem::path& file, std::span<const Light> lights,
                   const ViewSpec& view, ViewReport* report) {
  PifScene scene(file, view.static_layer);
  return relight_view(scene, lights, view, report);
}

Image relight_view(PifScene& scene, std::span<const Light> lights, const ViewSpec& view,
                   ViewReport* report) {
  const PifHeader& h = scene.header();
  // Kept between views on this thread: the warp of a 1024×768 view and the relit panorama are
  // megabytes, and fresh pages cost about as much as the warp (page faults are dear on this VM).
  static thread_local ViewWarp warp;
  static thread_local std::vector<uint8_t> mask;
  static thread_local Image relit;
  warp_into(camera_from_meta(h.meta, scene.source()), h.width, h.height, view, warp);
  mark_needed(warp, mask);
  scene.relight(lights, mask.data(), relit);
  ViewReport r;
  r.tiles_total = h.tile_count();
  r.tiles_decoded = scene.tiles_touched();
  for (uint8_t m : mask) r.pixels_relit += m;
  r.pixels_total = long(h.width) * h.height;
  if (report) *report = r;
  return sample_view(relit, warp);
}

}  // namespace plenillum
