// WebGL2 side of the viewer: the coefficient planes as one texture array, a relight pass into a
// float target at the panorama's resolution (relight.frag.glsl, the core's kernel), and a
// display pass (display.frag.glsl: flat or 360°, exposure, sRGB); the static layer, when the
// export has one, is one more texture the relight pass adds. Relighting runs only when the
// lights change; looking around re-runs the display pass alone.

const MAX_COEFFS = 100;
export const MAX_EMITTERS = 8;  // positional lights per frame (relight.frag.glsl's arrays)
const FALLOFF_CODE = { inverse_square: 0, none: 1, povray_fade: 2 };

function compile(gl, type, source, name) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS))
    throw new Error(`${name}: ${gl.getShaderInfoLog(shader)}`);
  return shader;
}

function program(gl, vertex, fragment, name) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vertex, 'fullscreen.vert.glsl'));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fragment, name));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`${name}: ${gl.getProgramInfoLog(p)}`);
  const uniforms = {};
  const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; ++i) {
    const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, '');
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  return { program: p, uniforms };
}

export class Renderer {
  // shaders: {vertex, relight, display} GLSL sources; scene: scene.json; planes: ImageBitmaps;
  // depth, staticLayer: the depth's and the static layer's ImageBitmaps, or null.
  constructor(canvas, shaders, scene, planes, depth, staticLayer = null) {
    const gl = canvas.getContext('webgl2', { alpha: false, antialias: false, preserveDrawingBuffer: true });
    if (!gl) throw new Error('this browser has no WebGL2: the viewer relights on the GPU with WebGL2');
    if (!gl.getExtension('EXT_color_buffer_float'))
      throw new Error('WebGL2 without EXT_color_buffer_float: cannot relight into a float target');
    this.gl = gl;
    this.canvas = canvas;
    this.scene = scene;
    this.count = planes.length;
    if (this.count > MAX_COEFFS) throw new Error(`scene.json: ${this.count} planes, at most ${MAX_COEFFS}`);
    this.shaders = shaders;
    this.relightPasses = [this.relightVariant(0), null];  // distant only; with positional lights
    this.displayPass = program(gl, shaders.vertex, shaders.display, 'display.frag.glsl');
    this.vao = gl.createVertexArray();
    this.uploadPlanes(planes);
    this.depth = depth ? this.uploadTexture2D(depth) : null;
    // Without a layer a 1x1 black texture stands in: the sampler is bound either way.
    this.staticLayer = this.uploadTexture2D(staticLayer || new ImageData(1, 1));
    this.hasStaticLayer = !!staticLayer;
    this.staticOn = this.hasStaticLayer;
    this.createTarget();
    this.weights = null;
    this.emitters = [];
    this.dirty = true;
    this.lastFrameMs = NaN;
  }

  // relight.frag.glsl with POSITIONAL defined (after its #version line) as 0 or 1.
  relightVariant(positional) {
    const [first, ...rest] = this.shaders.relight.split('\n');
    const source = [first, `#define POSITIONAL ${positional}`, ...rest].join('\n');
    return program(this.gl, this.shaders.vertex, source, `relight.frag.glsl (POSITIONAL ${positional})`);
  }

