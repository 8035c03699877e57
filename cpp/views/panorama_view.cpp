// Perspective views of panoramas (see panorama_view.h).
#include "views/panorama_view.h"

#include <algorithm>
#include <array>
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

// The four panorama pixels (with weights) a bilinear sample at (px, py) reads; x wraps.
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
  f.x[0] = ((x0 % w) + w) % w;
  f.x[1] = (f.x[0] + 1) % w;
  f.y[0] = y0;
  f.y[1] = std::min(y0 + 1, h - 1);
  return f;
}

// view_warp for an equirect panorama, in float (the positions are floats): each view ray
// unnormalised (its angles do not need the length), longitude and latitude by atan2, i.e.
// CameraRays::position's asin(d·up) as atan2(d·up, |d − (d·up)·up|). Most of a view's time
// was here, in double and through the general mapping.
void equirect_warp(const CameraVectors& view, const CameraBasis& pano, ViewWarp& w) {
  auto f3 = [](Vec3 v) { return std::array<float, 3>{float(v.x), float(v.y), float(v.z)}; };
  auto dot3 = [](const std::array<float, 3>& a, const std::array<float, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const auto d = f3(view.direction), r = f3(view.right), u = f3(view.up);
  const auto pr = f3(pano.right), pu = f3(pano.up), pf = f3(pano.forward);
  const float inv_two_pi = float(0.5 / std::numbers::pi), inv_pi = float(1 / std::numbers::pi);
  const float pw = float(w.pano_width), ph = float(w.pano_height);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < w.height; ++y) {
    const float y0 = 0.5f - (y + 0.5f) / float(w.height);
    for (int x = 0; x < w.width; ++x) {
      const float x0 = (x + 0.5f) / float(w.width) - 0.5f;
      const std::array<float, 3> ray{d[0] + r[0] * x0 + u[0] * y0, d[1] + r[1] * x0 + u[1] * y0,
                                     d[2] + r[2] * x0 + u[2] * y0};
      const float a = dot3(ray, pr), b = dot3(ray, pf), c = dot3(ray, pu);
      const float lon = std::atan2(a, b), lat = std::atan2(c, std::sqrt(a * a + b * b));
      const size_t i = size_t(y) * w.width + x;
      w.px[i] = (lon * inv_two_pi + 0.5f) * pw;
      w.py[i] = (0.5f - lat * inv_pi) * ph;
    }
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

ViewWarp view_warp(const CameraModel& panorama, int pano_width, int pano_height,
                   const ViewSpec& view) {
  if (!is_panorama(panorama))
    throw Error("view: the capture's camera is '" + panorama.model +
                "'; views are extracted from equirect or cylindrical panoramas");
  CameraModel cam = view_camera(panorama, view);
  ViewWarp w;
  w.width = view.width;
  w.height = view.height;
  w.pano_width = pano_width;
  w.pano_height = pano_height;
  w.px.resize(size_t(view.width) * view.height);
  w.py.resize(w.px.size());
  if (panorama.model == "equirect") {
    equirect_warp(camera_vectors(cam, view.width, view.height), camera_basis(panorama), w);
    return w;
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
  return w;
}

std::vector<uint8_t> needed_pixels(const ViewWarp& w) {
  std::vector<uint8_t> mask(size_t(w.pano_width) * w.pano_height, 0);
  for (size_t i = 0; i < w.px.size(); ++i) {
    if (std::isnan(w.px[i])) continue;
    Footprint f = footprint(w.px[i], w.py[i], w.pano_width, w.pano_height);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) mask[size_t(f.y[b]) * w.pano_width + f.x[a]] = 1;
  }
  return mask;
}

Image sample_view(const Image& pano, const ViewWarp& w) {
  if (pano.width != w.pano_width || pano.height != w.pano_height || pano.channels < 3)
    throw Error("view: the panorama image does not match the warp");
  Image out(w.width, w.height, 3);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x) {
      size_t i = size_t(y) * w.width + x;
      if (std::isnan(w.px[i])) continue;
      Footprint f = footprint(w.px[i], w.py[i], pano.width, pano.height);
      for (int c = 0; c < 3; ++c) {
        float top = pano.at(f.x[0], f.y[0], c) * (1 - f.tx) + pano.at(f.x[1], f.y[0], c) * f.tx;
        float bot = pano.at(f.x[0], f.y[1], c) * (1 - f.tx) + pano.at(f.x[1], f.y[1], c) * f.tx;
        out.at(x, y, c) = top * (1 - f.ty) + bot * f.ty;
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
  const ViewWarp warp = view_warp(camera_from_meta(h.meta, scene.source()), h.width, h.height, view);
  const std::vector<uint8_t> mask = needed_pixels(warp);
  const Image relit = scene.relight(lights, mask.data());
  ViewReport r;
  r.tiles_total = h.tile_count();
  r.tiles_decoded = scene.tiles_touched();
  for (uint8_t m : mask) r.pixels_relit += m;
  r.pixels_total = long(h.width) * h.height;
  if (report) *report = r;
  return sample_view(relit, warp);
}

}  // namespace plenillum
