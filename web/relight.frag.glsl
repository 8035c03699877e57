#version 300 es
// The core's relight kernel (cpp/relight/relight.cpp, apply_weights) on the GPU: for every pixel
// and channel, radiance = Σ_k w_c[k]·c_k, the weighted sum of the SH coefficient maps with the
// lights folded into one weight vector per channel (the page folds them with the core's
// formulas, sh.js). Written at the panorama's own resolution into a float target, pixel (x, y)
// of the image (y down) at fragment (x, y).
//
// The planes arrive as the export wrote them (cpp/export/web_planes.h): plane 0 holds c0 through
// a power curve, c0 = s0·t^γ; plane k ≥ 1 the ratio c_k / c0 = s_k·(255t − 128)/127. So
// Σ_k w_k c_k = c0·(w_0 + Σ_{k≥1} w_k r_k), and the page folds s_k·255/127 into the weights
// (u_weights[k]) and w_0 − Σ w_k s_k·128/127 into u_bias: one multiply-add per coefficient.
// A later per-pixel visibility factor (hard shadows) multiplies `sum` as one more texture.
precision highp float;
precision highp sampler2DArray;

#define MAX_COEFFS 100
uniform sampler2DArray u_planes;  // RGBA8, one layer per coefficient
uniform int u_count;              // (l_max + 1)²
uniform vec3 u_scale0;            // s0 per channel
uniform float u_gamma;            // the DC curve's γ
uniform vec3 u_bias;
uniform vec3 u_weights[MAX_COEFFS];  // index 0 unused
out vec4 o_radiance;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 c0 = u_scale0 * pow(texelFetch(u_planes, ivec3(p, 0), 0).rgb, vec3(u_gamma));
  vec3 sum = u_bias;
  for (int k = 1; k < u_count; ++k) sum += u_weights[k] * texelFetch(u_planes, ivec3(p, k), 0).rgb;
  o_radiance = vec4(c0 * sum, 1.0);
}
