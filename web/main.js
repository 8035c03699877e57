// The viewer page: loads the export, relights on the GPU, and offers the script API
//   window.plenillum.ready        a promise, resolved when the first frame is drawn (rejected,
//                                 and the reason shown on the page, when loading fails)
//   window.plenillum.setLights(l) the JSON list `plenillum relight --lights` takes; a promise,
//                                 resolved when the frame under the new lights is drawn
//   window.plenillum.frameMs()    the last frame's GPU-and-draw time in milliseconds
//   window.plenillum.setView(v)   {yaw, pitch, fov} of the 360° view, degrees
//   window.plenillum.setStaticLayer(on)  adds the export's static layer or leaves it out
//                                 (`plenillum relight --no-static-layer`); ?static=0 starts without
// and, for tests and embedding, lights() (the current list), shBasis(lmax, dirs) and
// weights() (the folded per-channel weights, [c·K + k]).
// ?view=flat shows the flat image at its own resolution; the default is the 360° view.

import { loadScene, loadPlanes, loadDepth, loadStaticLayer, fetchText } from './loader.js';
import { parseLights, POSITIONAL } from './lights.js';
import { ShBasis, foldDistantLights } from './sh.js';
import { Renderer } from './renderer.js';
import { environmentFromUrl, PRESETS } from './environment.js';
import { Controls } from './controls.js';

const params = new URLSearchParams(location.search);
const statusBox = document.getElementById('status');
const canvas = document.getElementById('view');

let failed = false;  // once an error is shown, late progress messages must not replace it
function showStatus(text, isError = false) {
  if (failed) return;
  failed = isError;
  statusBox.textContent = text;
  statusBox.className = isError ? 'error' : '';
  statusBox.hidden = !text;
}

// Environment images by their "image" string: "preset:NAME", or a URL relative to the page.
const environments = new Map();
async function environmentImage(image) {
  if (!environments.has(image)) {
    const preset = image.startsWith('preset:') ? PRESETS[image.slice(7)] : null;
    if (image.startsWith('preset:') && !preset)
      throw new Error(`environment preset '${image.slice(7)}' is unknown (${Object.keys(PRESETS).join(', ')})`);
    environments.set(image, preset ? Promise.resolve(preset()) : environmentFromUrl(image));
  }
  return environments.get(image);
}

class Viewer {
  constructor(scene, renderer) {
    this.scene = scene;
    this.renderer = renderer;
    const flatOnly = scene.camera.model === 'perspective';
    this.mode = params.get('view') === 'flat' || flatOnly ? 'flat' : 'panorama';
    this.yaw = 0;
    this.pitch = 0;
    this.fov = 75;
    this.exposure = 0;
    this.lightList = [];
    this.weights = null;
    this.pending = null;
    this.resize();
    window.addEventListener('resize', () => { this.resize(); this.requestDraw(); });
  }

  resize() {
    const dpr = window.devicePixelRatio || 1;
    if (this.mode === 'flat') {
      // One canvas pixel per image pixel, whatever the screen's pixel ratio.
      canvas.width = this.scene.width;
      canvas.height = this.scene.height;
      canvas.style.width = `${this.scene.width / dpr}px`;
      canvas.style.height = `${this.scene.height / dpr}px`;
      canvas.classList.add('flat');
    } else {
      canvas.width = Math.max(1, Math.round(canvas.clientWidth * dpr));
      canvas.height = Math.max(1, Math.round(canvas.clientHeight * dpr));
    }
  }

  // Parses, loads any environment images, folds and draws; throws (and shows) errors.
  async setLights(json) {
    const lights = parseLights(json, this.scene.frames, this.scene.world_frame, 'lights');
    for (const light of lights)
      if (light.type === 'environment') Object.assign(light, await environmentImage(light.image));
    const weights = foldDistantLights(lights, this.scene.lmax);
    this.renderer.setEmitters(lights.filter((l) => POSITIONAL.includes(l.type)));
    this.renderer.setWeights(weights);
    this.weights = weights;
    this.lightList = JSON.parse(JSON.stringify(json));
    this.draw();
  }

