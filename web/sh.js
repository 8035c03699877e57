// Real spherical harmonics and the folding of distant lights into per-channel SH weights, for
// the page: the same basis, order and formulas as the core (cpp/sh/basis.cpp,
// cpp/relight/relight.cpp, cpp/relight/environment.cpp), checked against the core at many
// directions by tests/python/test_web_viewer.py. Index l*l + l + m; Condon–Shortley phase;
// cos(mφ) for m > 0, sin(|m|φ) for m < 0; evaluated from the direction vector by the core's
// normalised recurrence (no factorials, no trigonometry).

export const shCount = (lmax) => (lmax + 1) * (lmax + 1);
export const shIndex = (l, m) => l * l + l + m;

export class ShBasis {
  constructor(lmax) {
    this.lmax = lmax;
    this.count = shCount(lmax);
    this.diag = new Float64Array(lmax + 1).fill(1 / Math.sqrt(4 * Math.PI));
    for (let m = 1; m <= lmax; ++m) this.diag[m] = -Math.sqrt((2 * m + 1) / (2 * m));
    this.a = new Float64Array(this.count);
    this.b = new Float64Array(this.count);
    for (let m = 0; m <= lmax; ++m) {
      for (let l = m + 1; l <= lmax; ++l) {
        const l2 = l * l, m2 = m * m, lm1 = l - 1;
        this.a[shIndex(l, m)] = Math.sqrt((4 * l2 - 1) / (l2 - m2));
        this.b[shIndex(l, m)] = l === m + 1 ? 0 : Math.sqrt((lm1 * lm1 - m2) / (4 * lm1 * lm1 - 1));
      }
    }
  }

  // out[l*l + l + m] = Y_lm at the unit vector (x, y, z), core frame (y up).
  eval(x, y, z, out = new Float64Array(this.count)) {
    let pmm = this.diag[0], cm = 1, sm = 0;  // Re and Im of (x + iz)^m
    for (let m = 0; m <= this.lmax; ++m) {
      if (m > 0) {
        pmm *= this.diag[m];
        const c = cm * x - sm * z;
        sm = cm * z + sm * x;
        cm = c;
      }
      let pPrev = 0, p = pmm;
      for (let l = m; l <= this.lmax; ++l) {
        if (l > m) {
          const i = shIndex(l, m);
          const next = this.a[i] * (y * p - this.b[i] * pPrev);
          pPrev = p;
          p = next;
        }
        if (m === 0) {
          out[shIndex(l, 0)] = p;
        } else {
          out[shIndex(l, m)] = Math.SQRT2 * p * cm;
          out[shIndex(l, -m)] = Math.SQRT2 * p * sm;
        }
      }
    }
    return out;
  }
}

// Per-channel weights, [c * K + k]: w_c[k] = Σ_i L_i,c · Y_k(L_i) over the directional lights
// (the core's fold_directional_lights), plus every environment's projection.
export function foldDistantLights(lights, lmax) {
  const basis = new ShBasis(lmax), K = basis.count;
  const w = new Float64Array(3 * K), y = new Float64Array(K);
  for (const light of lights) {
    if (light.type === 'directional') {
      const [dx, dy, dz] = light.direction;
      basis.eval(dx, dy, dz, y);
      for (let c = 0; c < 3; ++c)
        for (let k = 0; k < K; ++k) w[c * K + k] += light.radiance[c] * y[k];
    } else if (light.type === 'environment') {
      foldEnvironment(light, basis, w);
    }
  }
  return w;
}

// Pixel centre (px, py) of a W × H equirect environment → core-frame direction (before the
// light's rotation): longitude λ = 2π(px/W − ½), latitude β = π(½ − py/H).
export function environmentDirection(width, height, px, py) {
  const lambda = 2 * Math.PI * (px / width - 0.5);
  const beta = Math.PI * (0.5 - py / height);
  return [Math.cos(beta) * Math.sin(lambda), Math.sin(beta), Math.cos(beta) * Math.cos(lambda)];
}

// The exact solid angle of any pixel of `row`: Δ(sin β) · 2π / W.
export function environmentPixelSolidAngle(width, height, row) {
  const top = Math.PI * (0.5 - row / height);
  const bottom = Math.PI * (0.5 - (row + 1) / height);
  return ((Math.sin(top) - Math.sin(bottom)) * 2 * Math.PI) / width;
}

// Adds L_k = Σ_pixels L(ω) Y_k(Rω) ΔΩ, times colour × intensity, to w (the core's
// fold_environment). light.pixels: linear RGB, [row][col][c], light.width × light.height.
function foldEnvironment(light, basis, w) {
  const { width, height, pixels, rotation: m, radiance } = light;
  const K = basis.count, y = new Float64Array(K), acc = new Float64Array(3 * K);
  for (let row = 0; row < height; ++row) {
    const solid = environmentPixelSolidAngle(width, height, row);
    for (let col = 0; col < width; ++col) {
      const [ex, ey, ez] = environmentDirection(width, height, col + 0.5, row + 0.5);
      basis.eval(m[0] * ex + m[1] * ey + m[2] * ez, m[3] * ex + m[4] * ey + m[5] * ez,
                 m[6] * ex + m[7] * ey + m[8] * ez, y);
      const p = (row * width + col) * 3;
      for (let c = 0; c < 3; ++c) {
        const l = pixels[p + c] * solid;
        if (l === 0) continue;
        for (let k = 0; k < K; ++k) acc[c * K + k] += l * y[k];
      }
    }
  }
  for (let c = 0; c < 3; ++c)
    for (let k = 0; k < K; ++k) w[c * K + k] += radiance[c] * acc[c * K + k];
}
