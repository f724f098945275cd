// MGSO viewer: a finished run (`mgso view RUN_DIR`) or a live one (`mgso run ... --view`),
// through the HTTP API of docs/viewer_api.md only. Live and finished runs share one code
// path: the map arrives as /api/map deltas, the trajectory as /api/trajectory?since=.
import { getBinary, getJSON, getText, HttpError, parseMapDelta, parsePoints } from "./api.js";
import { Viewer3D } from "./scene.js";
import { Ui } from "./ui.js";
import { fmtInt } from "./format.js";

const fmtCount = (n) => (n >= 1e6 ? `${(n / 1e6).toFixed(2)}M` : n >= 1e4 ? `${Math.round(n / 1e3)}k` : fmtInt(n));

const LIVE_IMAGE_INTERVAL_MS = 500; // live frame and render at most ~2 Hz
const POINTS_INTERVAL_MS = 5000; // live: MGSO points refreshed at most every 5 s
const REFIT_INTERVAL_MS = 2000; // live: the view follows the growing run until touched

const state = {
  info: null,
  camera: null,
  estimate: [],
  keyframes: [],
  groundTruth: [],
  mapSegment: 0,
  stats: null,
  live: false,
  loaded: false, // the first trajectory and map are in
  stopped: false, // done or disconnected: no further requests
  mapBusy: false,
  trajectoryBusy: false,
  selected: 0,
  followLatest: true,
  userMoved: false,
  lastFit: 0,
  live_image: { busy: false, last: 0, frameId: null },
  points: { busy: false, last: 0, keyframes: -1 },
};

const hooks = {
  ready: false,
  gaussianCount: () => viewer.map.count,
  trajectory: () => state.estimate.map((e) => [e.p[0], e.p[1], e.p[2]]),
  stats: () => state.stats,
  // The canvas at exactly the camera's size showing the map from estimated pose k with
  // the camera's exact projection; {turnDegrees} turns it about its vertical axis.
  async setView(k, options = {}) {
    const entry = state.estimate[k];
    if (!entry) throw new Error(`setView: no estimated pose ${k} (have ${state.estimate.length})`);
    if (!state.camera) throw new Error("setView: the run has no camera");
    await viewer.setView(state.camera, entry, options ?? {});
  },
  resetView: () => viewer.goHome(),
};
window.mgsoViewer = hooks;

const viewer = new Viewer3D(document.getElementById("view-host"));
if (viewer.softwareGl) {
  document.getElementById("hint").textContent += " · software WebGL: half resolution";
}
viewer.controls.addEventListener("start", () => {
  state.userMoved = true;
});

const ui = new Ui({
  onLayer: (name, on) => {
    viewer.setLayer(name, on);
    ui.updateLegend();
  },
  onPointColor: (mode) => viewer.setPointColorMode(mode),
  onPointSize: (size) => viewer.setPointSize(size),
  onPose: (k, final) => selectPose(k, { images: final, user: true }),
  onViewFromPose: (k) => {
    const entry = state.estimate[k];
    if (!entry) return;
    state.userMoved = true;
    viewer.lookFromPose(state.camera, entry);
  },
  onExactView: async (k) => {
    if (!state.estimate[k] || !state.camera) return;
    state.userMoved = true;
    document.getElementById("pose-banner-text").textContent = `camera view of pose ${k}: only the map, exact projection`;
    await viewer.setView(state.camera, state.estimate[k]);
  },
  onExitPose: () => viewer.exitPoseView(),
  onHome: () => {
    state.userMoved = false;
    refit(true);
  },
  onScreenshot: () => {
    const link = document.createElement("a");
    link.href = viewer.screenshotDataUrl();
    link.download = `${state.info?.title ?? "mgso"}_view.png`;
    link.click();
  },
});

// ---- trajectory ----------------------------------------------------------------------

function applyTrajectory(t) {
  if (t.since === 0) state.estimate = t.estimate;
  else state.estimate = state.estimate.concat(t.estimate);
  state.keyframes = t.keyframes ?? [];
  state.groundTruth = t.ground_truth ?? [];
  state.mapSegment = t.map_segment ?? state.info?.map_segment ?? 0;
  viewer.setTrajectory(state.estimate, state.mapSegment);
  viewer.setGroundTruth(state.groundTruth);
  viewer.setKeyframes(state.camera, state.keyframes, state.mapSegment);
  ui.plots.setTrajectory(state.estimate, state.groundTruth, state.mapSegment);
  const n = state.estimate.length;
  const atEnd = ui.setPoseCount(n);
  if (state.live) {
    viewer.setCameraMarker("latest", state.camera, state.estimate[n - 1]);
    if (state.followLatest || atEnd) selectPose(n - 1, { images: false });
  }
}

