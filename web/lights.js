// The lights JSON of `plenillum relight --lights` (docs/lights.md), parsed for the page with the
// core's rules and messages (cpp/light/lights.cpp): a list, or {"frame": name, "lights": [...]};
// coordinates in the capture's renderer frame unless `frame` names another; the result is in the
// core frame. The frames' matrices come from scene.json (written by the core), not from here.

export class LightsError extends Error {}

const TYPES = ['directional', 'point', 'spot', 'projector', 'area', 'environment'];
// Positional lights need each pixel's surface point (the export's depth); the page relights
// point and spot lights, not yet projectors and area lights.
export const POSITIONAL = ['point', 'spot', 'projector', 'area'];
const FALLOFFS = ['inverse_square', 'none', 'povray_fade'];

function finiteNumber(v, where) {
  if (typeof v !== 'number') throw new LightsError(`${where} must be a number`);
  if (!Number.isFinite(v)) throw new LightsError(`${where} must be finite`);
  return v;
}

function vec3Field(j, key, where) {
  const field = `${where}: field "${key}"`;
  if (!(key in j)) throw new LightsError(`${field} is missing`);
  const v = j[key];
  if (!Array.isArray(v) || v.length !== 3) throw new LightsError(`${field} must be a list of 3 numbers`);
  return v.map((x, i) => finiteNumber(x, `${field}[${i}]`));
}

const mulVec = (rows, v) => rows.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
const transposeMul = (rows, v) =>
  [0, 1, 2].map((i) => rows[0][i] * v[0] + rows[1][i] * v[1] + rows[2][i] * v[2]);
const length = (v) => Math.hypot(v[0], v[1], v[2]);
const normalize = (v) => { const n = length(v); return v.map((x) => x / n); };

