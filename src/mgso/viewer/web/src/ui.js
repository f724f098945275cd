// The page around the 3D view: header, side panel sections, overlays.
import { COLORS, SOURCE_COLORS } from "./scene.js";
import { fmtInt, fmtLength, fmtNum, fmtSeconds, fmtSig, h, isNumber, runUrl } from "./format.js";
import { PlotsPanel } from "./plots.js";

const hex = (c) => `#${c.toString(16).padStart(6, "0")}`;
const $ = (id) => document.getElementById(id);

function section(id, title, { open = true, extra } = {}) {
  const body = h("div", { class: "section-body" });
  const titleNode = h("span", { class: "section-title" }, title);
  const node = h("details", { class: "section", id, open }, h("summary", {}, titleNode, extra ?? null), body);
  return { node, body, title: titleNode };
}

const CONNECTION = {
  connecting: ["connecting", "pending"],
  live: ["live", "ok"],
  connected: ["connected", "ok"],
  finished: ["run finished", "done"],
  disconnected: ["disconnected", "bad"],
  error: ["error", "bad"],
};

export class Ui {
  constructor(handlers) {
    this.handlers = handlers;
    this.panel = $("panel");
    this.sections = {};
    this.build();
  }

  build() {
    const add = (key, title, options) => {
      const s = section(`section-${key}`, title, options);
      this.sections[key] = s;
      this.panel.append(s.node);
      return s.body;
    };

    // Live stats.
    const stats = add("stats", "Run");
    this.statsTitle = this.sections.stats.title;
    const tiles = [
      ["frames", "Frames"], ["tracked", "Tracked"], ["dropped", "Dropped"], ["fps", "FPS"],
      ["keyframes", "Keyframes"], ["gaussians", "Gaussians"], ["iterations_per_s", "Iter/s"],
      ["shed_level", "Shedding"],
    ];
    this.statTiles = {};
    stats.append(h("div", { class: "tiles" }, tiles.map(([key, label]) => {
      const value = h("div", { class: "tile-value" }, "–");
      this.statTiles[key] = value;
      return h("div", { class: "tile", "data-key": key }, value, h("div", { class: "tile-label" }, label));
    })));
    this.statsFoot = h("div", { class: "muted small" }, "waiting for stats…");
    stats.append(this.statsFoot);

    // Live frames (live mode only).
    const live = add("live", "Live frame");
    this.liveFrame = this.figure("input frame", "live-frame");
    this.liveRender = this.figure("map at its pose", "live-render");
    this.liveCaption = h("div", { class: "muted small" }, "no frame yet");
    live.append(h("div", { class: "pair two" }, this.liveFrame.node, this.liveRender.node), this.liveCaption);
    this.sections.live.node.hidden = true;

    // Layers.
    const layers = add("layers", "Layers");
    this.layerInputs = {};
    const layerRow = (key, label, swatch, note) => {
      const input = h("input", { type: "checkbox", checked: true, onchange: (e) => this.handlers.onLayer(key, e.target.checked) });
      this.layerInputs[key] = input;
      const row = h("label", { class: "layer", "data-layer": key }, input,
        h("span", { class: "swatch", style: { background: swatch } }),
        h("span", { class: "layer-name" }, label),
        h("span", { class: "layer-note muted" }, note ?? ""));
      return row;
    };
    this.layerRows = {
      map: layerRow("map", "3DGS map", "linear-gradient(135deg,#c9a27a,#6c8aa8)"),
      points: layerRow("points", "MGSO points", "conic-gradient(#ffc145 0 25%,#4ea8ff 0 50%,#59e08c 0 75%,#b08cff 0)"),
      trajectory: layerRow("trajectory", "Estimated trajectory", hex(COLORS.estimate)),
      groundTruth: layerRow("groundTruth", "Ground truth", hex(COLORS.groundTruth)),
      keyframes: layerRow("keyframes", "Keyframes", hex(COLORS.keyframe)),
      cameras: layerRow("cameras", "Selected / latest camera", `linear-gradient(90deg,${hex(COLORS.selected)} 50%,${hex(COLORS.latest)} 50%)`),
      axes: layerRow("axes", "World axes", "linear-gradient(90deg,#f33 33%,#3f3 33% 66%,#36f 66%)"),
    };
    this.layerInputs.axes.checked = false;
    const colorMode = h("div", { class: "segmented", id: "point-color-mode" },
      ["source", "rgb"].map((mode) => h("button", {
        type: "button", "data-mode": mode, class: mode === "source" ? "on" : "",
        onclick: () => {
          for (const b of colorMode.children) b.classList.toggle("on", b.dataset.mode === mode);
          this.handlers.onPointColor(mode);
          this.updateLegend();
        },
      }, mode === "source" ? "by source" : "RGB")));
    this.pointColorMode = () => colorMode.querySelector(".on")?.dataset.mode ?? "source";
    const size = h("input", { type: "range", min: 1, max: 6, step: 0.5, value: 1, oninput: (e) => this.handlers.onPointSize(Number(e.target.value)) });
    layers.append(...Object.values(this.layerRows),
      h("div", { class: "row", id: "point-options" }, h("span", { class: "muted" }, "points"), colorMode,
        h("span", { class: "muted" }, "size"), size));

    // Metrics.
    this.metricsBody = add("metrics", "Metrics");
    this.metricsBody.append(h("div", { class: "muted small" }, "loading…"));

    // Frame inspector.
    const inspector = add("inspector", "Frame inspector");
    this.slider = h("input", { type: "range", min: 0, max: 0, step: 1, value: 0, id: "pose-slider", disabled: true });
    this.slider.addEventListener("input", () => this.handlers.onPose(Number(this.slider.value), false));
    this.slider.addEventListener("change", () => this.handlers.onPose(Number(this.slider.value), true));
    this.poseLabel = h("div", { class: "pose-label" }, "no poses yet");
    const step = (d) => () => {
      const k = Math.min(Number(this.slider.max), Math.max(0, Number(this.slider.value) + d));
      this.slider.value = k;
      this.handlers.onPose(k, true);
    };
    this.viewButton = h("button", { type: "button", class: "primary", onclick: () => this.handlers.onViewFromPose(Number(this.slider.value)) }, "View from this pose");
    this.exactButton = h("button", { type: "button", title: "the canvas at the camera's size and exact projection, only the map: compare with the render", onclick: () => this.handlers.onExactView(Number(this.slider.value)) }, "Camera view");
    this.inputFigure = this.figure("input", "inspector-input");
    this.renderFigure = this.figure("render (MGSO rasterizer)", "inspector-render");
    inspector.append(
      h("div", { class: "row" }, h("button", { type: "button", class: "icon", onclick: step(-1), title: "previous pose" }, "◀"),
        this.slider, h("button", { type: "button", class: "icon", onclick: step(1), title: "next pose" }, "▶")),
      this.poseLabel,
      h("div", { class: "row buttons" }, this.viewButton, this.exactButton),
      h("div", { class: "pair" }, this.inputFigure.node, this.renderFigure.node));

    // Plots and files.
    this.plotsBody = add("plots", "Plots");
    this.plots = new PlotsPanel(this.plotsBody, { onPick: (k) => this.handlers.onPose(k, true) });
    this.filesBody = add("files", "Files", { open: false });
    this.filesBody.append(h("div", { class: "muted small" }, "loading…"));

    // Overlays on the view.
    $("btn-home").addEventListener("click", () => this.handlers.onHome());
    $("btn-shot").addEventListener("click", () => this.handlers.onScreenshot());
    $("btn-exit-pose").addEventListener("click", () => this.handlers.onExitPose());
    this.updateLegend();
  }

