// Novel views of a two-plane light field: (s, t) weights, depth-corrected (u, v), blending
// (see lightfield_view.h; docs/lightfield.md, "Novel views").
#include "views/lightfield_view.h"

#include <algorithm>
#include <cmath>

#include "camera/camera_model.h"
#include "util/error.h"
#include "views/blend_taps.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kFixedPointSteps = 12;
// A tap whose converged point is farther along the ray than the nearest tap's, by more than
// this parallax in its view (pixels), sees a surface the novel ray never reaches: it is hidden
// behind a nearer one.
constexpr double kOcclusionParallax = 1.0;

// A view's pinhole camera: its pixel → ray mapping and its projection scales (the inverse,
// ViewFrame::project, is camera_model's perspective pixel_position without clipping to the
// frame: the fixed point may wander outside while it converges).
struct Pinhole {
  CameraModel camera;
  CameraBasis basis;
  CameraVectors vectors;  // POV-Ray's perspective camera vectors, set up once
  int width = 0, height = 0;
  double scale_x = 0, scale_y = 0;  // image units per unit of tangent

  Pinhole(const CameraModel& c, int w, int h)
      : camera(c), basis(camera_basis(c)), vectors(camera_vectors(c, w, h)), width(w), height(h) {
    double t = std::tan(c.fov_deg * kPi / 360);
    scale_x = 0.5 / t * w;  // x0 = tan_x / (2t), px = (x0 + ½)·W
    scale_y = 0.5 / t * w;  // square pixels: the same scale in y
  }
  // CameraRays::ray of a perspective camera, the same arithmetic inline (a call per pixel and
  // its model switch were a tenth of a plan).
  Vec3 ray(double px, double py) const {
    const double x0 = px / width - 0.5, y0 = 0.5 - py / height;
    return normalize(vectors.direction + vectors.right * x0 + vectors.up * y0);
  }
};

// A view's depth as inverse planar depth 1/z (z along the view's forward): affine across the
// image for any plane, so bilinear interpolation of it is exact on planes, and 0 where the ray
// hits nothing (infinitely far, which is what the background is).
std::vector<float> inverse_planar_depth(const Pinhole& c, const std::vector<float>& depth) {
  std::vector<float> out(depth.size());
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      float d = depth[size_t(y) * c.width + x];
      double cosine = dot(c.ray(x + 0.5, y + 0.5), c.basis.forward);
      out[size_t(y) * c.width + x] =
          d >= kNoSurfaceThreshold || !(d > 0) ? 0.f : float(1 / (d * cosine));
    }
  return out;
}

// Inverse planar depth at an image position: bilinear where the four samples are one surface
// (their parallax across `edge_scale` — baseline × focal length in pixels — differs by less
// than a pixel), the nearest sample across a depth edge (never a point between two surfaces).
struct DepthSampler {
  int w, h;
  double edge_scale;
  float operator()(const std::vector<float>& zinv, double px, double py) const {
    double fx = std::clamp(px - 0.5, 0.0, double(w - 1)),
           fy = std::clamp(py - 0.5, 0.0, double(h - 1));
    int x0 = int(fx), y0 = int(fy), x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    double tx = fx - x0, ty = fy - y0;
    float a = zinv[size_t(y0) * w + x0], b = zinv[size_t(y0) * w + x1];
    float c = zinv[size_t(y1) * w + x0], d = zinv[size_t(y1) * w + x1];
    float lo = std::min({a, b, c, d}), hi = std::max({a, b, c, d});
    if ((hi - lo) * edge_scale < 1)
      return float((a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty);
    int nx = tx < 0.5 ? x0 : x1, ny = ty < 0.5 ? y0 : y1;
    return zinv[size_t(ny) * w + nx];
  }
};

// A novel ray in a view's basis (right, up, forward components; unit length).
struct RayInView {
  double r, u, f;
};

// A view seen from the novel eye E, in the view's own basis: the fixed point of a tap works in
// these coordinates, so a step is a few multiply-adds (no ray normalised, no basis change
// repeated, no call). A point E + λ·ray is at d = o + λ·ray from the view's eye; it projects
// to tangents (d_r/d_f, d_u/d_f), and the view's surface at tangents (tx, ty) with inverse
// planar depth w is the point (tx, ty, 1)/w from its eye (Pinhole's mapping, the same numbers).
struct ViewFrame {
  Vec3 right, up, forward;
  double o_r, o_u, o_f;   // E − the view's eye
  double sx, sy, cx, cy;  // image position = (tx·sx + cx, cy − ty·sy)
  double width, height;
  double baseline;        // |E − the view's eye|

