// A mock of MGSO's viewer server (docs/viewer_api.md) for working on the page without the
// C++ server: serves the API from an existing run folder, optionally replaying it as a
// live run.
//
//   node dev_server.mjs RUN_DIR [--port 8090] [--dataset DIR] [--renders DIR]
//                       [--live SECONDS] [--exit-after-done] [--assets DIR]
//
// RUN_DIR: an `mgso run` output (map.ply, trajectory.txt, keyframes.txt, points.ply,
// metrics.json). --dataset: the TUM-layout dataset (input frames, camera.txt, ground
// truth); default: metrics.json's "dataset". --renders: an `mgso eval render --every 1
// --save DIR` folder for /api/frames/k/render.*; without it, any PNG of RUN_DIR/renders.
// --live: replay the run as a live one over SECONDS (poses, map deltas with changed and
// removed Gaussians, live frames, stats events). --assets: serve built assets from DIR;
// default: build them (build.mjs) into a temporary folder at start and on every page load.
// Prints `viewer: http://127.0.0.1:PORT/` when serving, as `mgso view` does.
import http from "node:http";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));

// ---- arguments ------------------------------------------------------------------------

function parseArgs(argv) {
  const options = { port: 8090, live: 0, exitAfterDone: false };
  const rest = [];
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === "--port") options.port = Number(value());
    else if (a === "--dataset") options.dataset = value();
    else if (a === "--renders") options.renders = value();
    else if (a === "--assets") options.assets = value();
    else if (a === "--live") options.live = Number(value());
    else if (a === "--exit-after-done") options.exitAfterDone = true;
    else if (a.startsWith("--")) throw new Error(`unknown option ${a}`);
    else rest.push(a);
  }
  if (rest.length !== 1) throw new Error("usage: node dev_server.mjs RUN_DIR [options]");
  options.run = path.resolve(rest[0]);
  return options;
}

// ---- run folder readers ---------------------------------------------------------------

function readTrajectory(file) {
  if (!fs.existsSync(file)) return [];
  const out = [];
  let segment = 0;
  for (const raw of fs.readFileSync(file, "utf8").split("\n")) {
    const line = raw.trim();
    if (!line) continue;
    const seg = /^#\s*segment\s+(\d+)/.exec(line);
    if (seg) {
      segment = Number(seg[1]);
      continue;
    }
    if (line.startsWith("#")) continue;
    const v = line.split(/\s+/).map(Number);
    if (v.length < 8 || v.some((x) => !Number.isFinite(x))) continue;
    // File: t tx ty tz qx qy qz qw; API: q = [w, x, y, z].
    out.push({ t: v[0], segment, p: [v[1], v[2], v[3]], q: [v[7], v[4], v[5], v[6]] });
  }
  return out;
}

function readPlyHeader(buffer) {
  const end = buffer.indexOf("end_header\n");
  if (end < 0) throw new Error("PLY without end_header");
  const header = buffer.subarray(0, end).toString("latin1").split("\n");
  const properties = [];
  let count = 0;
  let inVertex = false;
  let format = "";
  for (const line of header) {
    const w = line.trim().split(/\s+/);
    if (w[0] === "format") format = w[1];
    if (w[0] === "element") {
      inVertex = w[1] === "vertex";
      if (inVertex) count = Number(w[2]);
    } else if (w[0] === "property" && inVertex) {
      properties.push({ type: w[1], name: w[2] });
    }
  }
  if (format !== "binary_little_endian") throw new Error(`PLY format ${format}: only binary_little_endian`);
  const sizes = { float: 4, float32: 4, double: 8, float64: 8, uchar: 1, uint8: 1, char: 1, int8: 1, int: 4, int32: 4, uint: 4, uint32: 4, short: 2, int16: 2, ushort: 2, uint16: 2 };
  let offset = 0;
  const layout = {};
  for (const p of properties) {
    layout[p.name] = { offset, type: p.type };
    offset += sizes[p.type];
  }
  return { count, stride: offset, layout, dataStart: end + "end_header\n".length };
}