async function syncTrajectory() {
  if (state.trajectoryBusy) return;
  state.trajectoryBusy = true;
  try {
    const since = state.estimate.length;
    const t = await getJSON(`/api/trajectory?since=${since}`);
    if (t.total < since || t.since !== since) {
      // The server's trajectory restarted: take it whole.
      applyTrajectory(await getJSON("/api/trajectory?since=0"));
    } else {
      applyTrajectory(t);
    }
    maybeRefit();
  } catch (error) {
    reportFetchError("trajectory", error);
  } finally {
    state.trajectoryBusy = false;
  }
  if (!state.stopped && state.stats && state.stats.poses > state.estimate.length) {
    setTimeout(syncTrajectory, 250);
  }
}

// ---- map -----------------------------------------------------------------------------

async function fetchMapDelta() {
  const since = viewer.map.version;
  const delta = parseMapDelta(await getBinary(`/api/map?since=${since}`));
  viewer.map.apply(delta);
  viewer.requestRender();
  return delta;
}

async function syncMap() {
  if (state.mapBusy) return;
  state.mapBusy = true;
  const before = viewer.map.version;
  try {
    await fetchMapDelta();
  } catch (error) {
    reportFetchError("map", error);
  } finally {
    state.mapBusy = false;
  }
  const wanted = state.stats?.map_version ?? 0;
  if (!state.stopped && viewer.map.version !== before && viewer.map.version < wanted) {
    setTimeout(syncMap, 0);
  }
}

// ---- points, metrics, files ----------------------------------------------------------

async function loadPoints() {
  if (state.points.busy) return;
  state.points.busy = true;
  state.points.last = performance.now();
  try {
    const points = parsePoints(await getBinary("/api/points"));
    viewer.setPoints(points);
    ui.showPointsLayer();
    ui.setPointCounts(viewer.pointCounts);
    ui.setLayerNote("points", viewer.pointsDrawn < points.count
      ? `${fmtCount(viewer.pointsDrawn)} of ${fmtCount(points.count)}` : fmtCount(points.count));
  } catch (error) {
    reportFetchError("points", error);
  } finally {
    state.points.busy = false;
  }
}

// Live: the MGSO points change with the keyframes; /api/info says when there are any.
async function maybeRefreshPoints(stats) {
  if (!state.live || state.stopped || state.points.busy || stats.done) return;
  if (stats.keyframes === state.points.keyframes) return;
  if (performance.now() - state.points.last < POINTS_INTERVAL_MS) return;
  state.points.keyframes = stats.keyframes;
  state.points.last = performance.now();
  try {
    const info = await getJSON("/api/info");
    if (info.has_points && !state.stopped) await loadPoints();
  } catch (error) {
    reportFetchError("info", error);
  }
}

async function loadMetrics() {
  try {
    ui.setMetrics(await getJSON("/api/metrics"));
  } catch (error) {
    ui.setMetrics(null);
    reportFetchError("metrics", error);
  }
}

async function loadFiles() {
  try {
    const { files } = await getJSON("/api/files");
    ui.setFiles(Array.isArray(files) ? files : []);
  } catch (error) {
    ui.noFiles("file list not available");
    reportFetchError("files", error);
    return;
  }
  if (ui.plots.wantsLatency()) loadLatency();
}

// tracking_latency.txt of a finished run (asked for only when /api/files lists it: a 404
// would be a console error).
async function loadLatency() {
  ui.plots.setLatencyPending(true);
  try {
    ui.plots.setLatencyText(await getText("/run/tracking_latency.txt"));
  } catch (error) {
    ui.plots.setLatencyText("");
    reportFetchError("tracking latency", error);
  }
}

// ---- inspector -----------------------------------------------------------------------

let inspectorTimer = 0;
let inspectorLast = 0;

function selectPose(k, { images = true, user = false } = {}) {
  const n = state.estimate.length;
  if (n === 0) return;
  k = Math.max(0, Math.min(n - 1, k));
  state.selected = k;
  if (user) state.followLatest = k === n - 1;
  const entry = state.estimate[k];
  viewer.setCameraMarker("selected", state.camera, entry);
  const show = (withImages) =>
    ui.setPose(k, entry, { ...state.info, map_segment: state.mapSegment }, { images: withImages });
  clearTimeout(inspectorTimer);
  const now = performance.now();
  if (images) {
    inspectorLast = now;
    show(true);
  } else if (user && now - inspectorLast > 300) {
    // Dragging the slider: images at most every 300 ms, and once it rests.
    inspectorLast = now;
    show(true);
  } else {
    show(false);
    if (user) inspectorTimer = setTimeout(() => selectPose(state.selected, { images: true }), 300);
  }
}

// ---- live frame ----------------------------------------------------------------------

async function maybeLoadLiveImages(stats) {
  const li = state.live_image;
  if (!state.live || li.busy || state.stopped) return;
  if (typeof stats.frame_id !== "number" || stats.frame_id < 0 || stats.frame_id === li.frameId) return;
  if (!(stats.poses > 0)) return; // 404 until there is a tracked frame
  const now = performance.now();
  if (now - li.last < LIVE_IMAGE_INTERVAL_MS) return;
  li.busy = true;
  li.last = now;
  li.frameId = stats.frame_id;
  const tag = `?frame=${stats.frame_id}`;
  const withRender = stats.gaussians > 0;
  try {
    await ui.setLiveImages(`/api/live/frame.jpg${tag}`, withRender ? `/api/live/render.jpg${tag}` : null,
      `frame ${stats.frame_id}${withRender ? "" : " · no map yet"}`);
  } finally {
    li.busy = false;
  }
}