  figure(caption, id) {
    const img = h("img", { alt: caption, id, decoding: "async" });
    const empty = h("div", { class: "figure-empty muted" }, "–");
    const node = h("figure", { class: "figure empty" }, h("div", { class: "figure-frame" }, img, empty), h("figcaption", {}, caption));
    let wanted = null;
    let current = img;
    // Shows `url` once it has loaded (so the old image stays until then); resolves to
    // whether it loaded. Without a url, shows `emptyText`.
    const set = (url, emptyText = "–") => {
      wanted = url;
      if (!url) {
        node.classList.add("empty");
        current.removeAttribute("src");
        empty.textContent = emptyText;
        return Promise.resolve(false);
      }
      return new Promise((resolve) => {
        const next = new Image();
        next.alt = caption;
        next.onload = () => {
          if (wanted === url) {
            // The loaded element itself replaces the shown one: no second request.
            next.id = id;
            current.replaceWith(next);
            current = next;
            node.classList.remove("empty");
          }
          resolve(true);
        };
        next.onerror = () => {
          if (wanted === url) {
            node.classList.add("empty");
            current.removeAttribute("src");
            empty.textContent = "not available";
          }
          resolve(false);
        };
        next.src = url;
      });
    };
    return { node, set, image: () => current };
  }

  // ---- header ------------------------------------------------------------------------