  viewRotation() {
    const y = (this.yaw * Math.PI) / 180, p = (this.pitch * Math.PI) / 180;
    const r = [Math.cos(y), 0, -Math.sin(y)];
    const u = [-Math.sin(y) * Math.sin(p), Math.cos(p), -Math.cos(y) * Math.sin(p)];
    const f = [Math.sin(y) * Math.cos(p), Math.sin(p), Math.cos(y) * Math.cos(p)];
    return new Float32Array([...r, ...u, ...f]);  // column-major: viewer → camera basis
  }

  draw() {
    this.pending = null;
    if (!this.weights) return;
    this.renderer.draw({
      mode: this.mode, gain: Math.pow(2, this.exposure), rotation: this.viewRotation(),
      tanHalf: Math.tan((this.fov * Math.PI) / 360),
    });
  }

  requestDraw() {
    if (!this.pending) this.pending = requestAnimationFrame(() => this.draw());
  }
}

function defaultLights(scene) {
  // A white light from 45° above the camera's view direction, in the capture's own frame.
  const { up, forward } = scene.camera, rows = scene.frames[scene.world_frame];
  const core = [0, 1, 2].map((i) => up[i] + forward[i]);
  const renderer = [0, 1, 2].map((i) => rows[0][i] * core[0] + rows[1][i] * core[1] + rows[2][i] * core[2]);
  return [{ type: 'directional', direction: renderer.map((v) => +v.toFixed(4)), color: [1, 1, 1], intensity: 1 }];
}

// Milliseconds since the navigation started at each step of loading (api.timings).
const timings = {};
const mark = (name) => { timings[name] = performance.now(); };

async function start() {
  showStatus('loading scene.json');
  const scene = await loadScene('./');
  mark('scene_json');
  const [vertex, relight, display, planes, depth, staticLayer] = await Promise.all([
    fetchText('fullscreen.vert.glsl'), fetchText('relight.frag.glsl'), fetchText('display.frag.glsl'),
    loadPlanes('./', scene, (done, total) => showStatus(`loading coefficient planes ${done}/${total}`)),
    loadDepth('./', scene), loadStaticLayer('./', scene),
  ]);
  mark('planes_decoded');
  const renderer = new Renderer(canvas, { vertex, relight, display }, scene, planes, depth, staticLayer);
  planes.forEach((bitmap) => bitmap.close());
  for (const bitmap of [depth, staticLayer]) if (bitmap) bitmap.close();
  // ?static=0 starts without the static layer, as `plenillum relight --no-static-layer`.
  if (params.get('static') === '0') renderer.setStaticLayer(false);
  mark('textures_uploaded');
  const viewer = new Viewer(scene, renderer);
  const controls = new Controls(viewer, scene, PRESETS);
  await viewer.setLights(defaultLights(scene));
  mark('first_frame');
  controls.sync();
  showStatus('');
  return { viewer, controls };
}

let started = null;
const api = {
  error: null,
  ready: null,
  timings,
  async setLights(json) {
    const { viewer, controls } = await started;
    await viewer.setLights(json);
    controls.sync();
    return viewer.renderer.lastFrameMs;
  },
  // {yaw, pitch, fov} in degrees for the 360° view (yaw towards the camera's right); draws now.
  async setView(view) {
    const { viewer } = await started;
    Object.assign(viewer, view);
    viewer.draw();
    return viewer.renderer.lastFrameMs;
  },
  // Adds the static layer (true) or leaves it out (false: the new lights alone, as
  // --no-static-layer); draws now. Resolves with whether it is shown.
  async setStaticLayer(on) {
    const { viewer, controls } = await started;
    viewer.renderer.setStaticLayer(on);
    viewer.draw();
    controls.sync();
    return viewer.renderer.staticOn;
  },
  frameMs: () => NaN,
  lights: () => [],
  weights: () => null,
  shBasis: (lmax, dirs) => dirs.map(([x, y, z]) => Array.from(new ShBasis(lmax).eval(x, y, z))),
};
window.plenillum = api;
started = start();
api.ready = started.then(({ viewer }) => {
  api.frameMs = () => viewer.renderer.lastFrameMs;
  api.lights = () => viewer.lightList;
  api.weights = () => Array.from(viewer.weights);
  return { width: viewer.scene.width, height: viewer.scene.height, lmax: viewer.scene.lmax };
});
api.ready.catch((e) => {
  api.error = e.message;
  showStatus(`error: ${e.message}`, true);
  console.error(e);
});
