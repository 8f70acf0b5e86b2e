// What both client pages share (tests/clients/babylon.mjs and three.mjs, run by run.mjs): the
// canvas size, the pixel comparison, the camera framing and the PNG writer. The pages only
// measure; run.mjs makes every assertion.
export const SIZE = 256;
export const BACKGROUND = [0.18, 0.2, 0.24];
// A pixel "differs" when one of its channels is more than this far (0..255) from the reference.
const PIXEL_THRESHOLD = 32;
export const abs = (p) => new URL(p, location.origin).href;

// ---- pixels ------------------------------------------------------------------------------------

// Both clients' readbacks are bottom-up RGBA; only comparisons and the contact image use them, so
// the row order only matters in toPng(), which flips.
export function compare(ref, img) {
  let sum = 0, over = 0;
  const n = SIZE * SIZE;
  for (let i = 0; i < n * 4; i += 4) {
    const dr = Math.abs(ref[i] - img[i]), dg = Math.abs(ref[i + 1] - img[i + 1]), db = Math.abs(ref[i + 2] - img[i + 2]);
    sum += (dr + dg + db) / 3;
    if (Math.max(dr, dg, db) > PIXEL_THRESHOLD) over++;
  }
  return { mean: sum / n, frac: over / n };
}

// Fraction of pixels that are not the background: the model must be on screen.
export function coverage(img) {
  const bg = BACKGROUND.map((c) => Math.round(c * 255));
  let on = 0;
  for (let i = 0; i < img.length; i += 4) {
    if (Math.max(Math.abs(img[i] - bg[0]), Math.abs(img[i + 1] - bg[1]), Math.abs(img[i + 2] - bg[2])) > 8) on++;
  }
  return on / (SIZE * SIZE);
}

// Images side by side, as a PNG data URL (for the README's contact image).
export function toPng(images) {
  const c = document.createElement('canvas');
  c.width = SIZE * images.length;
  c.height = SIZE;
  const ctx = c.getContext('2d');
  images.forEach((img, k) => {
    const data = ctx.createImageData(SIZE, SIZE);
    for (let y = 0; y < SIZE; y++) {
      data.data.set(img.subarray((SIZE - 1 - y) * SIZE * 4, (SIZE - y) * SIZE * 4), y * SIZE * 4);
    }
    ctx.putImageData(data, k * SIZE, 0);
  });
  return c.toDataURL('image/png');
}

export function errorText(e) {
  if (!e) return String(e);
  return e.message || (e.exception && e.exception.message) || String(e);
}

// The same framing for both clients: a 3/4 view from the front (+Z in glTF), a little from above,
// at the distance where the input's bounding box just fits the view. frame and VIEW_DIR are in
// glTF's coordinates; Babylon's are the same with X mirrored.
export const VIEW_DIR = [0.55, 0.45, 0.7];
export const FOV = 0.7;
export function framing(box) {
  const c = box.min.map((v, i) => (v + box.max[i]) / 2);
  const half = box.min.map((v, i) => Math.max((box.max[i] - v) / 2, 1e-6));
  const r = Math.hypot(...half);
  const n = Math.hypot(...VIEW_DIR);
  const dir = VIEW_DIR.map((v) => v / n);
  const right = [dir[2], 0, -dir[0]].map((v) => v / Math.hypot(dir[0], dir[2]));
  const up = [dir[1] * right[2], dir[2] * right[0] - dir[0] * right[2], -dir[1] * right[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const t = Math.tan(FOV / 2) / 1.08; // 8 % margin
  let dist = 0;
  for (let k = 0; k < 8; k++) {
    const p = half.map((h, i) => ((k >> i) & 1 ? h : -h));
    dist = Math.max(dist, dot(p, dir) + Math.abs(dot(p, right)) / t, dot(p, dir) + Math.abs(dot(p, up)) / t);
  }
  return { c, r, dist, dir };
}