function mul3(a, b) {
  const r = new Array(9).fill(0);
  for (let i = 0; i < 3; ++i)
    for (let j = 0; j < 3; ++j)
      for (let k = 0; k < 3; ++k) r[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return r;
}

// POV-Ray's rotate <x, y, z> (degrees; about x, then y, then z) as a column-vector matrix.
function eulerRotation([dx, dy, dz]) {
  const k = Math.PI / 180;
  const cx = Math.cos(dx * k), sx = Math.sin(dx * k), cy = Math.cos(dy * k), sy = Math.sin(dy * k);
  const cz = Math.cos(dz * k), sz = Math.sin(dz * k);
  const rx = [1, 0, 0, 0, cx, -sx, 0, sx, cx];
  const ry = [cy, 0, sy, 0, 1, 0, -sy, 0, cy];
  const rz = [cz, -sz, 0, sz, cz, 0, 0, 0, 1];
  return mul3(rz, mul3(ry, rx));
}

// "rotation" in the core frame, M = C·R·C⁻¹ (C: renderer → core), row-major.
function rotationField(j, toCore, where) {
  if (!('rotation' in j)) return [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const deg = typeof j.rotation === 'number'
    ? [0, finiteNumber(j.rotation, `${where}: field "rotation"`), 0]
    : vec3Field(j, 'rotation', where);
  const r = eulerRotation(deg), m = new Array(9);
  for (let col = 0; col < 3; ++col) {
    const v = transposeMul(toCore, [0, 1, 2].map((i) => (i === col ? 1 : 0)));
    const c = mulVec(toCore, [0, 1, 2].map((i) => r[i * 3] * v[0] + r[i * 3 + 1] * v[1] + r[i * 3 + 2] * v[2]));
    for (let row = 0; row < 3; ++row) m[row * 3 + col] = c[row];
  }
  return m;
}

function numberField(j, key, fallback, lo, hi, where) {
  if (!(key in j)) return fallback;
  const field = `${where}: field "${key}"`;
  const v = finiteNumber(j[key], field);
  if (v < lo || v > hi) throw new LightsError(`${field} must be in [${lo}, ${hi}]`);
  return v;
}

// point and spot (the core's parse_falloff, aim_field and spot fields), core frame.
function parsePositional(j, toCore, where, light) {
  const position = vec3Field(j, 'position', where);
  light.position = mulVec(toCore, position);
  light.falloff = 'falloff' in j ? j.falloff : 'inverse_square';
  if (!FALLOFFS.includes(light.falloff))
    throw new LightsError(typeof j.falloff === 'string'
      ? `${where}: unknown falloff '${j.falloff}' (expected inverse_square, none or povray_fade)`
      : `${where}: field "falloff" must be "inverse_square", "none" or "povray_fade"`);
  light.fadeDistance = numberField(j, 'fade_distance', 1, 0, 1e30, where);
  light.fadePower = numberField(j, 'fade_power', 2, 0, 100, where);
  if (j.type !== 'spot') return;
  let axis;
  if ('point_at' in j) {
    axis = vec3Field(j, 'point_at', where).map((v, i) => v - position[i]);
    if (length(axis) < 1e-12) throw new LightsError(`${where}: field "point_at" must differ from position`);
  } else if ('axis' in j) {
    axis = vec3Field(j, 'axis', where);
    if (length(axis) < 1e-12) throw new LightsError(`${where}: field "axis" must not be zero`);
  } else {
    throw new LightsError(`${where}: give "point_at" (a position) or "axis" (the way the light faces)`);
  }
  light.axis = normalize(mulVec(toCore, normalize(axis)));
  light.coneAngle = numberField(j, 'cone_angle', 30, 1e-6, 90, where);
  light.blend = numberField(j, 'blend', 0.15, 0, 1, where);
  light.tightness = numberField(j, 'tightness', 0, 0, 1e4, where);
}

function parseLight(j, toCore, where) {
  if (j === null || typeof j !== 'object' || Array.isArray(j))
    throw new LightsError(`${where} must be a JSON object`);
  if (typeof j.type !== 'string') throw new LightsError(`${where}: field "type" is missing or not a string`);
  if (!TYPES.includes(j.type))
    throw new LightsError(`${where}: unknown light type '${j.type}' (expected ${TYPES.slice(0, -1).join(', ')} or environment)`);
  if (j.type === 'projector' || j.type === 'area')
    throw new LightsError(`${where}: ${j.type} lights are not relit by the web viewer yet ` +
                          '(directional, environment, point and spot lights are); use plenillum relight');
  let color = [1, 1, 1], intensity = 1;
  if ('color' in j) {
    color = vec3Field(j, 'color', where);
    if (color.some((c) => c < 0)) throw new LightsError(`${where}: field "color" must be linear RGB ≥ 0`);
  }
  if ('intensity' in j) {
    intensity = finiteNumber(j.intensity, `${where}: field "intensity"`);
    if (intensity < 0) throw new LightsError(`${where}: field "intensity" must be ≥ 0`);
  }
  const light = { type: j.type, radiance: color.map((c) => Math.fround(c * intensity)) };
  if (j.type === 'directional') {
    const d = vec3Field(j, 'direction', where);
    if (length(d) < 1e-12) throw new LightsError(`${where}: field "direction" must not be zero`);
    light.direction = normalize(mulVec(toCore, d));
  } else if (POSITIONAL.includes(j.type)) {
    parsePositional(j, toCore, where, light);
  } else {
    if (typeof j.image !== 'string' || j.image === '')
      throw new LightsError(`${where}: field "image" (an image file the browser decodes) is missing`);
    light.image = j.image;
    light.rotation = rotationField(j, toCore, where);
  }
  return light;
}

// frames: {name: rows of the renderer → core matrix}; captureFrame: the capture's frame's name.
export function parseLights(j, frames, captureFrame, source = 'lights') {
  let list = j, frame = captureFrame;
  if (j !== null && typeof j === 'object' && !Array.isArray(j)) {
    if (!('lights' in j)) throw new LightsError(`${source}: expected a list of lights or {"lights": [...]}`);
    if ('frame' in j) {
      if (typeof j.frame !== 'string') throw new LightsError(`${source}: field "frame" must be a string`);
      if (!(j.frame in frames))
        throw new LightsError(`${source}: field "frame": unknown world frame '${j.frame}' (expected ${Object.keys(frames).join(', ')})`);
      frame = j.frame;
    }
    list = j.lights;
  }
  if (!Array.isArray(list)) throw new LightsError(`${source}: expected a JSON list of lights`);
  return list.map((l, i) => parseLight(l, frames[frame], `${source}: light ${i}`));
}