  setInfo(info) {
    const title = info.title || "MGSO run";
    $("run-title").textContent = title;
    document.title = `${title} · MGSO viewer`;
    const badge = $("mode-badge");
    const live = info.mode === "live";
    badge.textContent = live ? "live" : "finished run";
    badge.className = `badge ${live ? "badge-live" : "badge-run"}`;
    this.statsTitle.textContent = live ? "Live" : "Run";
    this.sections.live.node.hidden = !live;
    this.plots.setLive(live);
    const cam = info.camera;
    $("camera-info").textContent = cam ? `${cam.width}×${cam.height} · f ${fmtSig(cam.fx, 4)}` : "";
    this.layerRows.points.hidden = !info.has_points;
    $("point-options").hidden = !info.has_points;
    this.layerRows.groundTruth.hidden = !info.has_ground_truth;
    this.layerRows.map.hidden = !info.has_map && !live;
    this.exactButton.disabled = !cam;
    this.updateLegend();
  }

  // Points arrived (a live run has none at first).
  showPointsLayer() {
    this.layerRows.points.hidden = false;
    $("point-options").hidden = false;
    this.updateLegend();
  }

  setConnection(state, detail) {
    const [text, kind] = CONNECTION[state] ?? [state, "pending"];
    const node = $("connection");
    node.className = `connection ${kind}`;
    node.dataset.state = state;
    $("connection-text").textContent = detail ? `${text}: ${detail}` : text;
  }

  setLoading(text) {
    const node = $("loading");
    node.hidden = !text;
    if (text) $("loading-text").textContent = text;
  }

  showError(text) {
    const node = $("error-banner");
    node.hidden = false;
    node.textContent = text;
  }

  // ---- stats -------------------------------------------------------------------------

  setStats(s) {
    const set = (key, text, cls) => {
      const tile = this.statTiles[key];
      tile.textContent = text;
      tile.parentElement.className = `tile${cls ? ` ${cls}` : ""}`;
    };
    set("frames", fmtInt(s.frames));
    set("tracked", fmtInt(s.tracked));
    set("dropped", fmtInt(s.dropped), s.dropped > 0 ? "warn" : "");
    set("fps", fmtNum(s.fps, 1));
    set("keyframes", fmtInt(s.keyframes));
    set("gaussians", fmtInt(s.gaussians));
    set("iterations_per_s", fmtNum(s.iterations_per_s, 1));
    set("shed_level", isNumber(s.shed_level) ? String(s.shed_level) : "–",
      s.shed_level >= 2 ? "bad" : s.shed_level >= 1 ? "warn" : "good");
    const parts = [];
    if (isNumber(s.iterations)) parts.push(`${fmtInt(s.iterations)} iterations`);
    if (isNumber(s.poses)) parts.push(`${fmtInt(s.poses)} poses`);
    if (isNumber(s.map_version)) parts.push(`map v${s.map_version}`);
    if (s.done) parts.push("done");
    this.statsFoot.textContent = parts.join(" · ");
    this.plots.addStats(s);
  }

