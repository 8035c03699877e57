// encode_shadow_layer (see shadow_encode.h).
#include "encode/shadow_encode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "camera/camera_model.h"
#include "encode/encoder.h"
#include "sh/basis.h"
#include "util/error.h"

namespace plenillum {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Rec. 709 luminance weights: the masks, the agreement and the never-worse errors all use them.
constexpr float kLuma[3] = {0.2126f, 0.7152f, 0.0722f};
float luminance(const float* rgb) { return kLuma[0] * rgb[0] + kLuma[1] * rgb[1] + kLuma[2] * rgb[2]; }

void check_matching(const CaptureStack& f, const CaptureStack& u) {
  if (u.width != f.width || u.height != f.height || u.grid.size() != f.grid.size())
    throw Error(u.dir.string() + ": the unshadowed pass is " + std::to_string(u.width) + "x" +
                std::to_string(u.height) + " with " + std::to_string(u.grid.size()) +
                " directions, the capture " + std::to_string(f.width) + "x" +
                std::to_string(f.height) + " with " + std::to_string(f.grid.size()));
}

// Every pixel's eye ray in the core frame, [pixel][xyz] (what carving follows where a pixel saw
// nothing).
std::vector<float> eye_rays(const Manifest& m) {
  std::vector<float> rays(size_t(m.width) * m.height * 3);
#pragma omp parallel for
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      Vec3 r = m.world_frame.to_core(ray_direction(m.camera, m.width, m.height, x + 0.5, y + 0.5));
      float* o = rays.data() + (size_t(y) * m.width + x) * 3;
      o[0] = float(r.x), o[1] = float(r.y), o[2] = float(r.z);
    }
  return rays;
}

// S = max(f, U) into u (U alone without o.unshadowed_max), and per frame and pixel: 2 lit, 1 shadowed, 0 not significant.
std::vector<uint8_t> unshadowed_and_masks(const CaptureStack& f, CaptureStack& u,
                                          const ShadowEncodeOptions& o) {
  const long n = long(f.samples.size() / 3);
  float peak = 0;
#pragma omp parallel for reduction(max : peak)
  for (long i = 0; i < n; ++i) {
    float* s = u.samples.data() + 3 * i;
    const float* g = f.samples.data() + 3 * i;
    if (o.unshadowed_max)
      for (int c = 0; c < 3; ++c) s[c] = std::max(s[c], g[c]);
    peak = std::max(peak, luminance(s));
  }
  const float floor = float(o.significant) * peak, ratio = float(o.lit_ratio);
  std::vector<uint8_t> masks(static_cast<size_t>(n));
#pragma omp parallel for
  for (long i = 0; i < n; ++i) {
    const float ls = luminance(u.samples.data() + 3 * i), lf = luminance(f.samples.data() + 3 * i);
    masks[i] = ls <= floor ? 0 : (lf >= ratio * ls ? 2 : 1);
  }
  return masks;
}

// Drops (marks 0) the samples whose surface faces away from the light: no direct light reaches
// them, so whatever light they have is indirect, present in the shadowed frame and its twin
// alike. Left in, such a sample reads as lit, and its "lit" ray towards the light runs through
// the object behind its own surface and carves it away (Cycles' bounce light on a cube's far
// faces hollowed the cube and lost most of its shadow).
void drop_back_facing(std::vector<uint8_t>& masks, const CaptureStack& f,
                      const SurfacePoints& points, Vec3 eye) {
  // No depth-edge limit: at a silhouette the nearer neighbour is the object's own surface.
  const std::vector<float> normals = surface_normals(points.xyz, points.width, points.height, eye,
                                                     std::numeric_limits<double>::infinity());
  const long pixels = long(f.pixels());
  for (int i = 0; i < f.grid.size(); ++i) {
    const Vec3 d = f.grid.direction(i);
    uint8_t* m = masks.data() + size_t(i) * pixels;
#pragma omp parallel for schedule(static)
    for (long p = 0; p < pixels; ++p)
      if (m[p] != 0 && !std::isnan(normals[3 * p]) &&
          normals[3 * p] * d.x + normals[3 * p + 1] * d.y + normals[3 * p + 2] * d.z <= 0)
        m[p] = 0;
  }
}