// ---- events --------------------------------------------------------------------------

function onStats(stats) {
  state.stats = stats;
  ui.setStats(stats);
  if (!state.loaded) return; // start() catches up once the first load is in
  if (state.stopped && !stats.done) return;
  if (typeof stats.map_version === "number" && stats.map_version > viewer.map.version) syncMap();
  if (typeof stats.poses === "number" && stats.poses > state.estimate.length) syncTrajectory();
  maybeLoadLiveImages(stats);
  maybeRefreshPoints(stats);
}

let events = null;

function connectEvents() {
  ui.setConnection("connecting");
  events = new EventSource("/api/events");
  events.addEventListener("open", () => ui.setConnection(state.live ? "live" : "connected"));
  events.addEventListener("stats", (event) => {
    let stats;
    try {
      stats = JSON.parse(event.data);
    } catch {
      console.warn("viewer: a stats event that is not JSON:", event.data);
      return;
    }
    onStats(stats);
    if (stats.done) finish();
  });
  events.addEventListener("error", () => {
    // The stream ended without "done" (server gone or network down): no reconnection,
    // which would only log errors against a server that is not there.
    if (!events) return;
    events.close();
    events = null;
    state.stopped = true;
    ui.setConnection("disconnected");
  });
}

function finish() {
  if (events) {
    events.close();
    events = null;
  }
  const wasStopped = state.stopped;
  state.stopped = true;
  ui.setConnection("finished");
  if (wasStopped || !state.live) return;
  // The live run is over and its final map is in: fetch it (and the last poses) now, while
  // the run's server still answers.
  const s = state.stats;
  if (s.map_version > viewer.map.version && !state.mapBusy) syncMap();
  if (s.poses > state.estimate.length && !state.trajectoryBusy) syncTrajectory();
}

function reportFetchError(what, error) {
  if (error instanceof HttpError) {
    // An answer the API allows (404 for a missing item) or a server fault.
    console.warn(`viewer: ${what}: ${error.message}`);
  } else if (!state.stopped) {
    console.warn(`viewer: ${what}: ${error.message ?? error}`);
  }
}

// ---- framing -------------------------------------------------------------------------

function refit(force = false) {
  state.lastFit = performance.now();
  if (force || !state.userMoved) viewer.fit(state.estimate);
}

function maybeRefit() {
  if (!state.live || state.userMoved) return;
  if (performance.now() - state.lastFit < REFIT_INTERVAL_MS) return;
  refit();
}

// ---- start ---------------------------------------------------------------------------

async function start() {
  ui.setConnection("connecting");
  ui.setLoading("loading run…");
  let info;
  try {
    info = await getJSON("/api/info");
  } catch (error) {
    failStart("/api/info", error);
    return;
  }
  state.info = info;
  state.camera = info.camera ?? null;
  state.live = info.mode === "live";
  state.mapSegment = info.map_segment ?? 0;
  viewer.throttle = state.live;
  ui.setInfo(info);
  // Stats flow from now on (a live run does not wait for the page); the map and the
  // trajectory follow them once the first full load is in.
  connectEvents();
  loadMetrics();
  loadFiles();

  ui.setLoading("loading trajectory and map…");
  state.mapBusy = true;
  state.trajectoryBusy = true;
  try {
    const [trajectory] = await Promise.all([getJSON("/api/trajectory?since=0"), fetchMapDelta()]);
    applyTrajectory(trajectory);
  } catch (error) {
    failStart("loading the run", error);
    return;
  } finally {
    state.mapBusy = false;
    state.trajectoryBusy = false;
  }
  state.loaded = true;
  refit(true);
  if (!state.live && state.estimate.length) selectPose(Math.floor(state.estimate.length / 2));
  ui.setLoading(null);
  if (state.stats) onStats(state.stats); // what arrived meanwhile
  // A finished run's first view settles (sorted splats); a live one's map changes all the
  // time: one sorted frame is enough.
  await viewer.settle(state.live ? { timeoutMs: 3000, maxRounds: 2 } : { timeoutMs: 8000 });
  hooks.ready = true;
  document.body.dataset.ready = "true";
  if (info.has_points) loadPoints();
}

// The page cannot start: a server that is gone is a state to show; an answer that breaks
// the API is an error.
function failStart(what, error) {
  ui.setLoading(null);
  if (error instanceof TypeError) {
    // fetch's network failure: the server is not there (any more).
    if (events) {
      events.close();
      events = null;
    }
    state.stopped = true;
    ui.setConnection("disconnected");
    ui.showError(`${what}: the server does not answer`);
    console.warn(`viewer: ${what}: ${error.message}`);
    return;
  }
  ui.setConnection("error");
  ui.showError(`${what}: ${error.message}`);
  console.error(`viewer: ${what}: ${error.message}`);
}

start();
