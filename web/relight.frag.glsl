#version 300 es
// The core's relight kernel on the GPU, written at the panorama's own resolution into a float
// target, pixel (x, y) of the image (y down) at fragment (x, y). For every pixel and channel:
// radiance = Σ_k W_c[k]·c_k, the weighted sum of the SH coefficient maps, with
// - the distant lights (directional, environment) folded into one weight vector per channel
//   on the page with the core's formulas (sh.js; cpp/relight/relight.cpp, environment.cpp);
// - each point or spot light adding f(x)·radiance·Y_k(L(x)) for the direction L(x) from the
//   pixel's surface point x = eye + ray·depth towards it (the seed's eq. 6; the core's
//   cpp/relight/positional.cpp and emitter_factor.h: falloff, POV-Ray's spot cone).
//
// The planes arrive as the export wrote them (cpp/export/web_planes.h): plane 0 holds c0 through
// a power curve, c0 = s0·t^γ; plane k ≥ 1 the ratio c_k / c0 = s_k·(255t − 128)/127. So
// Σ_k W_k c_k = c0·(W_0 + Σ_{k≥1} W_k r_k); for the distant weights the page folds s_k·255/127
// into u_weights[k] and W_0 − Σ W_k s_k·128/127 into u_bias: one multiply-add per coefficient.
// A later per-pixel visibility factor (hard shadows) multiplies `sum` as one more texture. The
// static layer, when the export has one, is added last, as the core's add_static_layer does.
//
// The page compiles it twice, with POSITIONAL 0 and 1 defined after the first line: the
// positional code, even unused, makes a software rasteriser's every pixel slower.
precision highp float;
precision highp int;
precision highp sampler2DArray;

#define MAX_COEFFS 100
#define MAX_EMITTERS 8
uniform sampler2DArray u_planes;  // RGBA8, one layer per coefficient
uniform int u_lmax;
uniform int u_count;              // (l_max + 1)²
uniform vec3 u_scale0;            // s0 per channel
uniform float u_gamma;            // the DC curve's γ
uniform vec3 u_bias;
uniform vec3 u_weights[MAX_COEFFS];  // index 0 unused
// The static layer (what the scene shows without the grid light, cpp/relight/static_layer.h),
// added to the relit sum; plane 0's power curve: u_static_scale·t^γ. u_static_on 0: left out
// (the CLI's --no-static-layer), or the export has none.
uniform sampler2D u_static;
uniform vec3 u_static_scale;
uniform int u_static_on;

out vec4 o_radiance;

#if POSITIONAL
uniform vec3 u_scale[MAX_COEFFS];  // s_k per channel
// Positional lights, core frame.
uniform int u_emitters;
uniform vec3 u_em_pos[MAX_EMITTERS];
uniform vec3 u_em_rgb[MAX_EMITTERS];      // colour × intensity
uniform vec3 u_em_axis[MAX_EMITTERS];     // spot: the way it shines
uniform vec4 u_em_falloff[MAX_EMITTERS];  // (0 inverse square | 1 none | 2 POV-Ray fade, distance, power, -)
uniform vec4 u_em_cone[MAX_EMITTERS];     // (1 if a spot, cos outer, cos inner, tightness)

// The capture camera (core frame) and depth, for the surface points.
uniform sampler2D u_depth;  // 24-bit fixed point of depth / u_depth_max in RGB, 0xFFFFFF: none
uniform float u_depth_max;
uniform int u_model;        // 0 equirect, 1 cylindrical, 2 perspective
uniform vec3 u_eye, u_right, u_up, u_forward;
uniform float u_cyl_height;  // cylindrical: 2·tan(vertical_fov / 2)
uniform float u_tan_fov;     // perspective: tan(fov / 2)
uniform vec2 u_size;

const float PI = 3.14159265358979;

// The ray through image position (px, py): cpp/camera/camera_model.cpp, ray_direction.
vec3 camera_ray(vec2 pos) {
  if (u_model == 2) {
    float t = u_tan_fov;
    return normalize(u_forward + (2.0 * pos.x / u_size.x - 1.0) * t * u_right +
                     (1.0 - 2.0 * pos.y / u_size.y) * t * (u_size.y / u_size.x) * u_up);
  }
  float lambda = 2.0 * PI * (pos.x / u_size.x - 0.5);
  if (u_model == 1)
    return normalize(sin(lambda) * u_right + u_cyl_height * (0.5 - pos.y / u_size.y) * u_up +
                     cos(lambda) * u_forward);
  float beta = PI * (0.5 - pos.y / u_size.y);
  return cos(beta) * (sin(lambda) * u_right + cos(lambda) * u_forward) + sin(beta) * u_up;
}

