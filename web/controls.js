// The page's controls: the list of lights (add, remove, pick one), a sphere gizmo to drag the
// picked directional light's direction (or move a point or spot light around the eye), its
// colour and intensity, environment presets and
// uploads, exposure, the static layer on or off, the lights as JSON (the CLI's --lights form, editable), and looking around
// the 360° view (drag, wheel). Every change goes through viewer.setLights with the JSON list.

const srgbToLinear = (v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4));
const linearToSrgb = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
const $ = (id) => document.getElementById(id);

function hexToLinear(hex) {
  return [1, 3, 5].map((i) => +srgbToLinear(parseInt(hex.slice(i, i + 2), 16) / 255).toFixed(4));
}

function linearToHex(color) {
  const peak = Math.max(1, ...color);
  return '#' + color.map((c) => Math.round(linearToSrgb(Math.min(1, c / peak)) * 255)
    .toString(16).padStart(2, '0')).join('');
}

export class Controls {
  constructor(viewer, scene, presets) {
    this.viewer = viewer;
    this.scene = scene;
    this.selected = 0;
    this.toCore = scene.frames[scene.world_frame];
    this.gizmo = $('gizmo');
    for (const name of Object.keys(presets)) $('preset').add(new Option(name, name));
    $('add-directional').onclick = () => this.add({ type: 'directional', direction: this.fromCore(scene.camera.up), color: [1, 1, 1], intensity: 1 });
    const eye = this.fromCore(scene.camera.eye), above = (h) => eye.map((v, i) => +(v + h * this.fromCore(scene.camera.up)[i]).toFixed(3));
    $('add-point').onclick = () => this.add({ type: 'point', position: above(1), color: [1, 1, 1], intensity: 1 });
    $('add-spot').onclick = () => this.add({ type: 'spot', position: above(1.5), point_at: above(-1.5), cone_angle: 30, blend: 0.3, color: [1, 1, 1], intensity: 2 });
    for (const id of ['add-point', 'add-spot']) {
      $(id).disabled = !scene.depth;
      if (!scene.depth) $(id).title = 'needs depth: export a .pif encoded from a capture made with --depth';
    }
    $('add-environment').onclick = () => this.add({ type: 'environment', image: `preset:${$('preset').value}`, intensity: 1 });
    $('upload').onchange = (e) => this.upload(e.target.files[0]);
    $('remove').onclick = () => this.edit((lights) => lights.splice(this.selected, 1));
    $('color').oninput = (e) => this.edit((l) => { l[this.selected].color = hexToLinear(e.target.value); });
    $('intensity').oninput = (e) => this.edit((l) => { l[this.selected].intensity = +e.target.value; });
    $('exposure').oninput = (e) => { viewer.exposure = +e.target.value; $('exposure-value').textContent = `${(+e.target.value).toFixed(1)} EV`; viewer.requestDraw(); };
    $('static-layer').disabled = !viewer.renderer.hasStaticLayer;
    if (!viewer.renderer.hasStaticLayer) $('static-layer').title = 'the export has no static layer';
    $('static-layer').onchange = (e) => { viewer.renderer.setStaticLayer(e.target.checked); viewer.requestDraw(); };
    $('apply-json').onclick = () => this.apply(() => JSON.parse($('json').value));
    $('below').onchange = () => this.sync();
    this.bindGizmo();
    this.bindLook();
    const flat = viewer.mode === 'flat';
    $('view-toggle').textContent = flat ? '360° view' : 'flat image';
    $('view-toggle').href = flat ? '?' : '?view=flat';
  }

