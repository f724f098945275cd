// The "Plots" section: small inline SVG charts drawn from the run's own data (map quality
// per evaluated frame, tracking latency per frame, trajectory error against the ground
// truth), the report images of `mgso eval report` and the renders/ strips of `mgso run`.
//
// Charts are built once per data change (never per animation frame); a hover readout only
// moves a guide line.
import { fmtInt, fmtNum, fmtSig, h, isNumber, runUrl } from "./format.js";

const SVG_NS = "http://www.w3.org/2000/svg";

// Chart geometry in SVG units (the chart is scaled to the panel's width).
const W = 358;
const MARGIN = { left: 38, right: 10, top: 8, bottom: 24 };

export const PLOT_COLORS = {
  psnr: "#2ee6c5",
  ssim: "#7aa2ff",
  latency: "#7aa2ff",
  onDemand: "#ffb547",
  error: "#ff9e3d",
  ref: "#aab4c3",
  ref2: "#ff5c8a",
  grid: "#1e2530",
  axis: "#2c3544",
  tick: "#7d8899",
};

const GT_MATCH_S = 0.02; // an estimate pose and its ground truth: at most 20 ms apart
const LIVE_TRAJECTORY_INTERVAL_MS = 1500; // live: the error chart follows at most this often
const LIVE_STATS_INTERVAL_MS = 2000; // live: the throughput chart follows at most this often
const LIVE_STATS_SAMPLES = 1200; // live: samples kept (halved, every other one, when full)

function s(tag, attrs = {}, ...children) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    node.setAttribute(key, String(value));
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

const r1 = (v) => Math.round(v * 10) / 10;
const plural = (n, word) => `${fmtInt(n)} ${word}${n === 1 ? "" : "s"}`;

// ---- scales and ticks -------------------------------------------------------------------

// About `count` round ticks (1, 2, 5 × 10^k) covering [lo, hi].
export function niceTicks(lo, hi, count = 4) {
  if (!(hi > lo)) return { ticks: [lo], step: 1 };
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / mag;
  const step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  const ticks = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  }
  return { ticks, step };
}

// A domain [lo, hi] padded to round ticks; `zero` keeps 0 in it.
function niceDomain(values, { zero = false, pad = 0.06, count = 4 } = {}) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (!isNumber(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  if (!(hi >= lo)) return [0, 1];
  if (zero) lo = Math.min(lo, 0);
  if (hi === lo) {
    const d = Math.abs(hi) > 0 ? Math.abs(hi) * 0.05 : 1;
    lo -= d;
    hi += d;
  } else {
    const d = (hi - lo) * pad;
    if (!(zero && lo === 0)) lo -= d;
    hi += d;
  }
  const { step } = niceTicks(lo, hi, count);
  const nlo = Math.floor(lo / step + 1e-9) * step;
  const nhi = Math.ceil(hi / step - 1e-9) * step;
  return [zero && lo >= 0 ? Math.max(0, nlo) : nlo, nhi];
}

// Ticks of a logarithmic axis: 1, 2, 5 × 10^k inside [lo, hi].
function logTicks(lo, hi) {
  const ticks = [];
  for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); ++e) {
    for (const m of [1, 2, 5]) {
      const v = m * 10 ** e;
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push(v);
    }
  }
  return ticks;
}

// Tick labels with as many decimals as the step needs.
function stepFormat(step) {
  const decimals = Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9)));
  return (v) => v.toFixed(decimals);
}

const logFormat = (v) => (v >= 1 ? String(Math.round(v)) : fmtSig(v, 1));

// Index of the element of sorted `xs` nearest to x.
function nearestIndex(xs, x) {
  let lo = 0;
  let hi = xs.length - 1;
  if (hi < 0) return -1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (xs[mid] < x) lo = mid;
    else hi = mid;
  }
  return Math.abs(xs[lo] - x) <= Math.abs(xs[hi] - x) ? lo : hi;
}

// ---- the chart -------------------------------------------------------------------------