  // Resolves when both have loaded (or failed).
  setLiveImages(frameUrl, renderUrl, caption) {
    this.liveCaption.textContent = caption;
    return Promise.all([
      frameUrl ? this.liveFrame.set(frameUrl) : null,
      renderUrl ? this.liveRender.set(renderUrl) : null,
    ]);
  }

  // ---- metrics -----------------------------------------------------------------------

  setMetrics(m) {
    this.plots.setMetrics(m);
    const body = this.metricsBody;
    body.replaceChildren();
    if (!m || Object.keys(m).length === 0) {
      body.append(h("div", { class: "muted small" }, "no metrics yet (written when the run ends)"));
      return;
    }
    const get = (path) => path.split(".").reduce((o, k) => (o == null ? undefined : o[k]), m);
    const lpips = get("lpips") ?? get("render_eval.lpips");
    const highlights = [
      ["ATE", get("ate_percent_of_path"), (v) => `${fmtSig(v, 3)} %`, "of the path"],
      ["ATE RMSE", get("ate_rmse_m"), fmtLength, get("ate_alignment") ? `${get("ate_alignment")} aligned` : ""],
      ["PSNR", get("psnr_db"), (v) => `${fmtNum(v, 2)} dB`, "at estimated poses"],
      ["SSIM", get("ssim"), (v) => fmtNum(v, 4), isNumber(lpips) ? `LPIPS ${fmtNum(lpips, 3)}` : ""],
    ].filter(([, v]) => isNumber(v));
    if (highlights.length) {
      body.append(h("div", { class: "highlights" }, highlights.map(([label, v, f, note]) =>
        h("div", { class: "highlight", "data-metric": label }, h("div", { class: "hl-label" }, label),
          h("div", { class: "hl-value" }, f(v)), h("div", { class: "hl-note muted" }, note)))));
    }
    const latency = get("tracking_latency_ms");
    const rows = [
      ["Map", [
        ["Gaussians", fmtInt(get("num_gaussians"))],
        ["Map size", isNumber(get("map_mb")) ? `${fmtNum(get("map_mb"), 2)} MB` : undefined],
        ["MGSO points", fmtInt(get("points"))],
        ["Mapping iterations", fmtInt(get("mapping_iterations"))],
        ["Iterations/s", fmtNum(get("mapping_iterations_per_s"), 1)],
        ["Final iterations", fmtInt(get("final_iterations"))],
      ]],
      ["Tracking", [
        ["Frames", fmtInt(get("frames"))],
        ["Tracked", fmtInt(get("tracked_frames"))],
        ["Dropped", fmtInt(get("dropped_frames"))],
        ["Lost", fmtInt(get("lost"))],
        ["Keyframes", fmtInt(get("keyframes"))],
        ["Segments", fmtInt(get("segments"))],
        ["Tracking", isNumber(get("tracking_fps")) ? `${fmtNum(get("tracking_fps"), 1)} fps` : undefined],
        ["Latency p50 / p95", latency && isNumber(latency.p50) ? `${fmtNum(latency.p50, 1)} / ${fmtNum(latency.p95, 1)} ms` : undefined],
        ["Path length", isNumber(get("path_length_m")) ? fmtLength(get("path_length_m")) : undefined],
        ["Max shedding level", fmtInt(get("load_shedding.max_level"))],
      ]],
      ["System", [
        ["Wall time", isNumber(get("wall_s")) ? fmtSeconds(get("wall_s")) : undefined],
        ["Peak memory", isNumber(get("peak_rss_mb")) ? `${fmtInt(get("peak_rss_mb"))} MB` : undefined],
        ["Real time", typeof get("realtime") === "boolean" ? (get("realtime") ? "yes" : "no") : undefined],
        ["Dataset", typeof get("dataset") === "string" ? get("dataset") : undefined],
      ]],
    ];
    for (const [group, entries] of rows) {
      const present = entries.filter(([, v]) => v !== undefined && v !== "–");
      if (!present.length) continue;
      body.append(h("div", { class: "kv-group" }, group),
        h("dl", { class: "kv" }, present.flatMap(([k, v]) => [h("dt", {}, k), h("dd", { title: v }, v)])));
    }
    body.append(h("details", { class: "raw" }, h("summary", {}, "all metrics (metrics.json)"),
      h("pre", {}, JSON.stringify(m, null, 2))));
  }