  // Core ↔ renderer frame with the core's matrix from scene.json (orthogonal: transpose back).
  toCoreVec(v) { return this.toCore.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]); }
  fromCore(v) { return [0, 1, 2].map((i) => +(this.toCore[0][i] * v[0] + this.toCore[1][i] * v[1] + this.toCore[2][i] * v[2]).toFixed(4)); }

  lights() { return JSON.parse(JSON.stringify(this.viewer.lightList)); }

  async apply(makeLights) {
    try {
      await this.viewer.setLights(makeLights());
      $('lights-error').textContent = '';
    } catch (e) {
      $('lights-error').textContent = e.message;
    }
    this.sync();
  }

  edit(change) {
    this.apply(() => { const l = this.lights(); change(l); return l; });
  }

  add(light) {
    this.selected = this.viewer.lightList.length;
    this.edit((l) => l.push(light));
  }

  upload(file) {
    if (!file) return;
    this.add({ type: 'environment', image: URL.createObjectURL(file), intensity: 1 });
  }

  // Gizmo: the hemisphere seen from above the camera (top of the disk = the camera's forward,
  // right = its right); "below the horizon" mirrors it to the lower hemisphere.
  gizmoPoint(core) {
    const { right, up, forward } = this.scene.camera;
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return { x: dot(core, right), y: -dot(core, forward), below: dot(core, up) < 0 };
  }

  bindGizmo() {
    const g = this.gizmo;
    const set = (e) => {
      const light = this.viewer.lightList[this.selected];
      if (!light || !['directional', 'point', 'spot'].includes(light.type)) return;
      const rect = g.getBoundingClientRect();
      let x = ((e.clientX - rect.left) / rect.width) * 2 - 1, y = ((e.clientY - rect.top) / rect.height) * 2 - 1;
      const r = Math.hypot(x, y);
      if (r > 1) { x /= r; y /= r; }
      const h = Math.sqrt(Math.max(0, 1 - x * x - y * y)) * ($('below').checked ? -1 : 1);
      const { right, up, forward } = this.scene.camera;
      const core = [0, 1, 2].map((i) => x * right[i] + h * up[i] - y * forward[i]);
      this.edit((l) => {
        const light = l[this.selected];
        if (light.type === 'directional') { light.direction = this.fromCore(core); return; }
        // A point or spot light moves on the sphere around the eye through where it is.
        const eye = this.fromCore(this.scene.camera.eye), dir = this.fromCore(core);
        const r = Math.hypot(...light.position.map((v, i) => v - eye[i])) || 1;
        light.position = eye.map((v, i) => +(v + r * dir[i]).toFixed(4));
      });
    };
    g.onpointerdown = (e) => { g.setPointerCapture(e.pointerId); set(e); };
    g.onpointermove = (e) => { if (g.hasPointerCapture(e.pointerId)) set(e); };
  }

  bindLook() {
    const c = this.viewer.renderer.canvas, v = this.viewer;
    if (v.mode === 'flat') return;
    let last = null;
    c.onpointerdown = (e) => { c.setPointerCapture(e.pointerId); last = [e.clientX, e.clientY]; };
    c.onpointermove = (e) => {
      if (!last || !c.hasPointerCapture(e.pointerId)) return;
      const degPerPixel = v.fov / c.clientHeight;
      v.yaw -= (e.clientX - last[0]) * degPerPixel;
      v.pitch = Math.max(-89, Math.min(89, v.pitch + (e.clientY - last[1]) * degPerPixel));
      last = [e.clientX, e.clientY];
      v.requestDraw();
    };
    c.onpointerup = () => { last = null; };
    c.onwheel = (e) => {
      e.preventDefault();
      v.fov = Math.max(10, Math.min(120, v.fov * Math.exp(e.deltaY * 0.001)));
      v.requestDraw();
    };
  }

  drawGizmo() {
    const g = this.gizmo, ctx = g.getContext('2d'), R = g.width / 2 - 4, cx = g.width / 2;
    ctx.clearRect(0, 0, g.width, g.height);
    ctx.fillStyle = '#223';
    ctx.beginPath(); ctx.arc(cx, cx, R, 0, 2 * Math.PI); ctx.fill();
    ctx.strokeStyle = '#556'; ctx.stroke();
    ctx.fillStyle = '#889'; ctx.font = '10px sans-serif'; ctx.fillText('view', cx - 11, 12);
    const eye = this.fromCore(this.scene.camera.eye);
    this.viewer.lightList.forEach((light, i) => {
      if (!['directional', 'point', 'spot'].includes(light.type)) return;
      const d = this.toCoreVec(light.type === 'directional' ? light.direction : light.position.map((v, j) => v - eye[j]));
      const n = Math.hypot(...d) || 1;
      const p = this.gizmoPoint(d.map((x) => x / n));
      if (p.below !== $('below').checked) return;
      ctx.beginPath();
      ctx.arc(cx + p.x * R, cx + p.y * R, i === this.selected ? 7 : 5, 0, 2 * Math.PI);
      ctx.fillStyle = linearToHex(light.color || [1, 1, 1]);
      ctx.fill();
      if (light.type !== 'directional') { ctx.fillStyle = '#000'; ctx.fillText(light.type[0], cx + p.x * R - 3, cx + p.y * R + 3); }
      ctx.strokeStyle = i === this.selected ? '#fff' : '#000';
      ctx.stroke();
    });
  }

  // Redraws the controls from the viewer's current lights.
  sync() {
    const lights = this.viewer.lightList, list = $('lights');
    this.selected = Math.min(this.selected, Math.max(0, lights.length - 1));
    list.replaceChildren(...lights.map((light, i) => {
      const item = document.createElement('li');
      const what = light.type === 'environment' ? `environment ${light.image.startsWith('blob:') ? '(uploaded)' : light.image}` : light.type;
      item.textContent = `${i + 1}. ${what}`;
      item.className = i === this.selected ? 'selected' : '';
      item.onclick = () => { this.selected = i; this.sync(); };
      return item;
    }));
    const light = lights[this.selected];
    $('color').value = linearToHex((light && light.color) || [1, 1, 1]);
    $('intensity').value = light ? light.intensity ?? 1 : 1;
    $('json').value = JSON.stringify(lights, null, 1);
    $('static-layer').checked = this.viewer.renderer.staticOn;
    this.drawGizmo();
  }
}