// A line chart as an SVG element.
//   series: [{xs, ys, color, line (default true), dots, fill, width, name}] (xs ascending)
//   refs:   [{y, color, label}] dashed horizontal lines with a label at the right
//   x, y:   {label, domain, format, log (y only), zero (y only)}
//   hover:  {series (index), text(i) → readout string}
//   readout: the element that shows the hover text (its text is restored on leave)
//   onPick(i): a click at the point nearest the pointer (series `hover.series`)
export function lineChart({ height = 130, series, refs = [], x = {}, y = {}, hover, readout, onPick }) {
  const plotW = W - MARGIN.left - MARGIN.right;
  const plotH = height - MARGIN.top - MARGIN.bottom;
  const x0 = MARGIN.left;
  const y0 = MARGIN.top;

  const allX = series.flatMap((sr) => [sr.xs[0], sr.xs[sr.xs.length - 1]]);
  let [xlo, xhi] = x.domain ?? niceDomain(allX, { pad: 0 });
  if (x.integer && xhi - xlo < 2) [xlo, xhi] = [Math.floor((xlo + xhi) / 2) - 1, Math.floor((xlo + xhi) / 2) + 1];
  const refYs = refs.map((r) => r.y).filter(isNumber);
  const yValues = [];
  for (const sr of series) for (const v of sr.ys) yValues.push(v);

  let ylo;
  let yhi;
  let yTicks;
  let yFmt;
  let yMap;
  if (y.log) {
    let lo = Infinity;
    let hi = 0;
    for (const v of [...yValues, ...refYs]) {
      if (v > 0 && v < lo) lo = v;
      if (v > hi) hi = v;
    }
    if (!(hi > 0)) [lo, hi] = [1, 10];
    // Bottom: the 1-2-5 value at or below the lowest; top: a little above the highest.
    ylo = Math.max(...[1, 2, 5].map((m) => m * 10 ** Math.floor(Math.log10(lo))).filter((v) => v <= lo * (1 + 1e-9)));
    yhi = Math.max(hi * 1.15, ylo * 5);
    yTicks = logTicks(ylo, yhi);
    const mantissa = (v) => Math.round(v / 10 ** Math.floor(Math.log10(v) + 1e-9));
    if (yTicks.length > 6) yTicks = yTicks.filter((v) => mantissa(v) !== 2);
    if (yTicks.length > 7) yTicks = yTicks.filter((v) => mantissa(v) === 1);
    yFmt = y.format ?? logFormat;
    const l0 = Math.log10(ylo);
    const l1 = Math.log10(yhi);
    yMap = (v) => y0 + plotH - ((Math.log10(Math.max(v, ylo)) - l0) / (l1 - l0)) * plotH;
  } else {
    [ylo, yhi] = y.domain ?? niceDomain([...yValues, ...refYs], { zero: y.zero, count: 4 });
    const t = niceTicks(ylo, yhi, 4);
    yTicks = t.ticks;
    yFmt = y.format ?? stepFormat(t.step);
    yMap = (v) => y0 + plotH - ((v - ylo) / (yhi - ylo || 1)) * plotH;
  }
  const xMap = (v) => x0 + ((v - xlo) / (xhi - xlo || 1)) * plotW;
  let xt = niceTicks(xlo, xhi, 5);
  if (x.integer && xt.step < 1) xt = niceTicks(xlo, xhi, Math.max(1, Math.floor(xhi - xlo)));
  const xFmt = x.format ?? stepFormat(xt.step);

  const svg = s("svg", { class: "chart-svg", viewBox: `0 0 ${W} ${height}`, role: "img", "aria-label": x.aria ?? "" });
  // Grid and axes.
  const grid = s("g", { class: "chart-grid" });
  for (const v of yTicks) {
    const py = r1(yMap(v));
    grid.append(s("line", { x1: x0, x2: x0 + plotW, y1: py, y2: py, stroke: PLOT_COLORS.grid }));
    grid.append(s("text", { x: x0 - 5, y: py, "text-anchor": "end", "dominant-baseline": "middle", class: "chart-tick" }, yFmt(v)));
  }
  for (const v of xt.ticks) {
    if (v < xlo - 1e-9 || v > xhi + 1e-9) continue;
    const px = r1(xMap(v));
    grid.append(s("line", { x1: px, x2: px, y1: y0 + plotH, y2: y0 + plotH + 3, stroke: PLOT_COLORS.axis }));
    grid.append(s("text", { x: px, y: y0 + plotH + 13, "text-anchor": "middle", class: "chart-tick" }, xFmt(v)));
  }
  grid.append(s("line", { x1: x0, x2: x0 + plotW, y1: y0 + plotH + 0.5, y2: y0 + plotH + 0.5, stroke: PLOT_COLORS.axis }));
  if (x.label) {
    grid.append(s("text", { x: x0 + plotW, y: height - 1, "text-anchor": "end", class: "chart-axis-label" }, x.label));
  }
  if (y.label) {
    grid.append(s("text", { x: 2, y: height - 1, "text-anchor": "start", class: "chart-axis-label" }, y.label));
  }
  svg.append(grid);

  // Data, clipped to the plot area.
  const clipId = `clip-${Math.random().toString(36).slice(2, 10)}`;
  svg.append(s("defs", {}, s("clipPath", { id: clipId }, s("rect", { x: x0, y: y0 - 2, width: plotW, height: plotH + 4 }))));
  const data = s("g", { "clip-path": `url(#${clipId})` });
  for (const ref of refs) {
    if (!isNumber(ref.y)) continue;
    const py = r1(yMap(ref.y));
    data.append(s("line", { x1: x0, x2: x0 + plotW, y1: py, y2: py, stroke: ref.color ?? PLOT_COLORS.ref, "stroke-width": 1, "stroke-dasharray": "4 3", opacity: 0.85 }));
  }
  for (const sr of series) {
    const n = Math.min(sr.xs.length, sr.ys.length);
    if (n === 0) continue;
    const pts = decimate(sr.xs, sr.ys, n, xMap, yMap, plotW);
    if (sr.fill && pts.length >= 2) {
      const base = r1(y0 + plotH);
      const d = `M${pts[0][0]} ${base}` + pts.map(([px, py]) => `L${px} ${py}`).join("") + `L${pts[pts.length - 1][0]} ${base}Z`;
      data.append(s("path", { d, fill: sr.color, opacity: 0.12, stroke: "none" }));
    }
    if (sr.line !== false && pts.length >= 2) {
      const d = pts.map(([px, py], i) => `${i ? "L" : "M"}${px} ${py}`).join("");
      data.append(s("path", { d, fill: "none", stroke: sr.color, "stroke-width": sr.width ?? 1.4, "stroke-linejoin": "round", "stroke-linecap": "round" }));
    }
    if (sr.dots || pts.length === 1) {
      let d = "";
      for (let i = 0; i < n; ++i) {
        if (!isNumber(sr.ys[i])) continue;
        d += `M${r1(xMap(sr.xs[i]))} ${r1(yMap(sr.ys[i]))}h0`;
      }
      data.append(s("path", { d, fill: "none", stroke: sr.color, "stroke-width": sr.dotSize ?? 3.2, "stroke-linecap": "round" }));
    }
  }
  svg.append(data);
  // Labels of the reference lines, right-aligned above them (below when there is no room
  // or another label is there).
  const placed = [];
  for (const ref of refs) {
    if (!isNumber(ref.y) || !ref.label) continue;
    const py = yMap(ref.y);
    if (py < y0 - 1 || py > y0 + plotH + 1) continue;
    const free = (ly) => placed.every((p) => Math.abs(p - ly) >= 10);
    let ly = py - 3;
    if (py - y0 <= 10 || !free(ly)) ly = py + 9;
    if (!free(ly)) continue;
    placed.push(ly);
    svg.append(s("text", { x: x0 + plotW - 2, y: r1(ly), "text-anchor": "end", class: "chart-ref-label", fill: ref.color ?? PLOT_COLORS.ref }, ref.label));
  }

  // Hover: a guide line and a dot at the nearest point of one series.
  const target = hover ? series[hover.series ?? 0] : null;
  if (target && target.xs.length) {
    const guide = s("line", { y1: y0, y2: y0 + plotH, stroke: "#5b6678", "stroke-width": 1, visibility: "hidden" });
    const dot = s("circle", { r: 3.5, fill: target.color, stroke: "#0c0f14", "stroke-width": 1.5, visibility: "hidden" });
    const overlay = s("rect", { x: x0, y: y0, width: plotW, height: plotH, fill: "transparent", class: onPick ? "chart-hit pick" : "chart-hit" });
    svg.append(guide, dot, overlay);
    const restore = readout ? readout.textContent : "";
    let last = -1;
    const at = (event) => {
      const rect = svg.getBoundingClientRect();
      if (!(rect.width > 0)) return -1;
      const vx = ((event.clientX - rect.left) * W) / rect.width;
      const xv = xlo + ((vx - x0) / plotW) * (xhi - xlo);
      return nearestIndex(target.xs, xv);
    };
    overlay.addEventListener("pointermove", (event) => {
      const i = at(event);
      if (i < 0 || i === last) return;
      last = i;
      const px = r1(xMap(target.xs[i]));
      guide.setAttribute("x1", px);
      guide.setAttribute("x2", px);
      guide.setAttribute("visibility", "visible");
      if (isNumber(target.ys[i])) {
        dot.setAttribute("cx", px);
        dot.setAttribute("cy", r1(yMap(target.ys[i])));
        dot.setAttribute("visibility", "visible");
      }
      if (readout) {
        readout.textContent = hover.text(i);
        readout.classList.add("hovering");
      }
    });
    overlay.addEventListener("pointerleave", () => {
      last = -1;
      guide.setAttribute("visibility", "hidden");
      dot.setAttribute("visibility", "hidden");
      if (readout) {
        readout.textContent = restore;
        readout.classList.remove("hovering");
      }
    });
    if (onPick) {
      overlay.addEventListener("click", (event) => {
        const i = at(event);
        if (i >= 0) onPick(i);
      });
    }
  }
  return svg;
}