  ViewFrame(const Pinhole& c, Vec3 novel_eye)
      : right(c.basis.right), up(c.basis.up), forward(c.basis.forward) {
    const Vec3 o = novel_eye - c.camera.eye;
    o_r = dot(o, right);
    o_u = dot(o, up);
    o_f = dot(o, forward);
    sx = c.scale_x;
    sy = c.scale_y;
    cx = 0.5 * c.width;
    cy = 0.5 * c.height;
    width = c.width;
    height = c.height;
    baseline = length(o);
  }
  RayInView ray(Vec3 d) const { return {dot(d, right), dot(d, up), dot(d, forward)}; }
  // Tangents of E + λ·ray; false behind the view's camera.
  bool tangents(const RayInView& r, double lambda, double& tx, double& ty) const {
    const double df = o_f + lambda * r.f;
    if (df <= 1e-12) return false;
    const double inv = 1 / df;  // one division (their latency is most of a step)
    tx = (o_r + lambda * r.r) * inv;
    ty = (o_u + lambda * r.u) * inv;
    return true;
  }
  // Image position of E + λ·ray (not clipped to the frame); false behind the camera.
  bool project(const RayInView& r, double lambda, double& px, double& py) const {
    double tx, ty;
    if (!tangents(r, lambda, tx, ty)) return false;
    px = tx * sx + cx;
    py = cy - ty * sy;
    return std::isfinite(px) && std::isfinite(py);
  }
  bool inside(double px, double py) const {
    return px >= 0 && px <= width && py >= 0 && py <= height;
  }
};

// The fixed point of a tap: the ray's point → its image position in the view → the view's
// surface point there → that point's distance along the novel ray, from `lambda` (updated).
// Returns whether the view's surface is on the ray: the last step's miss (distance of the
// surface point from the ray ÷ its distance along it) at most `tolerance` (false when no step
// was made).
bool surface_along_ray(const ViewFrame& v, const RayInView& r, const std::vector<float>& zinv,
                       const DepthSampler& sample, double tolerance, double& lambda) {
  double miss2 = INFINITY, along = 1;  // the last step's squared miss and distance along the ray
  for (int step = 0; step < kFixedPointSteps; ++step) {
    double tx, ty;
    if (!v.tangents(r, lambda, tx, ty)) break;
    const double qx = tx * v.sx + v.cx, qy = v.cy - ty * v.sy;
    if (!std::isfinite(qx) || !std::isfinite(qy)) break;
    const float w = sample(zinv, qx, qy);
    // The surface point q − E, in the view's basis; no surface: far along the view's ray.
    const double scale = w > 0 ? 1 / double(w)
                               : double(kNoSurfaceDepth) / std::sqrt(1 + tx * tx + ty * ty);
    const double er = tx * scale - v.o_r, eu = ty * scale - v.o_u, ef = scale - v.o_f;
    const double next = er * r.r + eu * r.u + ef * r.f;
    const double mr = er - r.r * next, mu = eu - r.u * next, mf = ef - r.f * next;
    miss2 = mr * mr + mu * mu + mf * mf;
    along = next;
    const bool settled = std::abs(next - lambda) <= 1e-5 * std::abs(lambda);
    if (next <= 0) break;
    lambda = next;
    if (settled) break;
  }
  // Only the last step's miss is wanted; compared squared (no root, no division).
  const double limit = tolerance * std::max(along, 1e-12);
  return miss2 <= limit * limit;
}

// Continuous camera-plane coordinate along one axis, clamped to the grid.
double grid_coordinate(double offset, double spacing, int views) {
  if (views <= 1 || spacing <= 0) return 0;
  return std::clamp(offset / spacing + 0.5 * (views - 1), 0.0, double(views - 1));
}

struct PlaneTaps {
  int view[kTapsPerPixel];
  double weight[kTapsPerPixel];
};

// Bilinear (s, t) weights of the ray E + λr where its line crosses the camera plane (at E
// itself when E lies on the plane or the ray runs parallel to it).
// The grid's frame, worked out once for a loop over pixels.
struct PlaneGrid {
  const TwoPlaneGeometry& g;
  Vec3 right, up;
  double ds, dt;  // view spacings
  explicit PlaneGrid(const TwoPlaneGeometry& geometry)
      : g(geometry), right(plane_right(g)), up(plane_up(g)), ds(spacing_s(g)), dt(spacing_t(g)) {}
  PlaneTaps taps(Vec3 eye, Vec3 ray) const;
  // An eye on the camera plane (the usual novel camera) gives every ray the taps of the eye.
  bool on_plane(Vec3 eye) const { return std::abs(dot(eye - g.center, g.forward)) <= 1e-12; }
};

PlaneTaps PlaneGrid::taps(Vec3 eye, Vec3 ray) const {
  double height = dot(eye - g.center, g.forward), along = dot(ray, g.forward);
  Vec3 x = eye;
  if (std::abs(height) > 1e-12 && std::abs(along) > 1e-6) x = eye - ray * (height / along);
  double a = grid_coordinate(dot(x - g.center, right), ds, g.views_s);
  double b = grid_coordinate(dot(x - g.center, up), dt, g.views_t);
  int s0 = std::min(int(a), std::max(g.views_s - 2, 0)),
      t0 = std::min(int(b), std::max(g.views_t - 2, 0));
  int s1 = std::min(s0 + 1, g.views_s - 1), t1 = std::min(t0 + 1, g.views_t - 1);
  double ws = a - s0, wt = b - t0;
  PlaneTaps p;
  int ss[4] = {s0, s1, s0, s1}, tt[4] = {t0, t0, t1, t1};
  double w[4] = {(1 - ws) * (1 - wt), ws * (1 - wt), (1 - ws) * wt, ws * wt};
  for (int k = 0; k < 4; ++k) {
    p.view[k] = tt[k] * g.views_s + ss[k];
    p.weight[k] = w[k];
  }
  // A single view along an axis puts the same view in two taps: merge them.
  for (int k = 1; k < 4; ++k)
    for (int j = 0; j < k; ++j)
      if (p.view[j] == p.view[k] && p.weight[k] > 0) {
        p.weight[j] += p.weight[k];
        p.weight[k] = 0;
      }
  return p;
}

// The focal-plane point of the ray (Gortler's uv plane), or a far point along it when the ray
// never meets the plane in front of the camera plane.
double focal_lambda(const TwoPlaneGeometry& g, double focus, Vec3 eye, Vec3 ray) {
  double along = dot(ray, g.forward), height = dot(eye - g.center, g.forward);
  double lambda = along > 1e-6 ? (focus - height) / along : -1;
  return lambda > 0 ? lambda : 1e6 * focus;
}

}  // namespace