function readValue(view, at, type) {
  switch (type) {
    case "float": case "float32": return view.getFloat32(at, true);
    case "double": case "float64": return view.getFloat64(at, true);
    case "uchar": case "uint8": return view.getUint8(at);
    case "char": case "int8": return view.getInt8(at);
    case "int": case "int32": return view.getInt32(at, true);
    case "uint": case "uint32": return view.getUint32(at, true);
    case "short": case "int16": return view.getInt16(at, true);
    case "ushort": case "uint16": return view.getUint16(at, true);
    default: throw new Error(`PLY type ${type}`);
  }
}

// The map's Gaussians as 14 floats each (the API's record without the id).
function readGaussians(file) {
  if (!fs.existsSync(file)) return new Float32Array(0);
  const buffer = fs.readFileSync(file);
  const { count, stride, layout, dataStart } = readPlyHeader(buffer);
  const view = new DataView(buffer.buffer, buffer.byteOffset, buffer.byteLength);
  const out = new Float32Array(count * 14);
  const C0 = 0.28209479177387814;
  const get = (i, name) => readValue(view, dataStart + i * stride + layout[name].offset, layout[name].type);
  for (let i = 0; i < count; ++i) {
    const o = i * 14;
    out[o] = get(i, "x");
    out[o + 1] = get(i, "y");
    out[o + 2] = get(i, "z");
    for (let k = 0; k < 3; ++k) out[o + 3 + k] = Math.exp(get(i, `scale_${k}`));
    const q = [0, 1, 2, 3].map((k) => get(i, `rot_${k}`));
    const n = Math.hypot(...q) || 1;
    for (let k = 0; k < 4; ++k) out[o + 6 + k] = q[k] / n;
    out[o + 10] = 1 / (1 + Math.exp(-get(i, "opacity")));
    for (let k = 0; k < 3; ++k) out[o + 11 + k] = Math.min(1, Math.max(0, 0.5 + C0 * get(i, `f_dc_${k}`)));
  }
  return out;
}

function readPoints(file) {
  if (!fs.existsSync(file)) return null;
  const buffer = fs.readFileSync(file);
  const { count, stride, layout, dataStart } = readPlyHeader(buffer);
  const view = new DataView(buffer.buffer, buffer.byteOffset, buffer.byteLength);
  const out = Buffer.alloc(12 + count * 16);
  out.write("MGSOPTS1", 0, "latin1");
  out.writeUInt32LE(count, 8);
  const get = (i, name, fallback = 0) =>
    layout[name] ? readValue(view, dataStart + i * stride + layout[name].offset, layout[name].type) : fallback;
  for (let i = 0; i < count; ++i) {
    const o = 12 + i * 16;
    out.writeFloatLE(get(i, "x"), o);
    out.writeFloatLE(get(i, "y"), o + 4);
    out.writeFloatLE(get(i, "z"), o + 8);
    out.writeUInt8(get(i, "red", 200), o + 12);
    out.writeUInt8(get(i, "green", 200), o + 13);
    out.writeUInt8(get(i, "blue", 200), o + 14);
    out.writeUInt8(get(i, "source", 0), o + 15);
  }
  return out;
}

function readCamera(dataset) {
  const file = dataset && path.join(dataset, "camera.txt");
  if (!file || !fs.existsSync(file)) return null;
  const lines = fs.readFileSync(file, "utf8").split("\n").map((l) => l.trim().split(/\s+/));
  let [fx, fy, cx, cy] = lines[0].slice(lines[0][0].match(/^[A-Za-z]/) ? 1 : 0).map(Number);
  const [width, height] = (lines[3] && lines[3].length >= 2 ? lines[3] : lines[1]).map(Number);
  if (fx < 2) {
    // DSO's relative intrinsics.
    fx *= width; fy *= height; cx = cx * width - 0.5; cy = cy * height - 0.5;
  }
  return { width, height, fx, fy, cx, cy };
}

function readTimestampedFiles(dataset, listName) {
  const file = dataset && path.join(dataset, listName);
  if (!file || !fs.existsSync(file)) return [];
  const out = [];
  for (const line of fs.readFileSync(file, "utf8").split("\n")) {
    if (!line.trim() || line.startsWith("#")) continue;
    const [t, name] = line.trim().split(/\s+/);
    out.push({ t: Number(t), file: path.join(dataset, name) });
  }
  return out;
}