// Screen points of a series; long ones keep each pixel column's first, lowest, highest and
// last point (the shape of the line stays, the path stays small).
function decimate(xs, ys, n, xMap, yMap, plotW) {
  const out = [];
  if (n <= plotW * 3) {
    for (let i = 0; i < n; ++i) {
      if (isNumber(xs[i]) && isNumber(ys[i])) out.push([r1(xMap(xs[i])), r1(yMap(ys[i]))]);
    }
    return out;
  }
  let column = null;
  let bucket = [];
  const flush = () => {
    if (!bucket.length) return;
    let lo = bucket[0];
    let hi = bucket[0];
    for (const p of bucket) {
      if (p[1] < lo[1]) lo = p;
      if (p[1] > hi[1]) hi = p;
    }
    const keep = [bucket[0], lo, hi, bucket[bucket.length - 1]].sort((a, b) => a[2] - b[2]);
    let prev = -1;
    for (const p of keep) {
      if (p[2] !== prev) out.push([p[0], p[1]]);
      prev = p[2];
    }
    bucket = [];
  };
  for (let i = 0; i < n; ++i) {
    if (!isNumber(xs[i]) || !isNumber(ys[i])) continue;
    const px = r1(xMap(xs[i]));
    const c = Math.floor(px);
    if (c !== column) {
      flush();
      column = c;
    }
    bucket.push([px, r1(yMap(ys[i])), i]);
  }
  flush();
  return out;
}

