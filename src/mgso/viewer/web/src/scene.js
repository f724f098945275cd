// The 3D view: three.js scene, Spark splat renderer, orbit camera and the layers
// (map, MGSO points, trajectory, ground truth, keyframe frusta, selected camera, axes).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { LineSegments2 } from "three/addons/lines/LineSegments2.js";
import { LineSegmentsGeometry } from "three/addons/lines/LineSegmentsGeometry.js";
import { LineMaterial } from "three/addons/lines/LineMaterial.js";
import { SparkRenderer } from "@sparkjsdev/spark";
import { GaussianMap } from "./splats.js";
import { forwardOf, pinholeProjection, threeCameraQuaternion } from "./poses.js";

// Live runs with software WebGL: the map and trajectory are redrawn at most this often
// (each frame costs ~0.3-1 s of a core that the run needs).
const SOFTWARE_LIVE_INTERVAL_MS = 2000;

export const COLORS = {
  background: 0x0c0f14,
  estimate: 0x2ee6c5,
  estimateOther: 0x6b7686,
  groundTruth: 0xff9e3d,
  keyframe: 0x7aa2ff,
  keyframeOther: 0x4a5363,
  selected: 0xffffff,
  latest: 0xff5c8a,
};

// Point colours by io::CloudPoint::source.
export const SOURCE_COLORS = [
  { name: "active", color: 0xffc145 },
  { name: "marginalized", color: 0x4ea8ff },
  { name: "extra", color: 0x59e08c },
  { name: "interpolated", color: 0xb08cff },
];

const MAX_DRAWN_POINTS = 200000;

// 8-bit sRGB to three's linear working colour space (point colours are sRGB).
const SRGB_TO_LINEAR = new Float32Array(256).map(
  (_, i) => new THREE.Color().setRGB(i / 255, 0, 0, THREE.SRGBColorSpace).r,
);

function nextFrame() {
  return new Promise((resolve) => requestAnimationFrame(() => resolve()));
}

function isSoftwareRenderer(gl) {
  const software = /swiftshader|llvmpipe|softpipe|software/i;
  let name = String(gl.getParameter(gl.RENDERER));
  if (!software.test(name) && /^WebKit/i.test(name)) {
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    if (info) name = String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL));
  }
  return software.test(name);
}

function fatLines(color, width, { vertexColors = false } = {}) {
  const material = new LineMaterial({
    color: vertexColors ? 0xffffff : color,
    linewidth: width,
    vertexColors,
    worldUnits: false,
    transparent: false,
  });
  const lines = new LineSegments2(new LineSegmentsGeometry(), material);
  lines.frustumCulled = false;
  lines.visible = false;
  return lines;
}

// Line segments of a camera frustum (apex at the camera centre, base `depth` ahead) plus a
// small tick on the base's top edge (OpenCV y down: the top is -y), in the camera frame.
function frustumSegments(camera, depth) {
  const w = camera?.width ?? 640;
  const h = camera?.height ?? 480;
  const fx = camera?.fx ?? 0.5 * w / Math.tan(Math.PI / 6);
  const fy = camera?.fy ?? fx;
  const cx = camera?.cx ?? (w - 1) / 2;
  const cy = camera?.cy ?? (h - 1) / 2;
  const corner = (u, v) => [((u - cx) / fx) * depth, ((v - cy) / fy) * depth, depth];
  const c = [corner(-0.5, -0.5), corner(w - 0.5, -0.5), corner(w - 0.5, h - 0.5), corner(-0.5, h - 0.5)];
  const o = [0, 0, 0];
  const top = [(c[0][0] + c[1][0]) / 2, c[0][1] - 0.25 * (c[3][1] - c[0][1]), depth];
  return [
    [o, c[0]], [o, c[1]], [o, c[2]], [o, c[3]],
    [c[0], c[1]], [c[1], c[2]], [c[2], c[3]], [c[3], c[0]],
    [c[0], top], [top, c[1]],
  ];
}

