// Loads an export (docs/web.md): scene.json, checked field by field, then every plane (and the
// depth and static layer when there), each
// checked against the byte size scene.json records and the panorama's size. Every failure is an
// Error whose message names the file and what is wrong; nothing is fetched from anywhere else.

export class LoadError extends Error {}

async function fetchOk(url) {
  let response;
  try {
    response = await fetch(url, { cache: 'no-cache' });
  } catch (e) {
    throw new LoadError(`${url}: cannot be fetched (${e.message})`);
  }
  if (!response.ok) throw new LoadError(`${url}: missing (HTTP ${response.status} ${response.statusText})`);
  return response;
}

export async function fetchText(url) {
  return (await fetchOk(url)).text();
}

function requireInt(scene, key, lo, hi) {
  const v = scene[key];
  if (!Number.isInteger(v) || v < lo || v > hi)
    throw new LoadError(`scene.json: field "${key}" must be an integer in [${lo}, ${hi}], got ${JSON.stringify(v)}`);
}

function checkScene(scene) {
  if (scene === null || typeof scene !== 'object') throw new LoadError('scene.json: not a JSON object');
  if (scene.format !== 'plenillum-web')
    throw new LoadError(`scene.json: field "format" is ${JSON.stringify(scene.format)}, not "plenillum-web"`);
  if (scene.version !== 1) throw new LoadError(`scene.json: version ${JSON.stringify(scene.version)} is not 1 (this page reads 1)`);
  requireInt(scene, 'width', 1, 16384);
  requireInt(scene, 'height', 1, 16384);
  requireInt(scene, 'lmax', 0, 9);
  const K = (scene.lmax + 1) ** 2;
  if (!Array.isArray(scene.planes) || scene.planes.length !== K)
    throw new LoadError(`scene.json: field "planes" must list ${K} planes for l_max ${scene.lmax}`);
  scene.planes.forEach((p, k) => {
    if (typeof p.file !== 'string' || !Array.isArray(p.scale) || p.scale.length !== 3 ||
        !p.scale.every(Number.isFinite))
      throw new LoadError(`scene.json: planes[${k}] needs "file" and a "scale" of 3 numbers`);
  });
  const layer = scene.static_layer;
  if (layer && !(typeof layer.file === 'string' && Array.isArray(layer.scale) && layer.scale.length === 3 &&
                 layer.scale.every((v) => Number.isFinite(v) && v >= 0)))
    throw new LoadError('scene.json: field "static_layer" needs "file" and a "scale" of 3 numbers ≥ 0');
  for (const p of [...scene.planes, ...(scene.depth ? [scene.depth] : []), ...(layer ? [layer] : [])])
    if (!(scene.files && Number.isInteger(scene.files[p.file])))
      throw new LoadError(`scene.json: field "files" does not give the size of ${p.file}`);
  if (!scene.camera || !['equirect', 'cylindrical', 'perspective'].includes(scene.camera.model))
    throw new LoadError('scene.json: field "camera.model" must be equirect, cylindrical or perspective');
  if (!scene.frames || !(scene.world_frame in scene.frames))
    throw new LoadError('scene.json: field "world_frame" must name one of "frames"');
}

export async function loadScene(base) {
  const text = await fetchText(`${base}scene.json`);
  let scene;
  try {
    scene = JSON.parse(text);
  } catch (e) {
    throw new LoadError(`scene.json: not valid JSON (${e.message})`);
  }
  checkScene(scene);
  return scene;
}

// Decodes a browser image (PNG, JPEG, WebP...) as it is stored: no colour management.
export async function decodeImage(blob, name) {
  try {
    return await createImageBitmap(blob, { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  } catch (e) {
    throw new LoadError(`${name}: cannot be decoded as an image (corrupt or truncated?)`);
  }
}

async function loadPlane(base, scene, plane) {
  if (!plane) return null;
  const blob = await (await fetchOk(`${base}${plane.file}`)).blob();
  const expected = scene.files[plane.file];
  if (blob.size !== expected)
    throw new LoadError(`${plane.file}: ${blob.size} bytes, scene.json says ${expected} (truncated or replaced?)`);
  const bitmap = await decodeImage(blob, plane.file);
  if (bitmap.width !== scene.width || bitmap.height !== scene.height)
    throw new LoadError(`${plane.file}: ${bitmap.width}x${bitmap.height}, scene.json says ${scene.width}x${scene.height}`);
  return bitmap;
}

// All planes in parallel; onProgress(done, total) after each.
export async function loadPlanes(base, scene, onProgress) {
  let done = 0;
  return Promise.all(scene.planes.map(async (plane) => {
    const bitmap = await loadPlane(base, scene, plane);
    onProgress(++done, scene.planes.length);
    return bitmap;
  }));
}

// The depth plane, or null when the export has none.
export async function loadDepth(base, scene) {
  if (scene.depth && !(Number.isFinite(scene.depth.max) && scene.depth.max >= 0))
    throw new LoadError('scene.json: field "depth.max" must be a number ≥ 0');
  return loadPlane(base, scene, scene.depth);
}

// The static layer's plane (what the scene shows without the grid light), or null when the
// export has none.
export async function loadStaticLayer(base, scene) {
  return loadPlane(base, scene, scene.static_layer || null);
}