// ---- the run's data ---------------------------------------------------------------------

// tracking_latency.txt: `frame_id timestamp latency_ms on_demand` lines, `#` comments.
export function parseLatency(text) {
  const rows = [];
  for (const raw of String(text ?? "").split("\n")) {
    const line = raw.trim();
    if (!line || line.startsWith("#")) continue;
    const v = line.split(/\s+/).map(Number);
    if (v.length < 3 || !isNumber(v[0]) || !isNumber(v[2])) continue;
    rows.push({ frame: v[0], t: v[1], ms: v[2], onDemand: v[3] === 1 });
  }
  rows.sort((a, b) => a.frame - b.frame);
  return rows;
}

function quantile(sorted, q) {
  if (!sorted.length) return undefined;
  const pos = (sorted.length - 1) * q;
  const i = Math.floor(pos);
  const f = pos - i;
  return i + 1 < sorted.length ? sorted[i] * (1 - f) + sorted[i + 1] * f : sorted[i];
}

// The position error of each estimate pose of the map segment against the ground truth
// pose nearest in time (within GT_MATCH_S); both already in the map segment's frame.
export function trajectoryErrors(estimate, groundTruth, mapSegment) {
  if (!Array.isArray(estimate) || !Array.isArray(groundTruth) || !groundTruth.length) return null;
  const gt = groundTruth.filter((g) => g && isNumber(g.t) && Array.isArray(g.p)).sort((a, b) => a.t - b.t);
  if (!gt.length) return null;
  const gts = gt.map((g) => g.t);
  const rows = [];
  for (let k = 0; k < estimate.length; ++k) {
    const e = estimate[k];
    if (!e || e.segment !== mapSegment || !isNumber(e.t) || !Array.isArray(e.p)) continue;
    const j = nearestIndex(gts, e.t);
    if (j < 0 || Math.abs(gts[j] - e.t) > GT_MATCH_S) continue;
    const g = gt[j].p;
    const err = Math.hypot(e.p[0] - g[0], e.p[1] - g[1], e.p[2] - g[2]);
    if (isNumber(err)) rows.push({ k, t: e.t, err });
  }
  if (!rows.length) return null;
  rows.sort((a, b) => a.t - b.t);
  return rows;
}

// ---- the section ------------------------------------------------------------------------