CameraModel novel_camera(const TwoPlaneGeometry& g, const NovelView& v) {
  CameraModel c = two_plane_camera(g, v.eye);
  if (v.look_at) c.look_at = *v.look_at;
  if (v.fov_deg > 0) c.fov_deg = v.fov_deg;
  validate_camera_model(c, "novel view");
  return c;
}

std::vector<int> needed_views(const LightField& lf, const NovelView& v) {
  const TwoPlaneGeometry& g = lf.geometry;
  CameraModel cam = novel_camera(g, v);
  int w = v.width > 0 ? v.width : g.width, h = v.height > 0 ? v.height : g.height;
  const Pinhole novel(cam, w, h);
  const PlaneGrid grid(g);
  std::vector<uint8_t> used(lf.views.size(), 0);
  if (grid.on_plane(cam.eye)) {  // one set of taps for the whole view
    const PlaneTaps p = grid.taps(cam.eye, novel.ray(0.5 * w, 0.5 * h));
    for (int k = 0; k < 4; ++k)
      if (p.weight[k] > 0) used[size_t(p.view[k])] = 1;
  } else {
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        PlaneTaps p = grid.taps(cam.eye, novel.ray(x + 0.5, y + 0.5));
        for (int k = 0; k < 4; ++k)
          if (p.weight[k] > 0) mark_shared(used[size_t(p.view[k])]);
      }
  }
  std::vector<int> out;
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) out.push_back(int(i));
  return out;
}

