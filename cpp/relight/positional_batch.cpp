// add_emitters (positional.h) in batches of consecutive pixels, structure-of-arrays: per batch
// and emitter, the light directions and factors (falloff, cone; slides per lit pixel), then the
// SH basis of the whole batch by the trig-free recurrence of sh/basis.h with the factor folded
// into its seed, summed over emitters into per-pixel weights; then one pass over the maps for
// all emitters. The loops are plain fixed-length loops over the batch that the compiler
// vectorises (checked with -fopt-info-vec); the batch code is built twice, generic x86-64 and
// AVX2/FMA, chosen once at run time like relight_kernel.cpp.
//
// Built with -fno-math-errno -fno-trapping-math (cpp/CMakeLists.txt): g++ 12 vectorises neither
// sqrt nor a select on a float comparison otherwise. Nothing here reads errno or FP exceptions.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "relight/emitter_factor.h"
#include "relight/positional.h"
#include "shadow/shadow_layer.h"
#include "util/error.h"

namespace plenillum {

namespace {

constexpr int B = 64;  // pixels per batch: directions, factors and basis stay in L1
// Batches per block: the weights of a block ([c][k][pixel], ≤ 300 KB at l_max 4) stay in L2, and
// each map is read in 4 KB runs, long enough for the hardware prefetcher.
constexpr int kBatches = 16;
constexpr int kBlock = B * kBatches;

#define PLENILLUM_ALWAYS_INLINE inline __attribute__((always_inline))

// ShBasis's recurrence factors (sh/basis.cpp, same formulas) as floats.
struct Recurrence {
  int lmax = 0, count = 0;
  float y00 = 0;
  std::vector<float> diag, a, b;
  explicit Recurrence(int l) : lmax(l), count((l + 1) * (l + 1)), diag(l + 1), a(count), b(count) {
    y00 = float(1.0 / std::sqrt(4 * std::numbers::pi));
    for (int m = 1; m <= l; ++m) diag[m] = float(-std::sqrt((2.0 * m + 1) / (2.0 * m)));
    for (int m = 0; m <= l; ++m)
      for (int j = m + 1; j <= l; ++j) {
        double l2 = double(j) * j, m2 = double(m) * m, lm1 = j - 1.0;
        a[sh_index(j, m)] = float(std::sqrt((4 * l2 - 1) / (l2 - m2)));
        b[sh_index(j, m)] =
            j == m + 1 ? 0.f : float(std::sqrt((lm1 * lm1 - m2) / (4 * lm1 * lm1 - 1)));
      }
  }
};

// Grey: every emitter's colour is a multiple of one colour and none has a slide, so the weights
// are one set per pixel ([k][i]) scaled by that colour at the end; else one set per channel.
struct ColourPlan {
  bool grey = true;
  float base[3] = {1, 1, 1};
  std::vector<float> scale;  // grey: emitter e's colour = scale[e]·base
};

ColourPlan plan_colours(std::span<const Emitter> emitters) {
  ColourPlan plan;
  plan.scale.assign(emitters.size(), 0.f);
  int ref = -1, j = 0;
  for (size_t e = 0; e < emitters.size(); ++e) {
    const float* rgb = emitters[e].rgb;
    if (emitters[e].slide) plan.grey = false;
    float big = std::max({std::abs(rgb[0]), std::abs(rgb[1]), std::abs(rgb[2])});
    if (big == 0.f) continue;  // scale 0: lights nothing
    if (ref < 0) {
      ref = int(e);
      std::copy(rgb, rgb + 3, plan.base);
      j = int(std::max_element(plan.base, plan.base + 3,
                               [](float u, float v) { return std::abs(u) < std::abs(v); }) -
              plan.base);
    }
    float s = rgb[j] / plan.base[j];
    for (int c = 0; c < 3; ++c)
      if (std::abs(rgb[c] - s * plan.base[c]) > 1e-6f * big) plan.grey = false;
    plan.scale[e] = s;
  }
  return plan;
}

struct Job {
  const CoefficientMaps* maps;
  std::span<const Emitter> emitters;
  const SurfacePoints* points;
  Image* out;
  const uint8_t* mask;
  const ShadowLayer* shadows;  // null: the maps' own (captured) shadows
  const uint8_t* visible;      // with shadows: [emitter][pixel], 0 where its shadow ray is blocked
  const Recurrence* rec;
  const ColourPlan* plan;
  int channels;
  long pixels;
};

// One thread's scratch: the batch's surface points, per-emitter directions and factors, the
// basis, and the summed weights.
struct Scratch {
  std::vector<float> buf;
  float *x, *y, *z, *valid, *dx, *dy, *dz, *d2, *f, *col, *pmm, *cm, *sm, *p, *pp, *basis, *w;
  float *gx, *gy, *gz, *gf;  // a group's light-weighted direction sum and summed factor
  const float* zeros;
  explicit Scratch(int count) {
    buf.assign(size_t(B) * (21 + count) + size_t(3) * count * kBlock + kBlock, 0.f);
    float* q = buf.data();
    for (float** v : {&x, &y, &z, &valid, &dx, &dy, &dz, &d2, &f, &pmm, &cm, &sm, &p, &pp, &gx,
                      &gy, &gz, &gf}) {
      *v = q;
      q += B;
    }
    col = q;  // [3][B]
    q += 3 * B;
    basis = q;  // [count][B]
    q += size_t(count) * B;
    w = q;  // [3][count][kBlock] (grey: [count][kBlock])
    q += size_t(3) * count * kBlock;
    zeros = q;  // [kBlock], the weights of the missing maps of a last group of four
  }
};

// This thread's scratch for `count` SH terms, kept between relights: a fresh ~300 KB buffer
// per thread and call is an mmap and its page faults, which cost a live preview's 1024x512
// relight more than the relight itself (the zeros region is never written, so reuse is safe).
Scratch& thread_scratch(int count) {
  static thread_local std::unique_ptr<Scratch> kept;
  static thread_local int kept_count = -1;
  if (!kept || kept_count != count) {
    kept = std::make_unique<Scratch>(count);
    kept_count = count;
  }
  return *kept;
}

// Surface points of pixels p0 … p0+n−1 into SoA; lanes without a surface (or masked, or past
// the end) get valid 0 (their point may be NaN). False when no lane is valid.
PLENILLUM_ALWAYS_INLINE bool load_points(const Job& job, long p0, long n, Scratch& s) {
  const float* __restrict xyz = job.points->xyz.data() + p0 * 3;
  const uint8_t* mask = job.mask ? job.mask + p0 : nullptr;
  float* __restrict valid = s.valid;
  float* __restrict x = s.x;
  float* __restrict y = s.y;
  float* __restrict z = s.z;
  if (n == B && !mask) {
    float lanes = 0;
    for (int i = 0; i < B; ++i) {
      float px = xyz[i * 3], py = xyz[i * 3 + 1], pz = xyz[i * 3 + 2];
      float ok = float(px == px);  // not NaN: the ray hit something
      valid[i] = ok;
      x[i] = px;  // NaN lanes stay NaN: emitter_lanes selects them away
      y[i] = py;
      z[i] = pz;
      lanes += ok;
    }
    return lanes > 0;
  }
  int lanes = 0;
  for (int i = 0; i < B; ++i) {
    bool ok = i < n && !std::isnan(xyz[i * 3]) && (!mask || mask[i]);
    valid[i] = ok ? 1.f : 0.f;
    x[i] = ok ? xyz[i * 3] : 0.f;
    y[i] = ok ? xyz[i * 3 + 1] : 0.f;
    z[i] = ok ? xyz[i * 3 + 2] : 0.f;
    lanes += ok ? 1 : 0;
  }
  return lanes > 0;
}

// Unit directions from the lanes' points towards (ex, ey, ez), distance² (1 where unlit) and
// f = scale where lit, 0 where not (no surface, or the light at the point). Branch-free.
PLENILLUM_ALWAYS_INLINE void directions(float ex, float ey, float ez, float scale,
                                        const float* __restrict x, const float* __restrict y,
                                        const float* __restrict z, const float* __restrict valid,
                                        float* __restrict dx, float* __restrict dy,
                                        float* __restrict dz, float* __restrict d2v,
                                        float* __restrict f) {
  for (int i = 0; i < B; ++i) {
    float ux = ex - x[i], uy = ey - y[i], uz = ez - z[i];
    float d2 = ux * ux + uy * uy + uz * uz;
    float ok = valid[i] * float(d2 >= 1e-20f);  // 1 or 0
    float d2s = ok != 0.f ? d2 : 1.f;
    float inv = 1.f / std::sqrt(d2s);
    dx[i] = ok != 0.f ? ux * inv : 0.f;
    dy[i] = ok != 0.f ? uy * inv : 1.f;
    dz[i] = ok != 0.f ? uz * inv : 0.f;
    d2v[i] = d2s;
    f[i] = ok * scale;
  }
}

// Directions towards emitter e, its distance², and its factor f (0 where it lights nothing),
// times `scale`; per-lane colours into col when the plan is not grey. False when no lane is lit.
PLENILLUM_ALWAYS_INLINE bool emitter_lanes(const Emitter& e, float scale, bool grey, Scratch& s) {
  float* __restrict dx = s.dx;
  float* __restrict dy = s.dy;
  float* __restrict dz = s.dz;
  float* __restrict d2v = s.d2;
  float* __restrict f = s.f;
  directions(e.pos[0], e.pos[1], e.pos[2], scale, s.x, s.y, s.z, s.valid, dx, dy, dz, d2v, f);
  if (e.falloff == Falloff::inverse_square)
    for (int i = 0; i < B; ++i) f[i] /= d2v[i] + e.soften;
  if (e.falloff == Falloff::povray_fade)
    for (int i = 0; i < B; ++i)
      if (f[i] != 0.f) f[i] *= detail::falloff_factor(e, d2v[i], std::sqrt(d2v[i]));
  if (e.cone) {
    const float lo = e.cos_outer, hi = e.cos_inner, inv_range = hi > lo ? 1.f / (hi - lo) : 0.f;
    const float ax = e.axis[0], ay = e.axis[1], az = e.axis[2];
    for (int i = 0; i < B; ++i) {  // POV-Ray's cubic edge between the outer and inner cones
      float c = -(dx[i] * ax + dy[i] * ay + dz[i] * az);
      float t = std::min(std::max((c - lo) * inv_range, 0.f), 1.f);
      float edge = c >= hi ? 1.f : (c < lo ? 0.f : (3 - 2 * t) * t * t);
      f[i] = c > 0 ? f[i] * edge : 0.f;
      d2v[i] = c;  // kept for the tightness below
    }
    // Tightness 1 (Blender's spots, every one-sided area sample) is a product: std::pow per
    // lane does not vectorise and was most of an area light's cost.
    if (e.tightness == 1.f)
      for (int i = 0; i < B; ++i) f[i] *= d2v[i];
    else if (e.tightness > 0)
      for (int i = 0; i < B; ++i)
        if (f[i] != 0.f) f[i] *= std::pow(d2v[i], e.tightness);
  }
  if (!grey) {
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < B; ++i) s.col[c * B + i] = e.rgb[c];
    if (e.slide)
      for (int i = 0; i < B; ++i) {
        if (f[i] == 0.f) continue;
        const float x[3] = {s.x[i], s.y[i], s.z[i]};
        float rgb[3];
        if (!detail::slide_factor(e, x, rgb)) {
          f[i] = 0.f;
          continue;
        }
        for (int c = 0; c < 3; ++c) s.col[c * B + i] *= rgb[c];
      }
  }
  int lit = 0;
  for (int i = 0; i < B; ++i) lit += f[i] != 0.f ? 1 : 0;
  return lit > 0;
}

// Zeroes the factor of lanes in emitter e's shadow (job.visible). False when no lane is lit any
// more.
bool shadow_lanes(const Job& job, long q0, size_t e, Scratch& s) {
  const uint8_t* visible = job.visible + e * size_t(job.pixels) + q0;
  int lit = 0;
  for (int i = 0; i < B; ++i) {
    if (s.f[i] == 0.f) continue;
    if (!visible[i]) {
      s.f[i] = 0.f;
      continue;
    }
    ++lit;
  }
  return lit > 0;
}

// A group of n emitters from `first` (Emitter::group) as one: each member's directions and
// factors (emitter_lanes), summed into f = Σ f_j and d = normalize(Σ f_j·d_j), which the basis
// then takes as one emitter's. The members' colours are one light's, so col is any member's.
// With a shadow layer (a group that keeps shadows), each member's shadow cuts its factors first.
// False when no lane is lit.
PLENILLUM_ALWAYS_INLINE bool group_lanes(const Job& job, long q0, size_t first, size_t n,
                                         bool grey, Scratch& s) {
  float* __restrict gx = s.gx;
  float* __restrict gy = s.gy;
  float* __restrict gz = s.gz;
  float* __restrict gf = s.gf;
  for (int i = 0; i < B; ++i) gx[i] = gy[i] = gz[i] = gf[i] = 0.f;
  bool any = false;
  for (size_t e = first; e < first + n; ++e) {
    const float scale = grey ? job.plan->scale[e] : 1.f;
    if ((scale == 0.f && grey) || !emitter_lanes(job.emitters[e], scale, grey, s)) continue;
    if (job.shadows && !shadow_lanes(job, q0, e, s)) continue;
    any = true;
    for (int i = 0; i < B; ++i) {
      gx[i] += s.f[i] * s.dx[i];
      gy[i] += s.f[i] * s.dy[i];
      gz[i] += s.f[i] * s.dz[i];
      gf[i] += s.f[i];
    }
  }
  if (!any) return false;
  for (int i = 0; i < B; ++i) {
    float len2 = gx[i] * gx[i] + gy[i] * gy[i] + gz[i] * gz[i];
    float ok = float(len2 > 0.f);
    float inv = 1.f / std::sqrt(ok != 0.f ? len2 : 1.f);
    s.dx[i] = ok != 0.f ? gx[i] * inv : 0.f;
    s.dy[i] = ok != 0.f ? gy[i] * inv : 1.f;
    s.dz[i] = ok != 0.f ? gz[i] * inv : 0.f;
    s.f[i] = ok * gf[i];
  }
  return true;
}

// basis[k][i] = f[i]·Y_k(d[i]): the recurrence of ShBasis::eval across the batch, f in its seed.
PLENILLUM_ALWAYS_INLINE void batch_basis(const Recurrence& r, Scratch& s) {
  float* __restrict pmm = s.pmm;
  float* __restrict cm = s.cm;
  float* __restrict sm = s.sm;
  float* __restrict p = s.p;
  float* __restrict pp = s.pp;
  const float* __restrict x = s.dx;
  const float* __restrict y = s.dy;
  const float* __restrict z = s.dz;
  float* __restrict out = s.basis;
  const float sqrt2 = float(std::numbers::sqrt2);
  for (int i = 0; i < B; ++i) {
    pmm[i] = r.y00 * s.f[i];
    cm[i] = 1.f;
    sm[i] = 0.f;
  }
  for (int m = 0; m <= r.lmax; ++m) {
    if (m > 0) {
      const float dm = r.diag[m];
      for (int i = 0; i < B; ++i) {
        pmm[i] *= dm;
        float c = cm[i] * x[i] - sm[i] * z[i];
        sm[i] = cm[i] * z[i] + sm[i] * x[i];
        cm[i] = c;
      }
    }
    for (int l = m; l <= r.lmax; ++l) {
      if (l == m) {
        for (int i = 0; i < B; ++i) {
          pp[i] = 0.f;
          p[i] = pmm[i];
        }
      } else {
        const float a = r.a[sh_index(l, m)], b = r.b[sh_index(l, m)];
        for (int i = 0; i < B; ++i) {
          float next = a * (y[i] * p[i] - b * pp[i]);
          pp[i] = p[i];
          p[i] = next;
        }
      }
      if (m == 0) {
        float* __restrict o = out + size_t(sh_index(l, 0)) * B;
        for (int i = 0; i < B; ++i) o[i] = p[i];
      } else {
        float* __restrict oc = out + size_t(sh_index(l, m)) * B;
        float* __restrict os = out + size_t(sh_index(l, -m)) * B;
        for (int i = 0; i < B; ++i) {
          oc[i] = sqrt2 * p[i] * cm[i];
          os[i] = sqrt2 * p[i] * sm[i];
        }
      }
    }
  }
}

// The weights of batch `sub` of the block (+)= this emitter's basis: grey w[k][pixel]; otherwise
// w[c][k][pixel] times the per-lane colours.
PLENILLUM_ALWAYS_INLINE void add_weights(int count, int channels, bool grey, bool first, int sub,
                                         Scratch& s) {
  for (int c = 0; c < (grey ? 1 : channels); ++c)
    for (int k = 0; k < count; ++k) {
      const float* __restrict col = s.col + c * B;
      const float* __restrict yk = s.basis + size_t(k) * B;
      float* __restrict wk = s.w + (size_t(c) * count + k) * kBlock + sub * B;
      if (grey && first)
        for (int i = 0; i < B; ++i) wk[i] = yk[i];
      else if (grey)
        for (int i = 0; i < B; ++i) wk[i] += yk[i];
      else if (first)
        for (int i = 0; i < B; ++i) wk[i] = col[i] * yk[i];
      else
        for (int i = 0; i < B; ++i) wk[i] += col[i] * yk[i];
    }
}

PLENILLUM_ALWAYS_INLINE void zero_weights(int count, int channels, bool grey, int sub,
                                          Scratch& s) {
  for (int c = 0; c < (grey ? 1 : channels); ++c)
    for (int k = 0; k < count; ++k)
      std::fill_n(s.w + (size_t(c) * count + k) * kBlock + sub * B, B, 0.f);
}

// out(p0 + i, c) += colour_c · Σ_k w[c][k][i]·map(c, k)[p0 + i] over the block's n pixels: the
// maps streamed once for every emitter.
PLENILLUM_ALWAYS_INLINE void dot_maps(const Job& job, long p0, long n, bool grey, Scratch& s) {
  const int count = job.rec->count;
  float* dst = job.out->pixels.data() + p0 * 3;
  for (int c = 0; c < job.channels; ++c) {
    alignas(32) float acc[kBlock];
    const float* wc = s.w + (grey ? 0 : size_t(c) * count * kBlock);
    float* __restrict a = acc;
    for (int k = 0; k < count; k += 4) {  // four maps per pass: more reads in flight
      const int left = std::min(4, count - k);
      const float* __restrict m0 = job.maps->map(c, k) + p0;
      const float* __restrict m1 = left > 1 ? job.maps->map(c, k + 1) + p0 : m0;
      const float* __restrict m2 = left > 2 ? job.maps->map(c, k + 2) + p0 : m0;
      const float* __restrict m3 = left > 3 ? job.maps->map(c, k + 3) + p0 : m0;
      const float* __restrict w0 = wc + size_t(k) * kBlock;
      const float* __restrict w1 = left > 1 ? w0 + kBlock : s.zeros;
      const float* __restrict w2 = left > 2 ? w0 + 2 * kBlock : s.zeros;
      const float* __restrict w3 = left > 3 ? w0 + 3 * kBlock : s.zeros;
      if (k == 0)
        for (long i = 0; i < n; ++i)
          a[i] = w0[i] * m0[i] + w1[i] * m1[i] + w2[i] * m2[i] + w3[i] * m3[i];
      else
        for (long i = 0; i < n; ++i)
          a[i] += w0[i] * m0[i] + w1[i] * m1[i] + w2[i] * m2[i] + w3[i] * m3[i];
    }
    const float scale = grey ? job.plan->base[c] : 1.f;
    for (long i = 0; i < n; ++i) dst[i * 3 + c] += scale * acc[i];
  }
}

// One block: each batch's emitters summed into the block's weights, then the maps once.
PLENILLUM_ALWAYS_INLINE void relight_block(const Job& job, long p0, Scratch& s) {
  const long n = std::min<long>(kBlock, job.pixels - p0);
  const bool grey = job.plan->grey;
  const int count = job.rec->count;
  bool block_lit = false;
  bool batch_lit[kBatches] = {};
  for (int sub = 0; sub * B < n; ++sub) {
    const long q0 = p0 + sub * B;
    if (!load_points(job, q0, std::min<long>(B, n - sub * B), s)) continue;
    for (size_t e = 0; e < job.emitters.size();) {
      const Emitter& head = job.emitters[e];
      const size_t group =
          job.shadows && !head.group_keeps_shadows ? 1 : size_t(std::max(1, head.group));
      if (group > 1) {  // shares one basis: an area light's estimate, a sphere light
        const bool lit =
            group_lanes(job, q0, e, std::min(group, job.emitters.size() - e), grey, s);
        e += group;
        if (!lit) continue;
      } else {
        const float scale = grey ? job.plan->scale[e] : 1.f;
        const size_t at = e++;
        if (scale == 0.f && grey) continue;
        if (!emitter_lanes(job.emitters[at], scale, grey, s)) continue;
        if (job.shadows && !shadow_lanes(job, q0, at, s)) continue;
      }
      batch_basis(*job.rec, s);
      add_weights(count, job.channels, grey, !batch_lit[sub], sub, s);
      batch_lit[sub] = true;
    }
    block_lit = block_lit || batch_lit[sub];
  }
  if (!block_lit) return;  // nothing lit: neither the maps nor the output are touched
  for (int sub = 0; sub * B < n; ++sub)
    if (!batch_lit[sub]) zero_weights(count, job.channels, grey, sub, s);
  dot_maps(job, p0, n, grey, s);
}

void relight_block_generic(const Job& job, long p0, Scratch& s) { relight_block(job, p0, s); }

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) void relight_block_avx2(const Job& job, long p0,
                                                            Scratch& s) {
  relight_block(job, p0, s);
}
bool use_avx2() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