function card(title, stat, ...body) {
  const readout = h("span", { class: "chart-stat" }, stat ?? "");
  const node = h("div", { class: "chart-card" },
    h("div", { class: "chart-head" }, h("span", { class: "chart-title" }, title), readout), ...body);
  return { node, readout };
}

function legend(items) {
  return h("div", { class: "chart-legend" }, items.filter(Boolean).map(([color, label, kind = "line"]) =>
    h("span", { class: `chart-key ${kind}` },
      kind === "text" ? null : h("span", { class: "chart-swatch", style: kind === "dash" ? { borderColor: color } : { background: color } }),
      label)));
}

export class PlotsPanel {
  // onPick(k): a click on the trajectory error chart at estimated pose k.
  constructor(body, { onPick } = {}) {
    this.body = body;
    this.onPick = onPick;
    this.live = false;
    this.metrics = undefined; // undefined: not loaded yet; null: not available
    this.files = undefined;
    this.filesNote = null;
    this.latency = null;
    this.latencyPending = false;
    this.trajectory = null;
    this.trajectoryTimer = 0;
    this.trajectoryLast = 0;
    this.pendingTrajectory = null;
    this.mapSegment = 0;
    this.liveStats = [];
    this.liveTimer = 0;
    this.liveLast = 0;
    this.slots = {
      live: h("div", { class: "chart-slot", "data-chart": "live" }),
      quality: h("div", { class: "chart-slot", "data-chart": "quality" }),
      error: h("div", { class: "chart-slot", "data-chart": "trajectory-error" }),
      latency: h("div", { class: "chart-slot", "data-chart": "latency" }),
      report: h("div", { class: "chart-slot", "data-chart": "report" }),
      renders: h("div", { class: "chart-slot", "data-chart": "renders" }),
    };
    this.note = h("div", { class: "muted small plots-note" }, "loading…");
    body.replaceChildren(...Object.values(this.slots), this.note);
  }

  setLive(live) {
    this.live = live;
  }

  setMetrics(m) {
    this.metrics = m && typeof m === "object" ? m : null;
    this.drawQuality();
    this.drawLatency();
    this.drawRenders();
    this.drawError();
    this.updateNote();
  }

  // The map frame's scale to metres: the evaluation's Sim(3) scale of the map's segment
  // (metrics.json ate_segments); the map of a monocular run has none of its own.
  metricScale() {
    const segments = this.metrics?.ate_segments;
    if (!Array.isArray(segments)) return null;
    const seg = segments.find((s) => s && s.segment === this.mapSegment) ?? (segments.length === 1 ? segments[0] : null);
    return seg && isNumber(seg.scale) && seg.scale > 0 ? seg.scale : null;
  }

  // `files` null: the list is not available (`note` says why).
  setFiles(files, note) {
    this.files = Array.isArray(files) ? files : null;
    this.filesNote = note ?? null;
    this.drawReport();
    this.drawRenders();
    this.updateNote();
  }

  // Whether the page should fetch tracking_latency.txt (it is in the run folder, and the
  // run has ended: a live run's folder may still hold an earlier run's file).
  wantsLatency() {
    return !this.live && Array.isArray(this.files) && this.files.includes("tracking_latency.txt");
  }

  setLatencyPending(pending) {
    this.latencyPending = pending;
    this.updateNote();
  }

  setLatencyText(text) {
    this.latencyPending = false;
    const rows = parseLatency(text);
    this.latency = rows.length ? rows : null;
    this.drawLatency();
    this.updateNote();
  }

  // Called on every trajectory change; a live run's chart follows at most every 1.5 s.
  setTrajectory(estimate, groundTruth, mapSegment) {
    if (!groundTruth?.length && !this.trajectory) return;
    this.pendingTrajectory = { estimate, groundTruth, mapSegment };
    if (this.trajectoryTimer) return;
    const wait = this.live ? LIVE_TRAJECTORY_INTERVAL_MS - (performance.now() - this.trajectoryLast) : 0;
    if (wait <= 0) {
      this.computeTrajectory();
    } else {
      this.trajectoryTimer = setTimeout(() => {
        this.trajectoryTimer = 0;
        this.computeTrajectory();
      }, wait);
    }
  }

  computeTrajectory() {
    const p = this.pendingTrajectory;
    this.pendingTrajectory = null;
    if (!p) return;
    this.trajectoryLast = performance.now();
    this.mapSegment = p.mapSegment;
    this.trajectory = trajectoryErrors(p.estimate, p.groundTruth, p.mapSegment);
    this.drawError();
    this.updateNote();
  }