// The distance between neighbouring pixels' rays at their surface (depth times the angle between
// the rays) that three quarters of the pixels stay within: voxels finer than that would be
// crossed by too few rays to be carved, and the holes would cast false shadows.
double median_pixel_footprint(const SurfacePoints& points, const std::vector<float>& rays,
                              Vec3 eye) {
  std::vector<float> footprint;
  const int W = points.width;
  for (size_t p = 0; p + 1 < size_t(points.width) * points.height; ++p) {
    if (int(p % W) == W - 1) continue;
    const float* x = points.xyz.data() + 3 * p;
    if (std::isnan(x[0])) continue;
    const float* a = rays.data() + 3 * p;
    const float* b = a + 3;
    const double c = std::clamp(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2], -1.0, 1.0);
    footprint.push_back(float(length(Vec3{x[0], x[1], x[2]} - eye) * std::acos(c)));
  }
  if (footprint.empty()) return 0;
  const size_t at = footprint.size() * 3 / 4;
  std::nth_element(footprint.begin(), footprint.begin() + at, footprint.end());
  return footprint[at];
}

VisibilityHull carve_hull(const CaptureStack& f, const std::vector<uint8_t>& masks,
                          const SurfacePoints& points, Vec3 eye, const ShadowEncodeOptions& o,
                          const ProgressFn& progress) {
  const std::vector<float> rays = eye_rays(f.manifest);
  const VoxelGrid grid =
      hull_grid_around(points.xyz, o.hull_resolution, median_pixel_footprint(points, rays, eye));
  HullCarver carver(grid, o.center_radius);
  carver.carve_eye_rays(eye, points.xyz, rays);
  const size_t pixels = f.pixels();
  std::vector<uint8_t> lit(pixels), shadowed(pixels);
  for (int i = 0; i < f.grid.size(); ++i) {
    const uint8_t* m = masks.data() + size_t(i) * pixels;
    for (size_t p = 0; p < pixels; ++p) lit[p] = m[p] == 2, shadowed[p] = m[p] == 1;
    carver.carve_lit_rays(f.grid.direction(i), points.xyz, lit);
    carver.mark_shadowed_rays(f.grid.direction(i), points.xyz, shadowed);
    report_progress(progress, i + 1, f.grid.size(), "carving the visibility hull");
  }
  // After the shadowed rays: it looks only at the voxels they left maybe solid.
  const Manifest& m = f.manifest;
  const CameraRays camera(m.camera, m.width, m.height);
  carver.carve_in_front_of_depth(eye, camera, m.world_frame, m.width, m.height, points.xyz, rays);
  if (o.anchor_reach > 0) {
    // Again, marking only the shadowed rays that no solid voxel near a seen surface explains
    // (HullCarver::anchor_near_surfaces): the space behind the pillar that only such rays
    // marked is left empty.
    carver.anchor_near_surfaces(o.anchor_reach);
    for (int i = 0; i < f.grid.size(); ++i) {
      const uint8_t* mask = masks.data() + size_t(i) * pixels;
      for (size_t p = 0; p < pixels; ++p) shadowed[p] = mask[p] == 1;
      carver.mark_shadowed_rays(f.grid.direction(i), points.xyz, shadowed);
    }
    carver.carve_in_front_of_depth(eye, camera, m.world_frame, m.width, m.height, points.xyz, rays);
  }
  return carver.finish();
}

// Every grid frame's visibility through the hull at every pixel ([frame][pixel], 1 lit), by the
// same shadow map relighting uses: the agreement and the never-worse test both read it, so each
// frame's map is made once.
std::vector<uint8_t> hull_lit_frames(const CaptureStack& f, const VisibilityHull& hull,
                                     const SurfacePoints& points) {
  const size_t pixels = f.pixels();
  std::vector<uint8_t> lit(size_t(f.grid.size()) * pixels);
  std::vector<float> visibility;
  for (int i = 0; i < f.grid.size(); ++i) {
    hull_visibility(hull, points.xyz, f.grid.direction(i), nullptr, visibility);
    uint8_t* out = lit.data() + size_t(i) * pixels;
    for (size_t p = 0; p < pixels; ++p) out[p] = visibility[p] > 0.5f;
  }
  return lit;
}