void plan_blend(const LightField& lf, const NovelView& v,
                std::span<const std::vector<float>> depth, BlendPlan& plan) {
  const TwoPlaneGeometry& g = lf.geometry;
  if (depth.size() != lf.views.size() && !depth.empty())
    throw Error("novel view: one depth entry per light-field view expected");
  CameraModel cam = novel_camera(g, v);
  const int width = v.width > 0 ? v.width : g.width, height = v.height > 0 ? v.height : g.height;
  if (width < 1 || height < 1 || width > 65536 || height > 65536)
    throw Error("novel view: size must be 1 to 65536 pixels per side");
  const size_t expected = size_t(g.width) * g.height;
  for (size_t i = 0; i < depth.size(); ++i)
    if (!depth[i].empty() && depth[i].size() != expected)
      throw Error("novel view: the depth of view " + lf.views[i].path + " is not " +
                  std::to_string(g.width) + "x" + std::to_string(g.height));
  std::vector<BlendTap> taps = std::move(plan.taps);  // its memory is reused: no page faults
  plan = BlendPlan{};
  plan.width = width;
  plan.height = height;
  taps.resize(size_t(width) * height * kTapsPerPixel);  // every entry is written below
  plan.taps = std::move(taps);
  const Pinhole novel(cam, width, height);
  const double focus = v.focus_distance > 0 ? v.focus_distance : g.focus_distance;
  auto has_depth = [&](int view) {
    return v.depth_correction && !depth.empty() && !depth[size_t(view)].empty();
  };
  std::vector<Pinhole> pinholes;
  std::vector<ViewFrame> frames;
  for (const auto& view : lf.views) {
    pinholes.emplace_back(two_plane_camera(g, view.eye), g.width, g.height);
    frames.emplace_back(pinholes.back(), cam.eye);
  }
  std::vector<std::vector<float>> zinv(lf.views.size());
  for (size_t i = 0; i < depth.size(); ++i)
    if (has_depth(int(i))) zinv[i] = inverse_planar_depth(pinholes[i], depth[i]);
  // Parallax per unit of inverse depth between neighbouring views, in pixels.
  const double edge_scale = std::max(spacing_s(g), spacing_t(g)) * pinholes.front().scale_x;
  const DepthSampler sampler{g.width, g.height, edge_scale};
  const PlaneGrid grid(g);
  const bool same_taps = grid.on_plane(cam.eye);
  const PlaneTaps eye_taps = grid.taps(cam.eye, novel.ray(0.5 * width, 0.5 * height));
  const double pixel_angle = 2 * std::tan(g.fov_deg * kPi / 360) / g.width;
  const double parallax_scale = pinholes.front().scale_x;
  long occluded = 0, unresolved = 0, outside = 0, corrected = 0;

#pragma omp parallel for schedule(dynamic, 4) reduction(+ : occluded, unresolved, outside, corrected)
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Vec3 ray = novel.ray(x + 0.5, y + 0.5);
      const PlaneTaps p = same_taps ? eye_taps : grid.taps(cam.eye, ray);
      const double lambda_f = focal_lambda(g, focus, cam.eye, ray);
      double lambda[4], px[4], py[4];
      bool ok[4] = {false, false, false, false}, resolved[4] = {false, false, false, false};
      double nearest = INFINITY;
      for (int k = 0; k < 4; ++k) {
        if (p.weight[k] <= 0) continue;
        const ViewFrame& f = frames[size_t(p.view[k])];
        const RayInView r = f.ray(ray);
        // The first tap starts at the focal plane; the others where a tap already found the
        // surface (they then settle in a step or two instead of a dozen).
        lambda[k] = std::isfinite(nearest) ? nearest : lambda_f;
        if (has_depth(p.view[k])) {
          resolved[k] = surface_along_ray(f, r, zinv[size_t(p.view[k])], sampler,
                                          1.5 * pixel_angle, lambda[k]);
          if (resolved[k])
            nearest = std::min(nearest, lambda[k]);
          else
            ++unresolved;
          ++corrected;
        } else {
          resolved[k] = true;
        }
        ok[k] = f.project(r, lambda[k], px[k], py[k]) && f.inside(px[k], py[k]);
        if (!ok[k]) ++outside;
      }
      // Hidden taps: farther than the nearest agreed surface by more than a pixel of parallax.
      bool hidden[4] = {false, false, false, false};
      for (int k = 0; k < 4; ++k) {
        if (!ok[k] || p.weight[k] <= 0 || !has_depth(p.view[k]) || !resolved[k]) continue;
        const double baseline = frames[size_t(p.view[k])].baseline;
        const double parallax = (1 / nearest - 1 / lambda[k]) * baseline * parallax_scale;
        hidden[k] = parallax > kOcclusionParallax;
      }
      double total = 0;
      bool any_resolved = false;
      for (int k = 0; k < 4; ++k) any_resolved = any_resolved || (ok[k] && resolved[k]);
      bool use[4];
      for (int k = 0; k < 4; ++k) {
        use[k] = ok[k] && p.weight[k] > 0 && !(any_resolved && !resolved[k]);
        if (use[k] && hidden[k]) {
          ++occluded;
          use[k] = false;
        }
        if (use[k]) total += p.weight[k];
      }
      BlendTap* out = &plan.taps[(size_t(y) * width + x) * kTapsPerPixel];
      for (int k = 0; k < 4; ++k)
        out[k] = use[k] && total > 0
                     ? BlendTap{p.view[k], float(px[k]), float(py[k]), float(p.weight[k] / total)}
                     : BlendTap{};
    }
  plan.depth_corrected = corrected > 0;
  plan.taps_occluded = occluded;
  plan.taps_unresolved = unresolved;
  plan.taps_outside = outside;
}