export class Viewer3D {
  constructor(host) {
    this.host = host;
    this.renderer = new THREE.WebGLRenderer({
      antialias: false,
      alpha: false,
      preserveDrawingBuffer: true,
      powerPreference: "high-performance",
    });
    // Software WebGL (SwiftShader, llvmpipe: headless browsers, machines without a GPU)
    // spends ~0.5 s on a frame of a 10k-Gaussian map at 900×750: the interactive view then
    // renders at half resolution (setView always renders at the camera's full size).
    this.softwareGl = isSoftwareRenderer(this.renderer.getContext());
    this.pixelRatio = this.softwareGl ? 0.5 : Math.min(window.devicePixelRatio || 1, 2);
    this.renderer.setPixelRatio(this.pixelRatio);
    this.canvas = this.renderer.domElement;
    this.canvas.id = "view-canvas";
    host.appendChild(this.canvas);

    this.scene = new THREE.Scene();
    this.background = new THREE.Color(COLORS.background);
    this.scene.background = this.background;

    this.spark = new SparkRenderer({
      renderer: this.renderer,
      onDirty: () => this.requestRender(),
      // As the MGSO rasterizer: Σ₂ + 0.3 I without opacity compensation, cut where
      // α < 1/255 (k = √(2 ln 255) = 3.33 standard deviations at full opacity).
      preBlurAmount: 0.3,
      blurAmount: 0,
      maxStdDev: Math.sqrt(2 * Math.log(255)),
      minAlpha: 1 / 255,
    });
    this.scene.add(this.spark);

    this.camera = new THREE.PerspectiveCamera(55, 1, 0.01, 1000);
    this.camera.up.set(0, -1, 0); // OpenCV-like world: y down
    this.camera.position.set(0, -1, -3);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.15;
    this.controls.screenSpacePanning = true;
    this.controls.zoomToCursor = true;
    this.controls.addEventListener("change", () => this.requestRender());
    // While the user drags, frames follow at the duty cycle alone (see requestRender).
    this.interacting = false;
    this.controls.addEventListener("start", () => {
      this.interacting = true;
    });
    this.controls.addEventListener("end", () => {
      this.interacting = false;
    });

    // The camera of setView (an exact pinhole projection).
    this.poseCamera = new THREE.PerspectiveCamera();
    this.poseCamera.matrixAutoUpdate = true;
    this.activeCamera = this.camera;
    this.poseView = null;

    this.map = new GaussianMap();
    this.scene.add(this.map.mesh);

    this.points = new THREE.Points(
      new THREE.BufferGeometry(),
      new THREE.PointsMaterial({ size: 1, sizeAttenuation: false, vertexColors: true }),
    );
    this.points.frustumCulled = false;
    this.points.visible = false;
    this.pointColorMode = "source";
    this.scene.add(this.points);

    this.trajectoryLine = fatLines(0xffffff, 2.5, { vertexColors: true });
    this.groundTruthLine = fatLines(COLORS.groundTruth, 2);
    this.keyframeFrusta = new THREE.LineSegments(
      new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ vertexColors: true }),
    );
    this.keyframeFrusta.frustumCulled = false;
    this.selectedFrustum = fatLines(COLORS.selected, 2);
    this.latestFrustum = fatLines(COLORS.latest, 2);
    this.axes = new THREE.AxesHelper(1);
    this.axes.visible = false;
    for (const o of [this.trajectoryLine, this.groundTruthLine, this.keyframeFrusta, this.selectedFrustum, this.latestFrustum, this.axes]) {
      this.scene.add(o);
    }

    // What the layer toggles ask for; `has` says what there is to show.
    this.layers = {
      map: { on: true },
      points: { on: true },
      trajectory: { on: true },
      groundTruth: { on: true },
      keyframes: { on: true },
      cameras: { on: true },
      axes: { on: false },
    };
    this.has = { points: false, trajectory: false, groundTruth: false, keyframes: false, selected: false, latest: false };

    this.extent = 1;
    this.frames = 0;
    this.renderPending = false;
    this.throttle = false;
    this.frameCost = 0;
    this.lastFrameEnd = 0;
    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
  }

  // ---- rendering -------------------------------------------------------------------

  // Renders on the next animation frame. With `throttle` (live runs, where the page may
  // share the machine with the run), frames keep a duty cycle of at most one half, and a
  // quarter with software WebGL (whose frames are CPU time taken from the run): after a
  // frame that took T ms (until the next animation frame, so GPU time included) the next
  // waits T, or 3 T. With software WebGL the live updates (map, trajectory) are also shown
  // at most every SOFTWARE_LIVE_INTERVAL_MS unless the user is moving the view.
  requestRender() {
    if (this.renderPending) return;
    this.renderPending = true;
    const idleFactor = this.softwareGl ? 3 : 1;
    let wait = this.throttle ? this.lastFrameEnd + idleFactor * this.frameCost - performance.now() : 0;
    if (this.throttle && this.softwareGl && !this.interacting) {
      wait = Math.max(wait, this.lastFrameEnd + SOFTWARE_LIVE_INTERVAL_MS - performance.now());
    }
    if (wait > 1) setTimeout(() => requestAnimationFrame(() => this.frame()), wait);
    else requestAnimationFrame(() => this.frame());
  }

  frame() {
    this.renderPending = false;
    if (this.settling) return; // settle() renders itself
    if (this.activeCamera === this.camera && this.controls.update()) this.requestRender();
    // The selected camera's frustum is hidden while the view is (nearly) at its centre.
    if (this.lookingFrom && this.has.selected && this.layers.cameras.on && !this.poseView) {
      const near = this.camera.position.distanceTo(this.lookingFrom) < 2 * this.frustumDepth();
      this.selectedFrustum.visible = !near;
      if (!near) this.lookingFrom = null;
    }
    const start = performance.now();
    this.renderer.render(this.scene, this.activeCamera);
    this.frames += 1;
    requestAnimationFrame(() => {
      const now = performance.now();
      this.frameCost = 0.6 * this.frameCost + 0.4 * (now - start);
      this.lastFrameEnd = now;
    });
  }

  // Renders until Spark's splats are generated and sorted for the current view: render
  // (which starts a generation and a sort when the view or the map changed), wait without
  // rendering until the sort is in, render again; done once a render starts nothing new.
  // Software WebGL (SwiftShader) spends ~0.1-1 s per frame, so the frames are few.
  async settle({ timeoutMs = 15000, maxRounds = 8 } = {}) {
    const start = performance.now();
    const spark = this.spark;
    const busy = () => spark.sorting || spark.sortDirty || spark.display !== spark.current;
    this.settling = true;
    try {
      for (let round = 0; round < maxRounds && performance.now() - start < timeoutMs; ++round) {
        this.renderer.render(this.scene, this.activeCamera);
        this.frames += 1;
        if (round > 0 && !busy()) break;
        while (busy() && performance.now() - start < timeoutMs) {
          await new Promise((resolve) => setTimeout(resolve, 10));
        }
      }
    } finally {
      this.settling = false;
    }
    await nextFrame();
  }

  resize() {
    if (this.poseView) return; // setView holds the canvas at the camera's size
    const width = Math.max(1, this.host.clientWidth);
    const height = Math.max(1, this.host.clientHeight);
    this.renderer.setPixelRatio(this.pixelRatio);
    this.renderer.setSize(width, height, false);
    this.canvas.style.width = "100%";
    this.canvas.style.height = "100%";
    this.canvas.style.left = "0";
    this.canvas.style.top = "0";
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  // ---- layers ----------------------------------------------------------------------

  setLayer(name, on) {
    this.layers[name].on = on;
    this.applyVisibility();
  }

  applyVisibility() {
    const pose = !!this.poseView;
    const L = this.layers;
    this.map.mesh.visible = L.map.on || pose;
    this.points.visible = !pose && L.points.on && this.has.points;
    this.trajectoryLine.visible = !pose && L.trajectory.on && this.has.trajectory;
    this.groundTruthLine.visible = !pose && L.groundTruth.on && this.has.groundTruth;
    this.keyframeFrusta.visible = !pose && L.keyframes.on && this.has.keyframes;
    this.selectedFrustum.visible = !pose && L.cameras.on && this.has.selected;
    this.latestFrustum.visible = !pose && L.cameras.on && this.has.latest;
    this.axes.visible = !pose && L.axes.on;
    this.scene.background = pose ? new THREE.Color(0, 0, 0) : this.background;
    this.requestRender();
  }

  // MGSO points: every point counted, at most MAX_DRAWN_POINTS drawn (an even subsample:
  // a dense run has close to a million, which would bury the map).
  setPoints(points) {
    const stride = Math.max(1, Math.ceil(points.count / MAX_DRAWN_POINTS));
    const drawn = Math.ceil(points.count / stride);
    const positions = new Float32Array(drawn * 3);
    const rgb = new Float32Array(drawn * 3);
    const bySource = new Float32Array(drawn * 3);
    const palette = SOURCE_COLORS.map((s) => new THREE.Color(s.color));
    const fallback = new THREE.Color(0x999999);
    this.pointCounts = [0, 0, 0, 0];
    for (let i = 0; i < points.count; ++i) {
      const s = points.sources[i];
      if (s < 4) this.pointCounts[s] += 1;
    }
    for (let j = 0, i = 0; i < points.count; i += stride, ++j) {
      const c = palette[points.sources[i]] ?? fallback;
      for (let d = 0; d < 3; ++d) {
        positions[j * 3 + d] = points.positions[i * 3 + d];
        rgb[j * 3 + d] = SRGB_TO_LINEAR[points.colors[i * 3 + d]];
      }
      bySource[j * 3] = c.r;
      bySource[j * 3 + 1] = c.g;
      bySource[j * 3 + 2] = c.b;
    }
    this.pointsDrawn = drawn;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    this.pointColors = { rgb: new THREE.BufferAttribute(rgb, 3), source: new THREE.BufferAttribute(bySource, 3) };
    geometry.setAttribute("color", this.pointColors[this.pointColorMode]);
    this.points.geometry.dispose();
    this.points.geometry = geometry;
    this.has.points = points.count > 0;
    this.applyVisibility();
  }

  setPointColorMode(mode) {
    this.pointColorMode = mode;
    if (this.pointColors) this.points.geometry.setAttribute("color", this.pointColors[mode]);
    this.requestRender();
  }

  setPointSize(size) {
    this.points.material.size = size;
    this.requestRender();
  }

  // The estimate as line segments within each segment; the map segment in colour.
  setTrajectory(estimate, mapSegment) {
    const positions = [];
    const colors = [];
    const main = new THREE.Color(COLORS.estimate);
    const other = new THREE.Color(COLORS.estimateOther);
    for (let i = 1; i < estimate.length; ++i) {
      const a = estimate[i - 1];
      const b = estimate[i];
      if (a.segment !== b.segment) continue;
      positions.push(...a.p, ...b.p);
      const c = b.segment === mapSegment ? main : other;
      colors.push(c.r, c.g, c.b, c.r, c.g, c.b);
    }
    this.has.trajectory = positions.length > 0;
    if (this.has.trajectory) {
      const geometry = new LineSegmentsGeometry();
      geometry.setPositions(positions);
      geometry.setColors(colors);
      this.trajectoryLine.geometry.dispose();
      this.trajectoryLine.geometry = geometry;
    }
    this.applyVisibility();
  }

  setGroundTruth(groundTruth) {
    const positions = [];
    for (let i = 1; i < groundTruth.length; ++i) {
      positions.push(...groundTruth[i - 1].p, ...groundTruth[i].p);
    }
    this.has.groundTruth = positions.length > 0;
    if (this.has.groundTruth) {
      const geometry = new LineSegmentsGeometry();
      geometry.setPositions(positions);
      this.groundTruthLine.geometry.dispose();
      this.groundTruthLine.geometry = geometry;
    }
    this.applyVisibility();
  }

  frustumDepth() {
    return Math.max(1e-4, 0.045 * this.extent);
  }

  frustumPositions(camera, entry, depth) {
    const m = new THREE.Matrix4().compose(
      new THREE.Vector3(...entry.p),
      new THREE.Quaternion(entry.q[1], entry.q[2], entry.q[3], entry.q[0]).normalize(),
      new THREE.Vector3(1, 1, 1),
    );
    const v = new THREE.Vector3();
    const out = [];
    for (const [a, b] of frustumSegments(camera, depth)) {
      v.set(...a).applyMatrix4(m);
      out.push(v.x, v.y, v.z);
      v.set(...b).applyMatrix4(m);
      out.push(v.x, v.y, v.z);
    }
    return out;
  }

  // Keyframe frusta: sized to the trajectory's extent, smaller where keyframes are dense
  // (about half the median spacing of consecutive keyframes) so that they do not merge.
  setKeyframes(camera, keyframes, mapSegment) {
    this.keyframeData = { camera, keyframes, mapSegment };
    const gaps = [];
    for (let i = 1; i < keyframes.length; ++i) {
      if (keyframes[i].segment !== keyframes[i - 1].segment) continue;
      const a = keyframes[i - 1].p;
      const b = keyframes[i].p;
      gaps.push(Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    }
    gaps.sort((x, y) => x - y);
    const full = this.frustumDepth() * 0.8;
    const depth = gaps.length >= 3
      ? Math.min(full, Math.max(0.25 * full, 0.6 * gaps[Math.floor(gaps.length / 2)]))
      : full;
    const positions = [];
    const colors = [];
    const main = new THREE.Color(COLORS.keyframe);
    const other = new THREE.Color(COLORS.keyframeOther);
    for (const kf of keyframes) {
      const p = this.frustumPositions(camera, kf, depth);
      positions.push(...p);
      const c = kf.segment === mapSegment ? main : other;
      for (let i = 0; i < p.length / 3; ++i) colors.push(c.r, c.g, c.b);
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
    geometry.setAttribute("color", new THREE.Float32BufferAttribute(colors, 3));
    this.keyframeFrusta.geometry.dispose();
    this.keyframeFrusta.geometry = geometry;
    this.has.keyframes = keyframes.length > 0;
    this.applyVisibility();
  }

  setCameraMarker(which, camera, entry) {
    const line = which === "selected" ? this.selectedFrustum : this.latestFrustum;
    if (which === "selected") this.lookingFrom = null;
    this.has[which] = !!entry;
    if (entry) {
      const geometry = new LineSegmentsGeometry();
      geometry.setPositions(this.frustumPositions(camera, entry, this.frustumDepth()));
      line.geometry.dispose();
      line.geometry = geometry;
    }
    this.applyVisibility();
  }

  // ---- camera ----------------------------------------------------------------------

  // Frames the trajectory and the map: from behind and above the first pose, looking at
  // their common centre.
  fit(estimate) {
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (const e of estimate) box.expandByPoint(v.set(...e.p));
    const mapBox = this.map.robustBounds();
    const trajSize = box.isEmpty() ? 0 : box.getSize(v).length();
    const mapSize = mapBox.isEmpty() ? 0 : mapBox.getSize(new THREE.Vector3()).length();
    const all = box.clone();
    if (!mapBox.isEmpty()) all.union(mapBox);
    const center = all.isEmpty() ? new THREE.Vector3() : all.getCenter(new THREE.Vector3());
    const radius = Math.max(trajSize, 0.5 * mapSize, 1e-3) * 0.5;
    this.extent = Math.max(trajSize, 0.25 * mapSize, 1e-3);
    let forward = new THREE.Vector3(0, 0, 1);
    let origin = center.clone();
    if (estimate.length > 0) {
      forward = forwardOf(estimate[0].q);
      origin = new THREE.Vector3(...estimate[0].p);
    }
    const up = new THREE.Vector3(0, -1, 0);
    const distance = radius * 2.6 + 1e-3;
    const eye = origin.clone()
      .addScaledVector(forward, -distance)
      .addScaledVector(up, distance * 0.55);
    this.home = { eye, center: center.clone() };
    this.goHome();
    if (this.keyframeData) {
      const { camera, keyframes, mapSegment } = this.keyframeData;
      this.setKeyframes(camera, keyframes, mapSegment);
    }
    this.axes.scale.setScalar(this.frustumDepth() * 1.5);
  }

  goHome() {
    if (!this.home) return;
    this.exitPoseView();
    const { eye, center } = this.home;
    this.lookingFrom = null;
    this.camera.fov = 55;
    this.camera.position.copy(eye);
    this.controls.target.copy(center);
    this.updateClipPlanes();
    this.controls.update();
    this.requestRender();
  }

  updateClipPlanes() {
    const scale = Math.max(this.extent, 1e-3);
    this.camera.near = scale * 1e-3;
    this.camera.far = scale * 1e3;
    this.camera.updateProjectionMatrix();
  }

  // Moves the orbit camera onto a pose (same centre and viewing direction, the vertical
  // field of view of the camera), orbiting about a point ahead of it.
  lookFromPose(camera, entry) {
    this.exitPoseView();
    const position = new THREE.Vector3(...entry.p);
    const forward = forwardOf(entry.q);
    this.camera.position.copy(position);
    this.camera.quaternion.copy(threeCameraQuaternion(entry.q));
    if (camera) {
      // The whole image in view: the camera's vertical field of view, or wider where the
      // canvas is narrower than the image.
      const vertical = 2 * Math.atan(camera.height / (2 * camera.fy));
      const horizontal = 2 * Math.atan(camera.width / (2 * camera.fx) / this.camera.aspect);
      this.camera.fov = THREE.MathUtils.radToDeg(Math.max(vertical, horizontal));
    }
    this.lookingFrom = position.clone();
    this.controls.target.copy(position).addScaledVector(forward, Math.max(0.3 * this.extent, 1e-3));
    this.updateClipPlanes();
    this.controls.update();
    this.requestRender();
  }

  // The test view: the canvas at exactly width × height device pixels, the three camera at
  // pose `entry` with the exact pinhole projection, only the map, black background, Spark
  // settled. The canvas then shows what the MGSO rasterizer renders for that view.
  // `turnDegrees` turns the camera about its own vertical axis (a view that must not match).
  async setView(camera, entry, { turnDegrees = 0 } = {}) {
    this.poseView = { entry };
    document.body.classList.add("pose-view");
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(camera.width, camera.height, false);
    this.canvas.style.width = `${camera.width}px`;
    this.canvas.style.height = `${camera.height}px`;
    // Centred where it fits, else at the top left (always on the page).
    this.canvas.style.left = `${Math.max(0, Math.floor((this.host.clientWidth - camera.width) / 2))}px`;
    this.canvas.style.top = `${Math.max(0, Math.floor((this.host.clientHeight - camera.height) / 2))}px`;
    const pc = this.poseCamera;
    pc.near = 0.01;
    pc.far = 1000;
    pc.position.set(...entry.p);
    pc.quaternion.copy(threeCameraQuaternion(entry.q, THREE.MathUtils.degToRad(turnDegrees)));
    pc.updateMatrixWorld(true);
    pc.projectionMatrix.copy(pinholeProjection(camera, pc.near, pc.far));
    pc.projectionMatrixInverse.copy(pc.projectionMatrix).invert();
    this.activeCamera = pc;
    this.controls.enabled = false;
    this.spark.sortRadial = false; // the rasterizer sorts by view depth
    this.applyVisibility();
    await this.settle();
  }

  exitPoseView() {
    if (!this.poseView) return;
    this.poseView = null;
    document.body.classList.remove("pose-view");
    this.activeCamera = this.camera;
    this.controls.enabled = true;
    this.spark.sortRadial = true;
    this.applyVisibility();
    this.resize();
  }

  screenshotDataUrl() {
    this.renderer.render(this.scene, this.activeCamera);
    return this.canvas.toDataURL("image/png");
  }
}
