// Image statistics for comparing the viewer's canvas with the MGSO rasterizer's render,
// computed inside the page (canvas 2D context): no image library needed in node.

export const BACKGROUND_LEVEL = 16; // a pixel is background when its max channel is <= 16
export const FRACTION_TOLERANCE = 0.1; // |non-background fraction difference|
export const COLOUR_TOLERANCE = 0.08; // |mean colour difference| per channel, 0..1

// Runs in the page: decodes each image URL (data: or same-origin) and returns
// {width, height, fraction, mean: [r, g, b]} for each.
export async function imageStatistics(page, urls) {
  return page.evaluate(async (list, level) => {
    const out = [];
    for (const url of list) {
      const img = new Image();
      img.src = url;
      await img.decode();
      const canvas = document.createElement("canvas");
      canvas.width = img.naturalWidth;
      canvas.height = img.naturalHeight;
      const ctx = canvas.getContext("2d", { willReadFrequently: true });
      ctx.drawImage(img, 0, 0);
      const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
      let n = 0;
      const sum = [0, 0, 0];
      for (let i = 0; i < data.length; i += 4) {
        if (Math.max(data[i], data[i + 1], data[i + 2]) > level) {
          n += 1;
          sum[0] += data[i];
          sum[1] += data[i + 1];
          sum[2] += data[i + 2];
        }
      }
      const pixels = canvas.width * canvas.height;
      out.push({
        width: canvas.width,
        height: canvas.height,
        fraction: n / pixels,
        mean: n ? sum.map((s) => s / n / 255) : [0, 0, 0],
      });
    }
    return out;
  }, urls, BACKGROUND_LEVEL);
}

// Runs in the page: the mean absolute difference per channel (0..1) and the PSNR (dB)
// between two images of the same size; null when the sizes differ.
export async function pixelDifference(page, urlA, urlB) {
  return page.evaluate(async (a, b) => {
    const pixels = async (url) => {
      const img = new Image();
      img.src = url;
      await img.decode();
      const canvas = document.createElement("canvas");
      canvas.width = img.naturalWidth;
      canvas.height = img.naturalHeight;
      const ctx = canvas.getContext("2d", { willReadFrequently: true });
      ctx.drawImage(img, 0, 0);
      return ctx.getImageData(0, 0, canvas.width, canvas.height);
    };
    const [A, B] = [await pixels(a), await pixels(b)];
    if (A.width !== B.width || A.height !== B.height) return null;
    const abs = [0, 0, 0];
    let sq = 0;
    for (let i = 0; i < A.data.length; i += 4) {
      for (let c = 0; c < 3; ++c) {
        const d = (A.data[i + c] - B.data[i + c]) / 255;
        abs[c] += Math.abs(d);
        sq += d * d;
      }
    }
    const n = A.width * A.height;
    const mse = sq / (3 * n);
    return { meanAbs: abs.map((x) => x / n), psnr: mse > 0 ? -10 * Math.log10(mse) : Infinity };
  }, urlA, urlB);
}

// Whether two statistics agree within the tolerances; with the differences.
export function agree(a, b) {
  const fraction = Math.abs(a.fraction - b.fraction);
  const colour = a.mean.map((m, i) => Math.abs(m - b.mean[i]));
  return {
    match: fraction <= FRACTION_TOLERANCE && colour.every((d) => d <= COLOUR_TOLERANCE),
    fraction,
    colour,
  };
}

export function describe(s) {
  return `${s.width}x${s.height}, non-background ${(100 * s.fraction).toFixed(1)} %, mean colour [${s.mean.map((m) => m.toFixed(3)).join(", ")}]`;
}