  // Live: a stats event (about twice a second); the chart follows at most every 2 s.
  addStats(stats) {
    if (!this.live || !stats || !isNumber(stats.frames)) return;
    const samples = this.liveStats;
    const last = samples[samples.length - 1];
    if (last && stats.frames < last.frames) samples.length = 0; // the run restarted
    else if (last && stats.frames === last.frames && !stats.done) return;
    samples.push({ frames: stats.frames, fps: stats.fps, gaussians: stats.gaussians, ips: stats.iterations_per_s });
    if (samples.length > LIVE_STATS_SAMPLES) this.liveStats = samples.filter((_, i) => i % 2 === 0 || i === samples.length - 1);
    if (this.liveTimer) return;
    const wait = LIVE_STATS_INTERVAL_MS - (performance.now() - this.liveLast);
    const draw = () => {
      this.liveTimer = 0;
      this.liveLast = performance.now();
      this.drawLive();
      this.updateNote();
    };
    if (wait <= 0 || stats.done) draw();
    else this.liveTimer = setTimeout(draw, wait);
  }

  // ---- charts ----------------------------------------------------------------------

  drawLive() {
    const slot = this.slots.live;
    slot.replaceChildren();
    const samples = this.liveStats;
    if (samples.length < 2) return;
    const xs = samples.map((r) => r.frames);
    const fps = samples.map((r) => (isNumber(r.fps) ? r.fps : NaN));
    const gaussians = samples.map((r) => (isNumber(r.gaussians) ? r.gaussians / 1000 : NaN));
    const ips = samples.map((r) => (isNumber(r.ips) ? r.ips : NaN));
    const now = samples[samples.length - 1];
    const c = card("Live throughput", `${fmtNum(now.fps, 1)} fps · ${fmtInt(now.gaussians)} Gaussians`);
    const x = { label: "frames read", integer: true };
    const text = (i) => `frame ${fmtInt(xs[i])} · ${fmtNum(fps[i], 1)} fps · ${fmtNum(ips[i], 1)} it/s`;
    const textG = (i) => `frame ${fmtInt(xs[i])} · ${fmtInt(samples[i].gaussians)} Gaussians`;
    c.node.append(
      h("div", { class: "chart-sub" }, "tracking fps and mapping iterations/s"),
      lineChart({
        height: 110, x, y: { zero: true },
        series: [{ xs, ys: fps, color: PLOT_COLORS.psnr }, { xs, ys: ips, color: PLOT_COLORS.ssim }],
        hover: { series: 0, text }, readout: c.readout,
      }),
      h("div", { class: "chart-sub" }, "Gaussians (thousands)"),
      lineChart({
        height: 96, x, y: { zero: true },
        series: [{ xs, ys: gaussians, color: PLOT_COLORS.error, fill: true }],
        hover: { series: 0, text: textG }, readout: c.readout,
      }),
      legend([[PLOT_COLORS.psnr, "tracking fps"], [PLOT_COLORS.ssim, "iterations/s"], [PLOT_COLORS.error, "Gaussians"]]));
    slot.append(c.node);
  }

