#version 300 es
// Shows the relit panorama: flat (the image at its own resolution, one canvas pixel per image
// pixel) or as a 360° view (a perspective camera looking around inside the panorama, sampled
// bilinearly). Exposure then the sRGB transfer, exactly as `plenillum relight -o out.png`
// (cpp/image/image_io.cpp: linear_to_srgb, clamped).
precision highp float;

uniform sampler2D u_relit;   // linear radiance, image pixel (x, y) at texel (x, y), y down
uniform ivec2 u_size;        // the panorama's width and height
uniform int u_mode;          // 0 flat, 1 360° view
uniform float u_gain;        // 2^exposure
uniform vec2 u_canvas;       // canvas size in pixels
uniform mat3 u_view;         // viewer → capture camera basis (x right, y up, z forward)
uniform float u_tan_half;    // tan(vertical fov / 2) of the viewer
uniform int u_model;         // 0 equirect, 1 cylindrical
uniform float u_cyl_height;  // cylindrical: 2·tan(vertical_fov / 2), the cylinder's height
out vec4 o_color;

const float PI = 3.14159265358979;

vec3 linear_to_srgb(vec3 v) {
  v = clamp(v, 0.0, 1.0);
  return mix(12.92 * v, 1.055 * pow(v, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, v));
}

// The inverse of the capture camera's ray mapping (docs/conventions.md, "Cameras"): where the
// camera-basis direction d lands in the image, in texture coordinates; false when it misses.
bool image_position(vec3 d, out vec2 uv) {
  float lambda = atan(d.x, d.z);
  float horizontal = length(d.xz);
  uv.x = lambda / (2.0 * PI) + 0.5;
  if (u_model == 0) {
    uv.y = 0.5 - atan(d.y, horizontal) / PI;
    return true;
  }
  uv.y = 0.5 - d.y / (horizontal * u_cyl_height);
  return uv.y >= 0.0 && uv.y <= 1.0;
}

void main() {
  vec3 radiance;
  if (u_mode == 0) {
    ivec2 p = ivec2(gl_FragCoord.x, float(u_size.y) - gl_FragCoord.y);
    radiance = texelFetch(u_relit, p, 0).rgb;
  } else {
    vec2 ndc = 2.0 * gl_FragCoord.xy / u_canvas - 1.0;
    vec3 ray = u_view * vec3(ndc.x * u_tan_half * u_canvas.x / u_canvas.y, ndc.y * u_tan_half, 1.0);
    vec2 uv;
    radiance = image_position(ray, uv) ? texture(u_relit, uv).rgb : vec3(0.0);
  }
  o_color = vec4(linear_to_srgb(radiance * u_gain), 1.0);
}