BlendPlan plan_blend(const LightField& lf, const NovelView& v,
                     std::span<const std::vector<float>> depth) {
  BlendPlan plan;
  plan_blend(lf, v, depth, plan);
  return plan;
}

Image blend_views(const BlendPlan& plan, std::span<const Image> views) {
  Image out(plan.width, plan.height, 3);
  struct Source {  // a view's pixels, or null when it was not relit
    const float* pixels;
    int width, height, channels;
  };
  std::vector<Source> sources;
  for (const Image& im : views)
    sources.push_back({im.channels >= 3 && !im.pixels.empty() ? im.pixels.data() : nullptr,
                       im.width, im.height, im.channels});
  std::atomic<int> missing{-1};  // a view the plan samples that was not relit
#pragma omp parallel for schedule(static)
  for (int y = 0; y < plan.height; ++y)
    for (int x = 0; x < plan.width; ++x) {
      const BlendTap* taps = &plan.taps[(size_t(y) * plan.width + x) * kTapsPerPixel];
      float acc[3] = {0, 0, 0};
      for (int k = 0; k < kTapsPerPixel; ++k) {
        const BlendTap& t = taps[k];
        if (t.view < 0) continue;
        if (size_t(t.view) >= sources.size() || !sources[size_t(t.view)].pixels) {
          missing = t.view;
          continue;
        }
        const Source& im = sources[size_t(t.view)];
        const TapFootprint f = tap_footprint(t, im.width, im.height);
        const size_t stride = size_t(im.width) * im.channels;
        const float* top = im.pixels + size_t(f.y0) * stride;
        const float* bottom = im.pixels + size_t(f.y1) * stride;
        const size_t a = size_t(f.x0) * im.channels, b = size_t(f.x1) * im.channels;
        for (int c = 0; c < 3; ++c) {
          const float upper = top[a + c] * (1 - f.tx) + top[b + c] * f.tx;
          const float lower = bottom[a + c] * (1 - f.tx) + bottom[b + c] * f.tx;
          acc[c] += t.weight * (upper * (1 - f.ty) + lower * f.ty);
        }
      }
      float* o = &out.pixels[(size_t(y) * plan.width + x) * 3];
      o[0] = acc[0];
      o[1] = acc[1];
      o[2] = acc[2];
    }
  if (missing >= 0)
    throw Error("novel view: the plan samples view " + std::to_string(missing.load()) +
                ", which was not relit");
  return out;
}

}  // namespace plenillum