// Y_k at unit d (core frame), the core's recurrence (cpp/sh/basis.cpp), k = l*l + l + m.
void sh_basis(vec3 d, out float y[MAX_COEFFS]) {
  float pmm = 0.28209479177387814;  // 1 / sqrt(4π)
  float cm = 1.0, sm = 0.0;
  for (int m = 0; m <= u_lmax; ++m) {
    if (m > 0) {
      pmm *= -sqrt((2.0 * float(m) + 1.0) / (2.0 * float(m)));
      float c = cm * d.x - sm * d.z;
      sm = cm * d.z + sm * d.x;
      cm = c;
    }
    float p_prev = 0.0, p = pmm;
    for (int l = m; l <= u_lmax; ++l) {
      if (l > m) {
        float l2 = float(l * l), m2 = float(m * m), lm1 = float(l - 1);
        float a = sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        float b = l == m + 1 ? 0.0 : sqrt((lm1 * lm1 - m2) / (4.0 * lm1 * lm1 - 1.0));
        float next = a * (d.y * p - b * p_prev);
        p_prev = p;
        p = next;
      }
      if (m == 0) {
        y[l * l + l] = p;
      } else {
        y[l * l + l + m] = 1.41421356237 * p * cm;
        y[l * l + l - m] = 1.41421356237 * p * sm;
      }
    }
  }
}

float falloff(int e, float d) {
  vec4 f = u_em_falloff[e];
  if (f.x == 0.0) return 1.0 / (d * d);
  if (f.x == 1.0 || f.z <= 0.0) return 1.0;
  if (f.y < 1e-10) return pow(d, -f.z);
  return 2.0 / (1.0 + pow(d / f.y, f.z));
}

// POV-Ray's spot: cos^tightness and a cubic edge between the outer and inner cones.
float cone(int e, float c) {
  vec4 s = u_em_cone[e];
  if (s.x == 0.0) return 1.0;
  if (c <= 0.0) return 0.0;
  float f = s.w > 0.0 ? pow(c, s.w) : 1.0;
  if (c < s.z) {
    if (c < s.y) return 0.0;
    float t = (c - s.y) / (s.z - s.y);
    f *= (3.0 - 2.0 * t) * t * t;
  }
  return f;
}

// Σ over the positional lights of f·radiance·(Y_0 + Σ_{k≥1} Y_k r_k), per channel.
vec3 positional(ivec2 p, vec3 x) {
  vec3 total = vec3(0.0);
  float y[MAX_COEFFS];
  for (int e = 0; e < u_emitters; ++e) {
    vec3 to_light = u_em_pos[e] - x;
    float d = length(to_light);
    vec3 l = to_light / d;
    float f = falloff(e, d) * cone(e, -dot(l, u_em_axis[e]));
    if (f == 0.0) continue;
    sh_basis(l, y);
    vec3 s = vec3(y[0]);
    for (int k = 1; k < u_count; ++k)
      s += y[k] * u_scale[k] * (255.0 * texelFetch(u_planes, ivec3(p, k), 0).rgb - 128.0) / 127.0;
    total += f * u_em_rgb[e] * s;
  }
  return total;
}
#endif

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 c0 = u_scale0 * pow(texelFetch(u_planes, ivec3(p, 0), 0).rgb, vec3(u_gamma));
  vec3 sum = u_bias;
  for (int k = 1; k < u_count; ++k) sum += u_weights[k] * texelFetch(u_planes, ivec3(p, k), 0).rgb;
#if POSITIONAL
  if (u_emitters > 0) {
    vec3 b = floor(texelFetch(u_depth, p, 0).rgb * 255.0 + 0.5);
    float v = b.r * 65536.0 + b.g * 256.0 + b.b;
    if (v < 16777215.0) {
      vec3 x = u_eye + camera_ray(vec2(p) + 0.5) * (v / 16777214.0 * u_depth_max);
      sum += positional(p, x);
    }
  }
#endif
  vec3 radiance = c0 * sum;
  if (u_static_on != 0)
    radiance += u_static_scale * pow(texelFetch(u_static, p, 0).rgb, vec3(u_gamma));
  o_radiance = vec4(radiance, 1.0);
}