function nearest(list, t, tolerance = 2e-3) {
  let best = null;
  for (const e of list) {
    if (Math.abs(e.t - t) <= tolerance && (!best || Math.abs(e.t - t) < Math.abs(best.t - t))) best = e;
  }
  return best;
}

// Sim(3) from ground truth to the estimate (Horn's quaternion method), applied to the
// ground truth; [] when there are too few matches.
function alignGroundTruth(groundTruth, estimate, segment) {
  const pairs = [];
  for (const e of estimate) {
    if (e.segment !== segment) continue;
    const g = nearest(groundTruth, e.t, 0.01);
    if (g) pairs.push([g.p, e.p]);
  }
  if (pairs.length < 3) return [];
  const mean = (k) => [0, 1, 2].map((d) => pairs.reduce((s, p) => s + p[k][d], 0) / pairs.length);
  const ma = mean(0);
  const mb = mean(1);
  const S = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  let va = 0;
  let vb = 0;
  for (const [a, b] of pairs) {
    const da = a.map((x, d) => x - ma[d]);
    const db = b.map((x, d) => x - mb[d]);
    va += da[0] ** 2 + da[1] ** 2 + da[2] ** 2;
    vb += db[0] ** 2 + db[1] ** 2 + db[2] ** 2;
    for (let r = 0; r < 3; ++r) for (let c = 0; c < 3; ++c) S[r][c] += da[r] * db[c];
  }
  const [[xx, xy, xz], [yx, yy, yz], [zx, zy, zz]] = S;
  const N = [
    [xx + yy + zz, yz - zy, zx - xz, xy - yx],
    [yz - zy, xx - yy - zz, xy + yx, zx + xz],
    [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
    [xy - yx, zx + xz, yz + zy, -xx - yy + zz],
  ];
  const shift = N.flat().reduce((s, x) => s + Math.abs(x), 0) + 1e-12;
  let q = [1, 0.1, 0.1, 0.1];
  for (let it = 0; it < 500; ++it) {
    const next = N.map((row, r) => row.reduce((s, x, c) => s + x * q[c], 0) + shift * q[r]);
    const n = Math.hypot(...next);
    q = next.map((x) => x / n);
  }
  const [w, x, y, z] = q;
  const R = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  const s = Math.sqrt(vb / va);
  const apply = (p) => [0, 1, 2].map((r) => s * (R[r][0] * p[0] + R[r][1] * p[1] + R[r][2] * p[2]) + mb[r] - s * (R[r][0] * ma[0] + R[r][1] * ma[1] + R[r][2] * ma[2]));
  const mul = (a, b) => [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
  ];
  return groundTruth.map((g) => ({ t: g.t, p: apply(g.p), q: mul(q, g.q) }));
}

// ---- the run, finished or replayed live -----------------------------------------------

class Run {
  constructor(options) {
    const dir = options.run;
    this.dir = dir;
    this.options = options;
    this.metrics = fs.existsSync(path.join(dir, "metrics.json")) ? JSON.parse(fs.readFileSync(path.join(dir, "metrics.json"), "utf8")) : {};
    this.dataset = options.dataset ? path.resolve(options.dataset) : typeof this.metrics.dataset === "string" ? this.metrics.dataset : null;
    if (this.dataset && !fs.existsSync(this.dataset)) this.dataset = null;
    this.camera = readCamera(this.dataset);
    this.estimate = readTrajectory(path.join(dir, "trajectory.txt"));
    this.keyframes = readTrajectory(path.join(dir, "keyframes.txt"));
    this.mapSegment = this.metrics.map_segment ?? 0;
    this.gaussians = readGaussians(path.join(dir, "map.ply"));
    this.numGaussians = this.gaussians.length / 14;
    this.points = readPoints(path.join(dir, "points.ply"));
    this.frames = readTimestampedFiles(this.dataset, "rgb.txt");
    const gtRaw = readTimestampedFiles(this.dataset, "groundtruth.txt").length ? this.readGroundTruthRaw() : [];
    this.groundTruth = alignGroundTruth(gtRaw, this.estimate, this.mapSegment);
    this.renders = this.readRenders(options.renders);
    this.start = Date.now();
    this.liveSeconds = options.live;
    this.versions = 40;
  }

  readGroundTruthRaw() {
    const out = [];
    for (const line of fs.readFileSync(path.join(this.dataset, "groundtruth.txt"), "utf8").split("\n")) {
      if (!line.trim() || line.startsWith("#")) continue;
      const v = line.trim().split(/\s+/).map(Number);
      if (v.length >= 8) out.push({ t: v[0], p: [v[1], v[2], v[3]], q: [v[7], v[4], v[5], v[6]] });
    }
    return out;
  }

  readRenders(dir) {
    if (dir) {
      const results = JSON.parse(fs.readFileSync(path.join(dir, "results.json"), "utf8"));
      return results.frames.map((f) => ({ t: f.timestamp, file: path.join(dir, "renders", `${String(f.index).padStart(6, "0")}.png`) }));
    }
    const folder = path.join(this.dir, "renders");
    const any = fs.existsSync(folder) ? fs.readdirSync(folder).filter((f) => f.endsWith(".png")).sort() : [];
    return any.length ? [{ t: null, file: path.join(folder, any[0]) }] : [];
  }

  get live() {
    return this.liveSeconds > 0;
  }

  progress() {
    if (!this.live) return 1;
    return Math.min(1, (Date.now() - this.start) / 1000 / this.liveSeconds);
  }

  // Replay: the map version now, and what is visible at a version.
  version() {
    if (!this.live) return 1;
    return Math.max(1, Math.ceil(this.progress() * this.versions));
  }

  addedAt(id) {
    return this.live ? 1 + Math.floor((id / this.numGaussians) * this.versions) : 1;
  }

  removedAt(id) {
    // Live replay: every 97th Gaussian is removed three versions after it appeared.
    return this.live && id % 97 === 0 ? this.addedAt(id) + 3 : Infinity;
  }

  present(id, v) {
    return this.addedAt(id) <= v && this.removedAt(id) > v;
  }

  poses() {
    if (!this.live) return this.estimate.length;
    return Math.min(this.estimate.length, Math.floor(this.progress() * this.estimate.length) + 1);
  }

  done() {
    return this.progress() >= 1;
  }

  info() {
    return {
      mode: this.live ? "live" : "run",
      title: path.basename(this.dir),
      camera: this.camera,
      map_segment: this.mapSegment,
      has_map: this.numGaussians > 0,
      has_points: !!this.points && (!this.live || this.poses() > 3),
      has_ground_truth: this.groundTruth.length > 0,
      has_input_frames: this.frames.length > 0,
      poses: this.poses(),
    };
  }

  trajectory(since) {
    const total = this.poses();
    const lastT = total ? this.estimate[total - 1].t : -Infinity;
    return {
      total,
      since,
      map_segment: this.mapSegment,
      estimate: this.estimate.slice(since, total),
      keyframes: this.keyframes.filter((k) => k.t <= lastT),
      ground_truth: this.groundTruth.filter((g) => !this.live || g.t <= lastT),
    };
  }

  mapDelta(since) {
    const v = this.version();
    const reset = since === 0 || since > v;
    const changed = [];
    const removed = [];
    for (let id = 0; id < this.numGaussians; ++id) {
      const now = this.present(id, v);
      if (reset) {
        if (now) changed.push(id);
        continue;
      }
      const before = this.present(id, since);
      // Live replay: a few Gaussians change at every version (same data: the ids count).
      if (now && (!before || (this.live && id % 13 === v % 13 && since < v))) changed.push(id);
      else if (before && !now) removed.push(id);
    }
    const out = Buffer.alloc(24 + changed.length * 60 + removed.length * 4);
    out.write("MGSOMAP1", 0, "latin1");
    out.writeUInt32LE(v, 8);
    out.writeUInt32LE(reset ? 1 : 0, 12);
    out.writeUInt32LE(changed.length, 16);
    out.writeUInt32LE(removed.length, 20);
    let o = 24;
    for (const id of changed) {
      out.writeUInt32LE(id, o);
      o += 4;
      for (let k = 0; k < 14; ++k) {
        out.writeFloatLE(this.gaussians[id * 14 + k], o);
        o += 4;
      }
    }
    for (const id of removed) {
      out.writeUInt32LE(id, o);
      o += 4;
    }
    return out;
  }

  gaussianCount() {
    const v = this.version();
    let n = 0;
    for (let id = 0; id < this.numGaussians; ++id) if (this.present(id, v)) ++n;
    return n;
  }

  frameFile(k) {
    const e = this.estimate[k];
    return e ? nearest(this.frames, e.t)?.file ?? null : null;
  }

  renderFile(k) {
    const e = this.estimate[k];
    if (!e || e.segment !== this.mapSegment || this.renders.length === 0) return null;
    if (this.renders[0].t === null) return this.renders[0].file;
    return nearest(this.renders, e.t)?.file ?? null;
  }

  stats() {
    const m = this.metrics;
    const poses = this.poses();
    const f = this.progress();
    const last = this.estimate[poses - 1];
    const frameIndex = last ? this.frames.findIndex((fr) => Math.abs(fr.t - last.t) < 2e-3) : -1;
    return {
      frames: this.live ? Math.max(frameIndex + 1, poses) : m.frames ?? poses,
      tracked: this.live ? poses : m.tracked_frames ?? poses,
      dropped: this.live ? 0 : m.dropped_frames ?? 0,
      fps: this.live ? 29.5 + Math.random() : m.tracking_fps ?? 0,
      keyframes: this.trajectory(0).keyframes.length,
      gaussians: this.live ? this.gaussianCount() : this.numGaussians,
      iterations: Math.round(f * (m.mapping_iterations ?? 1000)),
      iterations_per_s: this.live ? 30 + 5 * Math.random() : m.mapping_iterations_per_s ?? 0,
      shed_level: this.live ? Math.floor(f * 4) % 3 : m.load_shedding?.max_level ?? 0,
      map_version: this.version(),
      poses,
      frame_id: frameIndex,
      done: this.done(),
    };
  }
}

// ---- static files and the run folder --------------------------------------------------

const TYPES = {
  ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8",
  ".json": "application/json", ".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg",
  ".txt": "text/plain; charset=utf-8", ".yaml": "text/plain; charset=utf-8", ".md": "text/plain; charset=utf-8",
  ".ply": "application/octet-stream", ".svg": "image/svg+xml",
};

function contentType(file) {
  return TYPES[path.extname(file).toLowerCase()] ?? "application/octet-stream";
}

// A file of `root` named by the URL path `rel` (still percent-encoded), or null when it is
// not a regular file inside root (.., hidden names, symlinks, absolute paths).
function safeFile(root, rel) {
  let decoded;
  try {
    decoded = decodeURIComponent(rel);
  } catch {
    return null;
  }
  if (!decoded || decoded.includes("\0") || decoded.includes("\\")) return null;
  const parts = decoded.split("/");
  if (parts.some((p) => p === "" || p === "." || p === ".." || p.startsWith("."))) return null;
  let current = root;
  for (const part of parts) {
    current = path.join(current, part);
    let st;
    try {
      st = fs.lstatSync(current);
    } catch {
      return null;
    }
    if (st.isSymbolicLink()) return null;
  }
  const st = fs.statSync(current);
  return st.isFile() ? current : null;
}

function listFiles(root) {
  const out = [];
  const walk = (dir, prefix) => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      if (entry.name.startsWith(".")) continue;
      const rel = prefix ? `${prefix}/${entry.name}` : entry.name;
      if (entry.isDirectory()) walk(path.join(dir, entry.name), rel);
      else if (entry.isFile()) out.push(rel);
    }
  };
  walk(root, "");
  return out.sort();
}