// Whether emitter e can light x at all (a spot's outer cone, a projector's frustum): elsewhere
// its shadow ray need not be marched.
bool may_light(const Emitter& e, const float* x) {
  const float q[3] = {x[0] - e.pos[0], x[1] - e.pos[1], x[2] - e.pos[2]};
  const float len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (!(len > 0)) return true;
  const float along = (q[0] * e.axis[0] + q[1] * e.axis[1] + q[2] * e.axis[2]) / len;
  if (e.cone && along < e.cos_outer - 1e-4f) return false;
  if (e.slide) {
    float rgb[3];
    return detail::slide_factor(e, x, rgb);
  }
  return true;
}

// Each emitter's visibility at every pixel ([emitter][pixel]; 1 at untraced, masked or empty
// pixels). Shadows are coherent across pixels, so the shadow ray is marched (point_light_clear)
// at every other pixel of every other row first; a pixel between them copies their answer when
// the (up to) four around it agree and lie on its own surface (within kSameSurface voxels),
// and is marched itself otherwise: near a shadow's edge, at depth edges, along the image's
// border.
constexpr double kSameSurface = 4;
std::vector<uint8_t> emitter_visibility(const ShadowLayer& layer, const SurfacePoints& points,
                                        std::span<const Emitter> emitters, const uint8_t* mask) {
  const int W = points.width, H = points.height;
  const size_t pixels = size_t(W) * H;
  const std::vector<float> normals =
      surface_normals(layer.hull, points.xyz, points.width, points.height, points.eye);
  std::vector<uint8_t> visible(pixels * emitters.size(), 1);
  const float near2 = float(kSameSurface * layer.hull.grid.cell * kSameSurface * layer.hull.grid.cell);
  auto wanted = [&](size_t p) {
    return layer.traced[p] && (!mask || mask[p]) && !std::isnan(points.xyz[3 * p]);
  };
  for (size_t e = 0; e < emitters.size(); ++e) {
    uint8_t* v = visible.data() + e * pixels;
    const Emitter& em = emitters[e];
    if (!em.casts_shadows) continue;  // visible everywhere
    // 0 blocked, 1 clear, kUnlit: the emitter lights nothing there (no evidence for others).
    constexpr uint8_t kUnlit = 2;
    auto march = [&](size_t p) {
      const float* x = points.xyz.data() + 3 * p;
      v[p] = !may_light(em, x) ? kUnlit
                               : point_light_clear(layer.hull, x, em.pos, normals.data() + 3 * p);
    };
#pragma omp parallel for schedule(dynamic, 4)
    for (int y = 0; y < H; y += 2)
      for (int x = 0; x < W; x += 2)
        if (wanted(size_t(y) * W + x)) march(size_t(y) * W + x);
#pragma omp parallel for schedule(dynamic, 8)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if ((x % 2 == 0 && y % 2 == 0) || !wanted(size_t(y) * W + x)) continue;
        const size_t p = size_t(y) * W + x;
        const float* xp = points.xyz.data() + 3 * p;
        const int x0 = x & ~1, y0 = y & ~1;
        int found = 0, lit = 0;
        bool same = true;
        for (int yy = y0; yy <= y0 + 2 && same; yy += 2)
          for (int xx = x0; xx <= x0 + 2 && same; xx += 2) {
            if ((xx != x0 && x % 2 == 0) || (yy != y0 && y % 2 == 0)) continue;  // on its row/column
            if (xx >= W || yy >= H) continue;
            const size_t q = size_t(yy) * W + xx;
            if (!wanted(q) || v[q] == kUnlit) {
              same = false;
              continue;
            }
            const float* xq = points.xyz.data() + 3 * q;
            const float dx = xq[0] - xp[0], dy = xq[1] - xp[1], dz = xq[2] - xp[2];
            same = dx * dx + dy * dy + dz * dz <= near2;
            ++found, lit += v[q];
          }
        if (same && found >= 2 && (lit == 0 || lit == found))
          v[p] = uint8_t(lit > 0);
        else
          march(p);
      }
#pragma omp parallel for schedule(static)
    for (long p = 0; p < long(pixels); ++p) v[p] = v[p] == kUnlit ? 1 : v[p];
  }
  return visible;
}

}  // namespace