  uploadPlanes(planes) {
    const gl = this.gl, { width, height } = this.scene;
    this.planes = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.planes);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.RGBA8, width, height, planes.length);
    // The bytes are coefficients, not colours: no colour-space conversion, no premultiplication.
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    planes.forEach((bitmap, k) =>
      gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, k, width, height, 1, gl.RGBA, gl.UNSIGNED_BYTE, bitmap));
    for (const p of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER]) gl.texParameteri(gl.TEXTURE_2D_ARRAY, p, gl.NEAREST);
  }

  // A plane read texel by texel (the depth, the static layer), as stored: no colour conversion.
  uploadTexture2D(bitmap) {
    const gl = this.gl, texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, bitmap.width, bitmap.height);
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, bitmap.width, bitmap.height, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
    for (const p of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER]) gl.texParameteri(gl.TEXTURE_2D, p, gl.NEAREST);
    return texture;
  }

  createTarget() {
    const gl = this.gl, { width, height } = this.scene;
    this.relit = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, this.relit);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA16F, width, height);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);  // longitude wraps around
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    this.framebuffer = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, this.relit, 0);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
      throw new Error('cannot render into an RGBA16F target on this GPU');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  // weights: Float64Array [c·K + k] from sh.js, K = (l_max + 1)²; folded with the planes' scales
  // (relight.frag.glsl says how).
  setWeights(weights) {
    const K = this.count, planes = this.scene.planes;
    const w = new Float32Array(MAX_COEFFS * 3), bias = new Float32Array(3);
    for (let c = 0; c < 3; ++c) {
      bias[c] = weights[c * K];
      for (let k = 1; k < K; ++k) {
        const s = planes[k].scale[c];
        w[k * 3 + c] = (weights[c * K + k] * s * 255) / 127;
        bias[c] -= (weights[c * K + k] * s * 128) / 127;
      }
    }
    this.weights = { w, bias };
    this.dirty = true;
  }

  // Adds the static layer to the relit image (on) or leaves it out, as --no-static-layer does.
  setStaticLayer(on) {
    this.staticOn = !!on && this.hasStaticLayer;
    this.dirty = true;
  }

  // emitters: parsed point and spot lights (lights.js), core frame.
  setEmitters(emitters) {
    if (emitters.length > MAX_EMITTERS)
      throw new Error(`lights: ${emitters.length} point and spot lights, the viewer takes at most ${MAX_EMITTERS}`);
    if (emitters.length && !this.depth)
      throw new Error('lights: point and spot lights light each pixel from its surface point, which ' +
                      'needs depth: export a .pif encoded from a capture made with --depth');
    this.emitters = emitters;
    this.dirty = true;
  }

  setEmitterUniforms(u) {
    const gl = this.gl, n = this.emitters.length, k = Math.PI / 180;
    const pack = (f, size) => {
      const a = new Float32Array(MAX_EMITTERS * size);
      this.emitters.forEach((e, i) => a.set(f(e), i * size));
      return a;
    };
    if (!n) return;  // the distant-only variant has none of these uniforms
    gl.uniform1i(u.u_emitters, n);
    // Samplers of different types must never share a unit, even when one goes unused.
    gl.uniform1i(u.u_depth, 1);
    gl.uniform3fv(u.u_em_pos, pack((e) => e.position, 3));
    gl.uniform3fv(u.u_em_rgb, pack((e) => e.radiance, 3));
    gl.uniform3fv(u.u_em_axis, pack((e) => e.axis || [0, -1, 0], 3));
    gl.uniform4fv(u.u_em_falloff, pack((e) => [FALLOFF_CODE[e.falloff], e.fadeDistance, e.fadePower, 0], 4));
    gl.uniform4fv(u.u_em_cone, pack((e) => (e.type === 'spot'
      ? [1, Math.cos(e.coneAngle * k), Math.cos(e.coneAngle * (1 - e.blend) * k), e.tightness] : [0, 0, 0, 0]), 4));
    const scales = new Float32Array(MAX_COEFFS * 3);
    this.scene.planes.forEach((p, i) => scales.set(p.scale, i * 3));
    gl.uniform3fv(u.u_scale, scales);
    const cam = this.scene.camera;
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, this.depth);
    gl.uniform1f(u.u_depth_max, this.scene.depth.max);
    gl.uniform1i(u.u_model, { equirect: 0, cylindrical: 1, perspective: 2 }[cam.model]);
    for (const name of ['eye', 'right', 'up', 'forward']) gl.uniform3fv(u[`u_${name}`], cam[name]);
    gl.uniform1f(u.u_cyl_height, 2 * Math.tan((cam.vertical_fov_deg * k) / 2));
    gl.uniform1f(u.u_tan_fov, Math.tan((cam.fov_deg * k) / 2));
    gl.uniform2f(u.u_size, this.scene.width, this.scene.height);
  }

  relight() {
    const n = this.emitters.length ? 1 : 0;
    if (!this.relightPasses[n]) this.relightPasses[n] = this.relightVariant(n);  // on first use
    const gl = this.gl, { program: p, uniforms: u } = this.relightPasses[n], { width, height } = this.scene;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.viewport(0, 0, width, height);
    gl.useProgram(p);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.planes);
    gl.uniform1i(u.u_planes, 0);
    gl.uniform1i(u.u_count, this.count);
    gl.uniform1i(u.u_lmax, this.scene.lmax);
    gl.uniform3fv(u.u_scale0, this.scene.planes[0].scale);
    gl.uniform1f(u.u_gamma, this.scene.dc_gamma);
    gl.uniform3fv(u.u_bias, this.weights.bias);
    gl.uniform3fv(u.u_weights, this.weights.w);
    // Unit 2: samplers of different types must never share a unit (u_depth has unit 1).
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, this.staticLayer);
    gl.uniform1i(u.u_static, 2);
    gl.uniform1i(u.u_static_on, this.staticOn ? 1 : 0);
    gl.uniform3fv(u.u_static_scale, this.hasStaticLayer ? this.scene.static_layer.scale : [0, 0, 0]);
    this.setEmitterUniforms(u);
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.dirty = false;
  }

  // view: {mode: 'flat' | 'panorama', gain, rotation (mat3, column-major), tanHalf}
  draw(view) {
    const t0 = performance.now();
    if (this.dirty) this.relight();
    const gl = this.gl, { program: p, uniforms: u } = this.displayPass, cam = this.scene.camera;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.useProgram(p);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.relit);
    gl.uniform1i(u.u_relit, 0);
    gl.uniform2i(u.u_size, this.scene.width, this.scene.height);
    gl.uniform1i(u.u_mode, view.mode === 'flat' ? 0 : 1);
    gl.uniform1f(u.u_gain, view.gain);
    gl.uniform2f(u.u_canvas, this.canvas.width, this.canvas.height);
    gl.uniformMatrix3fv(u.u_view, false, view.rotation);
    gl.uniform1f(u.u_tan_half, view.tanHalf);
    gl.uniform1i(u.u_model, cam.model === 'cylindrical' ? 1 : 0);
    gl.uniform1f(u.u_cyl_height, 2 * Math.tan((cam.vertical_fov_deg * Math.PI) / 360));
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    // Reading one pixel back waits for the GPU, so the time covers its work, not just the calls.
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
    this.lastFrameMs = performance.now() - t0;
    return this.lastFrameMs;
  }
}