  // ---- inspector ---------------------------------------------------------------------

  setPoseCount(n) {
    const wasAtEnd = Number(this.slider.value) >= Number(this.slider.max);
    this.slider.max = Math.max(0, n - 1);
    this.slider.disabled = n === 0;
    this.viewButton.disabled = n === 0;
    return wasAtEnd;
  }

  setPose(k, entry, info, { images }) {
    this.slider.value = k;
    const parts = [`pose ${k} of ${Number(this.slider.max) + 1}`];
    if (entry) {
      parts.push(`t ${fmtSig(entry.t, 6)} s`);
      parts.push(`segment ${entry.segment}${entry.segment !== info.map_segment ? " (not the map's)" : ""}`);
    }
    this.poseLabel.textContent = parts.join(" · ");
    if (!images) return;
    if (info.has_input_frames) this.inputFigure.set(`/api/frames/${k}/input.jpg`);
    else this.inputFigure.set(null, "no input frames (dataset not readable)");
    if (entry && entry.segment === info.map_segment && info.has_map !== false) {
      this.renderFigure.set(`/api/frames/${k}/render.jpg`);
    } else {
      this.renderFigure.set(null, "not in the map's segment");
    }
  }

  // ---- plots and files ---------------------------------------------------------------

  setFiles(files) {
    this.plots.setFiles(files);
    this.filesBody.replaceChildren(h("ul", { class: "files" }, files.map((f) =>
      h("li", {}, h("a", { href: runUrl(f), target: "_blank", rel: "noopener" }, f)))));
    this.sections.files.title.textContent = `Files (${files.length})`;
  }

  noFiles(text) {
    this.plots.setFiles(null, text);
    this.filesBody.replaceChildren(h("div", { class: "muted small" }, text));
  }

  // ---- legend ------------------------------------------------------------------------

  setLayerNote(key, text) {
    const note = this.layerRows[key]?.querySelector(".layer-note");
    if (note) note.textContent = text;
  }

  setPointCounts(counts) {
    this.pointCounts = counts;
    this.updateLegend();
  }

  updateLegend() {
    const legend = $("legend");
    legend.replaceChildren();
    const item = (color, label, cls = "") => h("div", { class: `legend-item ${cls}` }, h("span", { class: "legend-swatch", style: { background: color } }), label);
    const lines = [
      !this.layerRows.trajectory.hidden && this.layerInputs.trajectory.checked ? item(hex(COLORS.estimate), "estimate", "line") : null,
      !this.layerRows.groundTruth.hidden && this.layerInputs.groundTruth.checked ? item(hex(COLORS.groundTruth), "ground truth", "line") : null,
      this.layerInputs.keyframes.checked ? item(hex(COLORS.keyframe), "keyframes", "line") : null,
    ];
    legend.append(...lines.filter(Boolean));
    const pointsShown = !this.layerRows.points.hidden && this.layerInputs.points.checked;
    if (pointsShown && this.pointColorMode() === "source") {
      legend.append(h("div", { class: "legend-sep" }));
      SOURCE_COLORS.forEach((s, i) => {
        const n = this.pointCounts?.[i];
        legend.append(item(hex(s.color), `${s.name}${isNumber(n) ? ` · ${fmtInt(n)}` : ""}`));
      });
    }
    legend.hidden = legend.childElementCount === 0;
  }
}
