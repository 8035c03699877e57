// Per-pixel relighting under positional lights (see positional.h).
#include "relight/positional.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "camera/camera_model.h"
#include "image/image_io.h"
#include "util/error.h"

namespace plenillum {

namespace {

void set3(float* dst, Vec3 v) {
  dst[0] = float(v.x);
  dst[1] = float(v.y);
  dst[2] = float(v.z);
}

// A small deterministic hash in [0, 1): the jitter of stratified samples, so relights repeat.
double jitter(uint32_t i, uint32_t salt) {
  uint32_t h = i * 0x9E3779B9u ^ (salt + 0x7F4A7C15u);
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return (h >> 8) * (1.0 / 16777216.0);
}

// Shirley–Chiu concentric map of the unit square onto the unit disk (keeps strata compact).
void concentric_disk(double a, double b, double& x, double& y) {
  a = 2 * a - 1;
  b = 2 * b - 1;
  if (a == 0 && b == 0) {
    x = y = 0;
    return;
  }
  double r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = std::numbers::pi / 4 * (b / a);
  } else {
    r = b;
    phi = std::numbers::pi / 2 - std::numbers::pi / 4 * (a / b);
  }
  x = r * std::cos(phi);
  y = r * std::sin(phi);
}

Emitter point_emitter(const Light& l, Vec3 position, double share) {
  Emitter e;
  set3(e.pos, position);
  auto rad = l.radiance();
  for (int c = 0; c < 3; ++c) e.rgb[c] = float(rad[c] * share);
  e.falloff = l.falloff;
  e.fade_distance = float(l.fade_distance);
  e.fade_power = float(l.fade_power);
  e.casts_shadows = l.cast_shadows;
  return e;
}

// A spot's emitter at `position` with `share` of its intensity.
Emitter spot_emitter(const Light& l, Vec3 position, double share) {
  Emitter e = point_emitter(l, position, share);
  const double k = std::numbers::pi / 180;
  e.cone = true;
  set3(e.axis, l.axis);
  e.cos_outer = float(std::cos(l.cone_angle_deg * k));
  e.cos_inner = float(std::cos(l.cone_angle_deg * (1 - l.blend) * k));
  e.tightness = float(l.tightness);
  return e;
}

// The radical inverse of i in `base` (Halton's sequence): well spread points of [0, 1).
double radical_inverse(uint32_t i, uint32_t base) {
  double inverse = 1.0 / base, f = inverse, r = 0;
  for (; i > 0; i /= base, f *= inverse) r += f * double(i % base);
  return r;
}

// θ in [0, π/2] with (2θ − sin 2θ)/π = u: the share of a sphere light's samples within
// r·sin θ of its centre (sphere_light_samples).
double sphere_radius_quantile(double u) {
  double lo = 0, hi = std::numbers::pi / 2;
  for (int k = 0; k < 48; ++k) {
    const double mid = 0.5 * (lo + hi);
    ((2 * mid - std::sin(2 * mid)) / std::numbers::pi < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// One of an area light's `count` samples at p: a point light with its share of the intensity.
Emitter area_sample_emitter(const Light& l, Vec3 p, size_t count) {
  Emitter e = point_emitter(l, p, 1.0 / double(count));
  if (l.one_sided) {  // cos to the normal, nothing behind: a spot of 90° with tightness 1
    e.cone = true;
    set3(e.axis, l.axis);
    e.cos_outer = e.cos_inner = 0.f;
    e.tightness = 1.f;
  }
  return e;
}

}  // namespace

SurfacePoints surface_points(const CameraModel& camera, const WorldFrame& frame, int width,
                             int height, std::span<const float> depth, const uint8_t* only) {
  if (depth.size() != size_t(width) * height)
    throw Error("depth: " + std::to_string(depth.size()) + " values for a " +
                std::to_string(width) + "x" + std::to_string(height) + " image");
  SurfacePoints sp;
  sp.width = width;
  sp.height = height;
  sp.xyz.resize(depth.size() * 3);
  if (camera.model != "two_plane") sp.eye = frame.to_core(camera.eye);
  const CameraRays rays(camera, width, height);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      size_t p = size_t(y) * width + x;
      float* dst = sp.xyz.data() + p * 3;
      double d = depth[p];
      if (!(d >= 0 && d < kNoSurfaceThreshold) || (only && !only[p])) {
        dst[0] = dst[1] = dst[2] = NAN;
        continue;
      }
      set3(dst, frame.to_core(camera.eye + rays.ray(x + 0.5, y + 0.5) * d));
    }
  return sp;
}

std::vector<Vec3> area_light_samples(const Light& l) {
  const int nu = std::max(1, int(std::ceil(std::sqrt(double(l.samples)))));
  const int nv = std::max(1, (l.samples + nu - 1) / nu);
  std::vector<Vec3> out;
  out.reserve(size_t(nu) * nv);
  Vec3 a = l.shape == AreaShape::disk ? Vec3{} : l.edge_u, b = l.edge_v;
  if (l.shape == AreaShape::disk) {  // an orthonormal pair in the disk's plane
    Vec3 helper = std::abs(l.axis.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    a = normalize(cross(helper, l.axis));
    b = cross(l.axis, a);
  }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t id = uint32_t(j * nu + i);
      double s = (i + jitter(id, 1)) / nu, t = (j + jitter(id, 2)) / nv;
      if (l.shape == AreaShape::rectangle) {
        out.push_back(l.position + a * (s - 0.5) + b * (t - 0.5));
      } else {
        double x, y;
        concentric_disk(s, t, x, y);
        if (l.shape == AreaShape::ellipse)  // the unit disk stretched onto the semi-axes
          out.push_back(l.position + a * (0.5 * x) + b * (0.5 * y));
        else
          out.push_back(l.position + a * (x * l.radius) + b * (y * l.radius));
      }
    }
  return out;
}

std::vector<Vec3> sphere_light_samples(const Light& l) {
  const int n = std::max(1, l.samples);
  if (n == 1) return {l.position};  // one sample: the centre, not a random point of the ball
  std::vector<Vec3> out;
  out.reserve(size_t(n));
  for (int i = 0; i < n; ++i) {
    const uint32_t id = uint32_t(i);
    const double s = l.sphere_radius * std::sin(sphere_radius_quantile((i + jitter(id, 3)) / n));
    const double z = 1 - 2 * std::fmod(radical_inverse(id, 2) + jitter(0, 4), 1.0);
    const double phi = 2 * std::numbers::pi * std::fmod(radical_inverse(id, 3) + jitter(0, 5), 1.0);
    const double ring = std::sqrt(std::max(0.0, 1 - z * z));
    out.push_back(l.position + Vec3{ring * std::cos(phi), z, ring * std::sin(phi)} * s);
  }
  return out;
}

std::vector<Emitter> make_emitters(std::span<const Light> lights, std::vector<Image>& slides,
                                   bool area_estimate) {
  std::vector<Emitter> out;
  size_t projectors = 0;
  for (const Light& l : lights) projectors += l.type == LightType::projector ? 1 : 0;
  slides.clear();
  slides.reserve(projectors);  // emitters point into it: no reallocation below
  for (const Light& l : lights) {
    switch (l.type) {
      case LightType::point:
      case LightType::spot: {
        auto emitter = l.type == LightType::spot ? spot_emitter : point_emitter;
        if (l.sphere_radius <= 0) {
          out.push_back(emitter(l, l.position, 1));
          break;
        }
        const std::vector<Vec3> samples = sphere_light_samples(l);
        const size_t first = out.size();
        for (Vec3 p : samples) {
          out.push_back(emitter(l, p, 1.0 / double(samples.size())));
          out.back().soften = float(l.sphere_radius * l.sphere_radius);
        }
        out[first].group = int(samples.size());
        out[first].group_keeps_shadows = true;
        break;
      }
      case LightType::projector: {
        slides.push_back(read_image_channels(l.image, 3));
        Emitter e = point_emitter(l, l.position, 1);
        e.slide = &slides.back();
        Vec3 right = normalize(view_right(l.right_handed, l.axis, l.up));  // as camera_basis
        Vec3 up = l.right_handed ? cross(right, l.axis) : cross(l.axis, right);
        set3(e.axis, l.axis);
        set3(e.right, right);
        set3(e.up, up);
        e.tan_x = float(std::tan(l.fov_deg * std::numbers::pi / 360));
        e.tan_y = e.tan_x * float(e.slide->height) / float(e.slide->width);
        out.push_back(e);
        break;
      }
      case LightType::area: {
        auto samples = area_light_samples(l);
        const size_t first = out.size();
        for (Vec3 p : samples) out.push_back(area_sample_emitter(l, p, samples.size()));
        if (area_estimate && !samples.empty()) out[first].group = int(samples.size());
        break;
      }
      default: break;
    }
  }
  return out;
}

void check_emitter_inputs(const CoefficientMaps& maps, const SurfacePoints& points,
                          const Image& out) {
  if (points.width != maps.width || points.height != maps.height)
    throw Error("depth is " + std::to_string(points.width) + "x" + std::to_string(points.height) +
                " but the coefficient maps are " + std::to_string(maps.width) + "x" +
                std::to_string(maps.height));
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    throw Error("add_emitters: the output image must be the maps' size, RGB");
}

}  // namespace plenillum
