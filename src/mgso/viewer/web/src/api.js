// The viewer's HTTP API (docs/viewer_api.md): requests and the binary formats.

export class HttpError extends Error {
  constructor(url, status) {
    super(`${url}: HTTP ${status}`);
    this.url = url;
    this.status = status;
  }
}

async function request(url, { signal } = {}) {
  const response = await fetch(url, { cache: "no-store", signal });
  if (!response.ok) {
    // Drain the body so the connection can be reused.
    await response.arrayBuffer().catch(() => {});
    throw new HttpError(url, response.status);
  }
  return response;
}

export async function getJSON(url, options) {
  return (await request(url, options)).json();
}

export async function getText(url, options) {
  return (await request(url, options)).text();
}

export async function getBinary(url, options) {
  return (await request(url, options)).arrayBuffer();
}

function magic(view, offset, text) {
  for (let i = 0; i < text.length; ++i) {
    if (view.getUint8(offset + i) !== text.charCodeAt(i)) return false;
  }
  return true;
}

export const MAP_RECORD_BYTES = 60;
export const MAP_RECORD_FLOATS = 15;

// /api/map?since=V. Returns {version, reset, changedCount, changedIds (Uint32Array),
// changed (Float32Array, 14 floats per record: position 3, scale 3, rotation w x y z,
// opacity, colour 3), removed (Uint32Array)}.
export function parseMapDelta(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < 24 || !magic(view, 0, "MGSOMAP1")) {
    throw new Error("map delta: not an MGSOMAP1 answer");
  }
  const version = view.getUint32(8, true);
  const reset = view.getUint32(12, true) !== 0;
  const changedCount = view.getUint32(16, true);
  const removedCount = view.getUint32(20, true);
  const expected = 24 + changedCount * MAP_RECORD_BYTES + removedCount * 4;
  if (buffer.byteLength !== expected) {
    throw new Error(`map delta: ${buffer.byteLength} bytes, the header says ${expected}`);
  }
  const changedIds = new Uint32Array(changedCount);
  const changed = new Float32Array(changedCount * 14);
  let offset = 24;
  for (let i = 0; i < changedCount; ++i) {
    changedIds[i] = view.getUint32(offset, true);
    offset += 4;
    const base = i * 14;
    for (let j = 0; j < 14; ++j) {
      changed[base + j] = view.getFloat32(offset, true);
      offset += 4;
    }
  }
  const removed = new Uint32Array(removedCount);
  for (let i = 0; i < removedCount; ++i) {
    removed[i] = view.getUint32(offset, true);
    offset += 4;
  }
  return { version, reset, changedCount, changedIds, changed, removed };
}

// /api/points. Returns {count, positions (Float32Array xyz), colors (Uint8Array rgb),
// sources (Uint8Array)}.
export function parsePoints(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < 12 || !magic(view, 0, "MGSOPTS1")) {
    throw new Error("points: not an MGSOPTS1 answer");
  }
  const count = view.getUint32(8, true);
  if (buffer.byteLength !== 12 + count * 16) {
    throw new Error(`points: ${buffer.byteLength} bytes for ${count} points`);
  }
  const positions = new Float32Array(count * 3);
  const colors = new Uint8Array(count * 3);
  const sources = new Uint8Array(count);
  let offset = 12;
  for (let i = 0; i < count; ++i) {
    positions[i * 3] = view.getFloat32(offset, true);
    positions[i * 3 + 1] = view.getFloat32(offset + 4, true);
    positions[i * 3 + 2] = view.getFloat32(offset + 8, true);
    colors[i * 3] = view.getUint8(offset + 12);
    colors[i * 3 + 1] = view.getUint8(offset + 13);
    colors[i * 3 + 2] = view.getUint8(offset + 14);
    sources[i] = view.getUint8(offset + 15);
    offset += 16;
  }
  return { count, positions, colors, sources };
}