void add_emitters(const CoefficientMaps& maps, std::span<const Emitter> emitters,
                  const SurfacePoints& points, Image& out, const uint8_t* mask,
                  const ShadowLayer* shadows) {
  if (emitters.empty()) return;
  check_emitter_inputs(maps, points, out);
  const Recurrence rec(maps.lmax);
  const ColourPlan plan = plan_colours(emitters);
  if (shadows && shadows->traced.size() != maps.pixels())
    throw Error("shadow layer: its selector does not match the maps' pixels");
  const std::vector<uint8_t> visible =
      shadows ? emitter_visibility(*shadows, points, emitters, mask) : std::vector<uint8_t>();
  const Job job{&maps, emitters, &points, &out, mask, shadows, visible.data(), &rec, &plan,
                std::min(maps.channels, 3), long(maps.pixels())};
  const long blocks = (job.pixels + kBlock - 1) / kBlock;
#if defined(__x86_64__)
  const bool avx2 = use_avx2();
#else
  const bool avx2 = false;
#endif
#pragma omp parallel
  {
    Scratch& scratch = thread_scratch(rec.count);
#pragma omp for schedule(dynamic, 1)
    for (long b = 0; b < blocks; ++b) {
#if defined(__x86_64__)
      if (avx2) {
        relight_block_avx2(job, b * kBlock, scratch);
        continue;
      }
#endif
      relight_block_generic(job, b * kBlock, scratch);
    }
  }
}

}  // namespace plenillum
