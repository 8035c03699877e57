// Environment images for environment lights: decoded by the browser (PNG, JPEG, WebP: 8-bit,
// taken as sRGB and linearised as the core does for 8-bit files, cpp/image/image_io.cpp), or
// made here as presets. Projected onto SH by sh.js, each pixel weighted by its solid angle.

import { decodeImage } from './loader.js';

const srgbToLinear = (v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4));

// {width, height, pixels: Float32Array linear RGB [row][col][c]} from an image Blob.
export async function environmentFromBlob(blob, name) {
  const bitmap = await decodeImage(blob, name);
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const ctx = canvas.getContext('2d', { colorSpace: 'srgb' });
  ctx.drawImage(bitmap, 0, 0);
  const rgba = ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
  const lut = new Float32Array(256).map((_, i) => srgbToLinear(i / 255));
  const pixels = new Float32Array(bitmap.width * bitmap.height * 3);
  for (let p = 0, n = bitmap.width * bitmap.height; p < n; ++p)
    for (let c = 0; c < 3; ++c) pixels[p * 3 + c] = lut[rgba[p * 4 + c]];
  return { width: bitmap.width, height: bitmap.height, pixels };
}

export async function environmentFromUrl(url) {
  let response;
  try {
    response = await fetch(url);
  } catch (e) {
    throw new Error(`${url}: cannot be fetched (${e.message})`);
  }
  if (!response.ok) throw new Error(`${url}: missing (HTTP ${response.status})`);
  return environmentFromBlob(await response.blob(), url);
}

// Presets, in the equirect layout of docs/lights.md (row 0 looks up, the centre along +z).
function makeEnvironment(width, height, radiance) {
  const pixels = new Float32Array(width * height * 3);
  for (let row = 0; row < height; ++row) {
    const beta = Math.PI * (0.5 - (row + 0.5) / height);
    for (let col = 0; col < width; ++col) {
      const lambda = 2 * Math.PI * ((col + 0.5) / width - 0.5);
      const rgb = radiance(beta, lambda);
      pixels.set(rgb, (row * width + col) * 3);
    }
  }
  return { width, height, pixels };
}

const near = (beta, lambda, b0, l0, radius) => {
  const cos = Math.sin(beta) * Math.sin(b0) + Math.cos(beta) * Math.cos(b0) * Math.cos(lambda - l0);
  return cos > Math.cos(radius);
};

export const PRESETS = {
  'overcast sky': () => makeEnvironment(64, 32, (beta) =>
    beta > 0 ? [0.6 + 0.4 * Math.sin(beta), 0.65 + 0.4 * Math.sin(beta), 0.75 + 0.35 * Math.sin(beta)] : [0.08, 0.07, 0.06]),
  'blue sky and sun': () => makeEnvironment(128, 64, (beta, lambda) => {
    if (near(beta, lambda, 0.7, 0.6, 0.05)) return [300, 280, 240];
    return beta > 0 ? [0.25, 0.45, 0.9] : [0.1, 0.09, 0.07];
  }),
  sunset: () => makeEnvironment(128, 64, (beta, lambda) => {
    if (near(beta, lambda, 0.08, -1.2, 0.06)) return [200, 90, 30];
    if (beta < 0) return [0.04, 0.03, 0.03];
    const t = Math.exp(-beta * 4);
    return [0.15 + 0.9 * t, 0.12 + 0.4 * t, 0.3 + 0.05 * t];
  }),
  'two soft boxes': () => makeEnvironment(128, 64, (beta, lambda) => {
    if (near(beta, lambda, 0.6, -0.9, 0.35)) return [4, 4, 4];
    if (near(beta, lambda, 0.4, 1.4, 0.25)) return [1.5, 1.8, 2.4];
    return [0.02, 0.02, 0.02];
  }),
};