// Per pixel, the share of its significant samples whose visibility through the hull matches
// its mask; -1 where fewer than min_samples are significant or the pixel has no surface.
std::vector<float> hull_agreement(const CaptureStack& f, const std::vector<uint8_t>& masks,
                                  const std::vector<uint8_t>& hull_lit,
                                  const SurfacePoints& points, const ShadowEncodeOptions& o) {
  const long pixels = long(f.pixels());
  std::vector<int> counted(size_t(pixels), 0), agreed(size_t(pixels), 0);
  for (int i = 0; i < f.grid.size(); ++i) {
    const uint8_t* m = masks.data() + size_t(i) * pixels;
    const uint8_t* lit = hull_lit.data() + size_t(i) * pixels;
#pragma omp parallel for schedule(static)
    for (long p = 0; p < pixels; ++p) {
      if (m[p] == 0) continue;
      ++counted[p];
      agreed[p] += bool(lit[p]) == (m[p] == 2) ? 1 : 0;
    }
  }
  std::vector<float> agreement(size_t(pixels), -1.f);
  for (long p = 0; p < pixels; ++p)
    if (!std::isnan(points.xyz[3 * p]) && counted[p] >= o.min_samples)
      agreement[p] = float(agreed[p]) / float(counted[p]);
  return agreement;
}

// Each map's luminance, [k][pixel].
std::vector<float> luminance_maps(const CoefficientMaps& maps) {
  const size_t pixels = maps.pixels();
  std::vector<float> out(size_t(maps.count()) * pixels);
  for (int k = 0; k < maps.count(); ++k)
    for (int c = 0; c < std::min(maps.channels, 3); ++c) {
      const float* m = maps.map(c, k);
      float* o = out.data() + size_t(k) * pixels;
      for (size_t p = 0; p < pixels; ++p) o[p] += kLuma[c] * m[p];
    }
  return out;
}

// Never worse than plain SH on a pixel's own samples: each traced pixel's squared luminance
// error over the captured directions, as the layer relights it (hull visibility × S's SH) and as
// plain SH does (f's SH). V·S drops what lights a pixel inside its shadow (Cycles' bounce light),
// which plain SH keeps: where the pixel's shadowed samples hold such light and plain SH fits
// better by `margin` × N/(N − K) (its in-sample error is biased low by what its K coefficients
// fit of the N samples), the pixel is untraced. Measured (docs/shadows.md, "Never worse"):
// Blender's soft light scene gets its Sun, Spot and square area light back to within 0.3 dB of
// plain SH (from 1-1.4 dB under), the attic and the posts scene keep their figures. Returns how
// many pixels it untraced.
// A pixel's shadowed samples hold light worth keeping when they sum to more than this share of
// its lit ones (the posts scene, POV-Ray without radiosity: none; Cycles' bounce light: more).
constexpr double kLightInShadow = 0.05;

uint64_t untrace_where_plain_fits_better(const CaptureStack& f, const CoefficientMaps& plain,
                                         const CoefficientMaps& s,
                                         const std::vector<uint8_t>& hull_lit, double margin,
                                         std::vector<uint8_t>& traced) {
  const long pixels = long(f.pixels());
  const int K = plain.count();
  const std::vector<float> lum_f = luminance_maps(plain), lum_s = luminance_maps(s);
  std::vector<double> err_layer(size_t(pixels), 0), err_plain(size_t(pixels), 0);
  // Light the capture holds where the hull shadows the pixel, and where it does not.
  std::vector<double> in_shadow(size_t(pixels), 0), in_light(size_t(pixels), 0);
  ShBasis basis(plain.lmax);
  std::vector<float> y(static_cast<size_t>(K));
  for (int i = 0; i < f.grid.size(); ++i) {
    const Vec3 d = f.grid.direction(i);
    basis.eval(float(d.x), float(d.y), float(d.z), y.data());
    const uint8_t* visibility = hull_lit.data() + size_t(i) * pixels;
    const float* frame = f.frame(i);
#pragma omp parallel for schedule(static)
    for (long p = 0; p < pixels; ++p) {
      if (!traced[size_t(p)]) continue;
      float fit_f = 0, fit_s = 0;
      for (int k = 0; k < K; ++k) {
        fit_f += y[size_t(k)] * lum_f[size_t(k) * pixels + p];
        fit_s += y[size_t(k)] * lum_s[size_t(k) * pixels + p];
      }
      const float truth = luminance(frame + 3 * p);
      const double el = (visibility[p] ? fit_s : 0.f) - truth, ep = fit_f - truth;
      err_layer[size_t(p)] += el * el;
      err_plain[size_t(p)] += ep * ep;
      (visibility[p] ? in_light : in_shadow)[size_t(p)] += std::max(truth, 0.f);
    }
  }
  // Plain SH's in-sample error is biased low by as much as its K coefficients fit of the N
  // samples' noise and edges: the margin grows by N / (N − K).
  const int n = f.grid.size();
  margin *= n > K ? double(n) / double(n - K) : 1e30;
  uint64_t untraced = 0;
  for (long p = 0; p < pixels; ++p)
    if (traced[size_t(p)] && in_shadow[size_t(p)] > kLightInShadow * in_light[size_t(p)] &&
        err_layer[size_t(p)] > margin * err_plain[size_t(p)]) {
      traced[size_t(p)] = 0;
      ++untraced;
    }
  return untraced;
}

