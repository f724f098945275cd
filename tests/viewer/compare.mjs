// Image statistics for comparing the viewer's canvas with the MGSO rasterizer's render. The
// page decodes the images (no image library needed in node); node compares the pixels.

export const BACKGROUND_LEVEL = 16; // a pixel is background when its max channel is <= 16
export const FRACTION_TOLERANCE = 0.1; // |non-background fraction difference|
export const COLOUR_TOLERANCE = 0.08; // |mean colour difference| per channel, 0..1

// Decodes each image URL (data: or same-origin) in the page (canvas 2D context) and returns
// {width, height, data} for each, data the RGBA bytes as a node Buffer.
export async function decodeImages(page, urls) {
  const decoded = await page.evaluate(async (list) => {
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
      let binary = "";
      for (let i = 0; i < data.length; i += 0x8000) {
        binary += String.fromCharCode.apply(null, data.subarray(i, i + 0x8000));
      }
      out.push({ width: canvas.width, height: canvas.height, base64: btoa(binary) });
    }
    return out;
  }, urls);
  return decoded.map((d) => ({ width: d.width, height: d.height, data: Buffer.from(d.base64, "base64") }));
}

// {width, height, fraction, mean: [r, g, b]}: the fraction of pixels that are not
// background and their mean colour (0..1).
export function imageStatistics(image) {
  const { data } = image;
  let n = 0;
  const sum = [0, 0, 0];
  for (let i = 0; i < data.length; i += 4) {
    if (Math.max(data[i], data[i + 1], data[i + 2]) > BACKGROUND_LEVEL) {
      n += 1;
      sum[0] += data[i];
      sum[1] += data[i + 1];
      sum[2] += data[i + 2];
    }
  }
  return {
    width: image.width,
    height: image.height,
    fraction: n / (image.width * image.height),
    mean: n ? sum.map((s) => s / n / 255) : [0, 0, 0],
  };
}

// The mean absolute difference per channel (0..1) and the PSNR (dB) between two decoded
// images; null when their sizes differ.
export function pixelDifference(a, b) {
  if (a.width !== b.width || a.height !== b.height) return null;
  const abs = [0, 0, 0];
  let sq = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    for (let c = 0; c < 3; ++c) {
      const d = (a.data[i + c] - b.data[i + c]) / 255;
      abs[c] += Math.abs(d);
      sq += d * d;
    }
  }
  const n = a.width * a.height;
  const mse = sq / (3 * n);
  return { meanAbs: abs.map((x) => x / n), psnr: mse > 0 ? -10 * Math.log10(mse) : Infinity };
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