// ---- server ---------------------------------------------------------------------------

async function main() {
  const options = parseArgs(process.argv.slice(2));
  let assets = options.assets ? path.resolve(options.assets) : null;
  let build = null;
  if (!assets) {
    ({ build } = await import("./build.mjs"));
    assets = fs.mkdtempSync(path.join(os.tmpdir(), "mgso-viewer-assets-"));
    await build(assets, { minify: false, sourcemap: "inline" });
  }
  const run = new Run(options);
  console.error(`dev_server: ${run.estimate.length} poses, ${run.numGaussians} Gaussians, ` +
    `${run.points ? (run.points.length - 12) / 16 : 0} points, camera ${JSON.stringify(run.camera)}, ` +
    `dataset ${run.dataset ?? "none"}, ${run.groundTruth.length} ground-truth poses` +
    `${run.live ? `, live replay over ${run.liveSeconds} s` : ""}`);

  const send = (res, status, body, type = "text/plain; charset=utf-8") => {
    res.writeHead(status, { "Content-Type": type, "Cache-Control": "no-store", "Content-Length": Buffer.byteLength(body) });
    res.end(body);
  };
  const json = (res, value) => send(res, 200, JSON.stringify(value), "application/json");
  const file = (res, f, type) => (f ? send(res, 200, fs.readFileSync(f), type ?? contentType(f)) : send(res, 404, "not found\n"));

  const server = http.createServer(async (req, res) => {
    try {
      if (req.method !== "GET" && req.method !== "HEAD") return send(res, 405, "GET only\n");
      const url = new URL(req.url, "http://localhost");
      const rawPath = req.url.split("?")[0];
      const p = url.pathname;
      if (rawPath === "/" || rawPath === "/index.html") {
        if (build) await build(assets, { minify: false, sourcemap: "inline" });
        return file(res, path.join(assets, "index.html"));
      }
      if (rawPath.startsWith("/assets/")) return file(res, safeFile(assets, rawPath.slice("/assets/".length)));
      if (rawPath.startsWith("/run/")) return file(res, safeFile(run.dir, rawPath.slice("/run/".length)));
      if (p === "/api/info") return json(res, run.info());
      if (p === "/api/trajectory") return json(res, run.trajectory(Number(url.searchParams.get("since") ?? 0) || 0));
      if (p === "/api/points") return run.points && run.info().has_points ? send(res, 200, run.points, "application/octet-stream") : send(res, 404, "no points\n");
      if (p === "/api/map") return send(res, 200, run.mapDelta(Number(url.searchParams.get("since") ?? 0) || 0), "application/octet-stream");
      if (p === "/api/metrics") return json(res, run.live && !run.done() ? {} : run.metrics);
      if (p === "/api/files") return json(res, { files: listFiles(run.dir) });
      const frame = /^\/api\/frames\/(\d+)\/(render|input)\.(png|jpg)$/.exec(p);
      if (frame) {
        const k = Number(frame[1]);
        if (k >= run.poses()) return send(res, 404, "no such pose\n");
        return file(res, frame[2] === "render" ? run.renderFile(k) : run.frameFile(k), "image/png");
      }
      if (p === "/api/live/frame.jpg" || p === "/api/live/render.jpg") {
        if (!run.live) return send(res, 404, "not live\n");
        const k = run.poses() - 1;
        return file(res, p.endsWith("frame.jpg") ? run.frameFile(k) : run.renderFile(k), "image/png");
      }
      if (p === "/api/events") {
        res.writeHead(200, { "Content-Type": "text/event-stream", "Cache-Control": "no-store", Connection: "close" });
        const tick = () => {
          const stats = run.stats();
          res.write(`event: stats\ndata: ${JSON.stringify(stats)}\n\n`);
          if (stats.done) {
            clearInterval(timer);
            res.end();
            if (options.exitAfterDone) setTimeout(() => process.exit(0), 3000);
          }
        };
        const timer = setInterval(tick, 500);
        req.on("close", () => clearInterval(timer));
        tick();
        return;
      }
      return send(res, 404, "not found\n");
    } catch (error) {
      console.error(`dev_server: ${req.url}: ${error.stack}`);
      if (!res.headersSent) send(res, 500, `${error.message}\n`);
    }
  });
  server.listen(options.port, "127.0.0.1", () => {
    console.log(`viewer: http://127.0.0.1:${server.address().port}/`);
  });
  const stop = () => {
    server.close();
    process.exit(0);
  };
  process.on("SIGINT", stop);
  process.on("SIGTERM", stop);
}

main().catch((error) => {
  console.error(`dev_server: ${error.message}`);
  process.exit(1);
});