// Each pixel's ambient visibility (ShadowLayer::ambient): band 0 of the shadowed frames' plain
// SH over band 0 of the unshadowed response, as luminance, in [0, 1] and kAmbientOne where
// untraced. A uniform sky is what band 0 holds; traced through the hull's visibility at a grid
// of sky directions, it came out up to 10 % too bright at contacts and along the outlines of long
// shadows, where the hull lets light through that the frames do not (docs/shadows.md, "Ambient
// visibility"); this ratio is what the frames themselves say.
std::vector<uint8_t> ambient_visibility(const CoefficientMaps& plain, const CoefficientMaps& s,
                                        const std::vector<uint8_t>& traced) {
  const size_t pixels = plain.pixels();
  std::vector<uint8_t> ambient(pixels, uint8_t(kAmbientOne));
  const int channels = std::min(plain.channels, 3);
  for (size_t p = 0; p < pixels; ++p) {
    if (!traced[p]) continue;
    double f0 = 0, s0 = 0;
    for (int c = 0; c < channels; ++c) {
      f0 += kLuma[c] * plain.map(c, 0)[p];
      s0 += kLuma[c] * s.map(c, 0)[p];
    }
    const double a = s0 > 0 ? std::clamp(f0 / s0, 0.0, 1.0) : 1.0;
    ambient[p] = uint8_t(std::lround(a * kAmbientOne));
  }
  return ambient;
}

}  // namespace

ShadowEncoding encode_shadow_layer(const CaptureStack& shadowed, CaptureStack unshadowed,
                                   const Projector& projector, const SurfacePoints& points,
                                   Vec3 eye, const ShadowEncodeOptions& o,
                                   const ProgressFn& progress) {
  check_matching(shadowed, unshadowed);
  if (points.width != shadowed.width || points.height != shadowed.height)
    throw Error(shadowed.dir.string() + ": the shadow layer needs the capture's depth pass");
  ShadowEncoding out;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<uint8_t> masks = unshadowed_and_masks(shadowed, unshadowed, o);
  drop_back_facing(masks, shadowed, points, eye);
  out.layer.hull = carve_hull(shadowed, masks, points, eye, o, progress);
  out.report.hull_seconds = since(t0);
  const VoxelGrid& g = out.layer.hull.grid;
  out.report.hull_nx = g.nx, out.report.hull_ny = g.ny, out.report.hull_nz = g.nz;
  out.report.hull_cell = g.cell;

  t0 = std::chrono::steady_clock::now();
  const std::vector<uint8_t> hull_lit = hull_lit_frames(shadowed, out.layer.hull, points);
  std::vector<float> agreement = hull_agreement(shadowed, masks, hull_lit, points, o);
  out.report.agreement_seconds = since(t0);
  const size_t pixels = shadowed.pixels();
  out.layer.traced.assign(pixels, 0);
  double sum = 0;
  size_t counted = 0;
  for (size_t p = 0; p < pixels; ++p) {
    if (agreement[p] < 0) continue;
    sum += agreement[p];
    ++counted;
    out.layer.traced[p] = agreement[p] >= o.min_agreement;
    out.report.traced_pixels += out.layer.traced[p];
  }
  out.report.pixels = pixels;
  out.report.mean_agreement = counted ? sum / double(counted) : 0;

  CoefficientMaps plain = project_capture(shadowed, projector);
  out.maps = project_capture(unshadowed, projector);  // now holds S
  if (o.never_worse) {
    out.report.plain_fits_better = untrace_where_plain_fits_better(
        shadowed, plain, out.maps, hull_lit, o.plain_fit_margin, out.layer.traced);
    out.report.traced_pixels -= out.report.plain_fits_better;
  }
  const int K = out.maps.count();
  for (int c = 0; c < out.maps.channels; ++c)
    for (int k = 0; k < K; ++k) {
      float* s = out.maps.map(c, k);
      const float* f = plain.map(c, k);
      for (size_t p = 0; p < pixels; ++p)
        if (!out.layer.traced[p]) s[p] = f[p];
    }
  out.layer.ambient = ambient_visibility(plain, out.maps, out.layer.traced);
  return out;
}

}  // namespace plenillum