  drawQuality() {
    const slot = this.slots.quality;
    slot.replaceChildren();
    const re = this.metrics?.render_eval;
    const perFrame = Array.isArray(re?.per_frame) ? re.per_frame.filter((r) => r && isNumber(r.frame)) : [];
    if (!perFrame.length) return;
    const rows = [...perFrame].sort((a, b) => a.frame - b.frame);
    const xs = rows.map((r) => r.frame);
    const psnr = rows.map((r) => (isNumber(r.psnr_db) ? r.psnr_db : NaN));
    const ssim = rows.map((r) => (isNumber(r.ssim) ? r.ssim : NaN));
    const meanPsnr = isNumber(re.psnr_db) ? re.psnr_db : undefined;
    const meanSsim = isNumber(re.ssim) ? re.ssim : undefined;
    const every = isNumber(re.every) ? ` · every ${re.every}th frame` : "";
    const stat = `${plural(rows.length, "frame")}${every}`;
    const c = card("Map quality", stat);
    const text = (i) => `frame ${xs[i]} · ${fmtNum(psnr[i], 2)} dB · SSIM ${fmtNum(ssim[i], 4)}`;
    const x = { label: "frame", integer: true };
    const charts = [];
    if (psnr.some(isNumber)) {
      charts.push(h("div", { class: "chart-sub" }, "PSNR (dB)"), lineChart({
        height: 118, x, y: {},
        series: [{ xs, ys: psnr, color: PLOT_COLORS.psnr, dots: rows.length <= 120, dotSize: 3 }],
        refs: [{ y: meanPsnr, label: isNumber(meanPsnr) ? `mean ${fmtNum(meanPsnr, 2)}` : "", color: PLOT_COLORS.ref }],
        hover: { series: 0, text }, readout: c.readout,
      }));
    }
    if (ssim.some(isNumber)) {
      charts.push(h("div", { class: "chart-sub" }, "SSIM"), lineChart({
        height: 104, x, y: {},
        series: [{ xs, ys: ssim, color: PLOT_COLORS.ssim, dots: rows.length <= 120, dotSize: 3 }],
        refs: [{ y: meanSsim, label: isNumber(meanSsim) ? `mean ${fmtNum(meanSsim, 4)}` : "", color: PLOT_COLORS.ref }],
        hover: { series: 0, text }, readout: c.readout,
      }));
    }
    if (!charts.length) return;
    c.node.append(...charts, legend([
      psnr.some(isNumber) ? [PLOT_COLORS.psnr, "PSNR"] : null, ssim.some(isNumber) ? [PLOT_COLORS.ssim, "SSIM"] : null,
      isNumber(meanPsnr) || isNumber(meanSsim) ? [PLOT_COLORS.ref, "mean over the evaluated frames", "dash"] : null,
    ]));
    slot.append(c.node);
  }

  drawLatency() {
    const slot = this.slots.latency;
    slot.replaceChildren();
    const rows = this.latency;
    if (!rows?.length) return;
    const xs = rows.map((r) => r.frame);
    const ys = rows.map((r) => r.ms);
    const sorted = ys.filter(isNumber).sort((a, b) => a - b);
    const lm = this.metrics?.tracking_latency_ms;
    const p50 = isNumber(lm?.p50) ? lm.p50 : quantile(sorted, 0.5);
    const p95 = isNumber(lm?.p95) ? lm.p95 : quantile(sorted, 0.95);
    const max = sorted[sorted.length - 1];
    const onDemand = rows.filter((r) => r.onDemand);
    // A long tail (the on-demand frames, stalls) would flatten the rest: log scale then.
    const log = sorted[0] > 0 && isNumber(p50) && p50 > 0 && max > 8 * p50;
    const stat = `p50 ${fmtNum(p50, 1)} · p95 ${fmtNum(p95, 1)} ms`;
    const c = card("Tracking latency", stat);
    c.node.append(h("div", { class: "chart-sub" }, `latency per frame (ms${log ? ", log scale" : ""})`), lineChart({
      height: 140, x: { label: "frame id", integer: true }, y: { log, zero: !log },
      series: [
        { xs, ys, color: PLOT_COLORS.latency, width: 1.1 },
        { xs: onDemand.map((r) => r.frame), ys: onDemand.map((r) => r.ms), color: PLOT_COLORS.onDemand, line: false, dots: true, dotSize: 3 },
      ],
      refs: [
        { y: p50, label: `p50 ${fmtNum(p50, 1)}`, color: PLOT_COLORS.ref },
        { y: p95, label: `p95 ${fmtNum(p95, 1)}`, color: PLOT_COLORS.ref2 },
      ],
      hover: {
        series: 0,
        text: (i) => `frame ${xs[i]} · ${fmtNum(ys[i], 2)} ms${rows[i].onDemand ? " · on demand" : ""}`,
      },
      readout: c.readout,
    }), legend([
      [PLOT_COLORS.latency, plural(rows.length, "frame")],
      onDemand.length ? [PLOT_COLORS.onDemand, `on demand (${fmtInt(onDemand.length)})`, "dot"] : null,
      [PLOT_COLORS.ref, "p50", "dash"], [PLOT_COLORS.ref2, "p95", "dash"],
      isNumber(max) ? [null, `max ${fmtNum(max, 1)} ms`, "text"] : null,
    ]));
    slot.append(c.node);
  }

  drawError() {
    const slot = this.slots.error;
    slot.replaceChildren();
    const rows = this.trajectory;
    if (!rows?.length) return;
    const t0 = rows[0].t;
    // In metres when metrics.json gives the map's scale, else in the map's own units.
    const scale = this.metricScale();
    const errs = rows.map((r) => r.err * (scale ?? 1));
    let max = 0;
    let sq = 0;
    for (const e of errs) {
      max = Math.max(max, e);
      sq += e * e;
    }
    const rmse = Math.sqrt(sq / errs.length);
    const mm = scale !== null && max < 0.1;
    const unit = scale === null ? "map units" : mm ? "mm" : "m";
    const f = mm ? 1000 : 1;
    const xs = rows.map((r) => r.t - t0);
    const ys = errs.map((e) => e * f);
    const fmtE = (v) => (mm ? fmtNum(v * 1000, v * 1000 < 10 ? 2 : 1) : fmtSig(v, 3));
    const u = scale === null ? "" : ` ${unit}`;
    const c = card("Trajectory error", `RMSE ${fmtE(rmse)}${u} · max ${fmtE(max)}${u}`);
    const sub = scale === null
      ? "|estimate − ground truth| in the map's units (no metric scale known)"
      : `|estimate − ground truth| (${unit}), Sim(3)-aligned, scale ${fmtSig(scale, 4)}`;
    c.node.append(h("div", { class: "chart-sub" }, sub), lineChart({
      height: 130, x: { label: "time (s)" }, y: { zero: true },
      series: [{ xs, ys, color: PLOT_COLORS.error, fill: true, width: 1.4 }],
      refs: [{ y: rmse * f, label: `RMSE ${fmtE(rmse)}`, color: PLOT_COLORS.ref }],
      hover: {
        series: 0,
        text: (i) => `pose ${rows[i].k} · ${fmtNum(xs[i], 2)} s · ${fmtE(errs[i])}${u}`,
      },
      readout: c.readout,
      onPick: this.onPick ? (i) => this.onPick(rows[i].k) : undefined,
    }), legend([
      [PLOT_COLORS.error, `${plural(rows.length, "pose")} of the map's segment`],
      [PLOT_COLORS.ref, "RMSE", "dash"],
      this.onPick ? [null, "click: inspect the pose", "text"] : null,
    ]));
    slot.append(c.node);
  }

  drawReport() {
    const slot = this.slots.report;
    slot.replaceChildren();
    const plots = (this.files ?? []).filter((f) => /^report\/[^/]+\.png$/i.test(f));
    if (!plots.length) return;
    slot.append(h("div", { class: "plots-group" }, "Report (mgso eval report)"),
      h("div", { class: "plots" }, plots.map((f) =>
        h("a", { href: runUrl(f), target: "_blank", rel: "noopener", class: "plot", title: f },
          h("img", { src: runUrl(f), alt: f, loading: "lazy" }),
          h("span", {}, f.slice("report/".length))))));
  }

  drawRenders() {
    const slot = this.slots.renders;
    slot.replaceChildren();
    if (this.live) return; // a live run's folder may hold an earlier run's renders
    const renders = (this.files ?? []).filter((f) => /^renders\/[^/]+\.png$/i.test(f));
    if (!renders.length) return;
    const psnrOf = new Map();
    for (const r of this.metrics?.render_eval?.per_frame ?? []) {
      if (r && isNumber(r.frame) && isNumber(r.psnr_db)) psnrOf.set(r.frame, r.psnr_db);
    }
    slot.append(h("div", { class: "plots-group" }, "Renders: input | render | error"),
      h("div", { class: "strips" }, renders.map((f) => {
        const name = f.slice("renders/".length);
        const m = /(\d+)\.png$/i.exec(name);
        const frame = m ? Number(m[1]) : null;
        const psnr = frame !== null ? psnrOf.get(frame) : undefined;
        const caption = frame !== null ? `frame ${frame}${isNumber(psnr) ? ` · ${fmtNum(psnr, 2)} dB` : ""}` : name;
        return h("a", { href: runUrl(f), target: "_blank", rel: "noopener", class: "strip", title: f },
          h("img", { src: runUrl(f), alt: f, loading: "lazy", decoding: "async" }),
          h("span", {}, caption));
      })));
  }

  updateNote() {
    const drawn = Object.values(this.slots).some((slot) => slot.childElementCount > 0);
    const waiting = this.files === undefined || this.metrics === undefined || this.latencyPending;
    let text = "";
    if (this.live) {
      text = "latency and map quality plots come with the finished run (mgso view RUN_DIR)";
      if (!drawn) text = `no data yet; ${text}`;
    } else if (!drawn) {
      if (waiting) text = "loading…";
      else if (this.files === null && this.filesNote) text = this.filesNote;
      else text = "no plot data in this run (no render evaluation, latency log, ground truth or report)";
    }
    this.note.textContent = text;
    this.note.hidden = !text;
  }
}
