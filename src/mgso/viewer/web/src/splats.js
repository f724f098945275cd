// The 3DGS map as Spark splats, kept in step with /api/map deltas by Gaussian id.
import * as THREE from "three";
import { PackedSplats, SplatMesh } from "@sparkjsdev/spark";

const center = new THREE.Vector3();
const scales = new THREE.Vector3();
const quaternion = new THREE.Quaternion();
const color = new THREE.Color();
const HIDDEN_SCALE = new THREE.Vector3(1e-6, 1e-6, 1e-6);
const IDENTITY = new THREE.Quaternion();
const BLACK = new THREE.Color(0, 0, 0);

export class GaussianMap {
  constructor() {
    this.packed = new PackedSplats();
    this.mesh = new SplatMesh({ packedSplats: this.packed });
    this.mesh.name = "map";
    this.slots = new Map(); // Gaussian id -> slot in this.packed
    this.free = []; // slots of removed Gaussians, for reuse
    this.version = 0; // the map version held (pass as `since`)
    this.bounds = new THREE.Box3();
    this.boundsDirty = true;
  }

  get count() {
    return this.slots.size;
  }

  // Applies one parsed /api/map delta (api.js parseMapDelta).
  apply(delta) {
    const packed = this.packed;
    if (delta.reset) {
      this.slots.clear();
      this.free.length = 0;
      packed.numSplats = 0;
    }
    const data = delta.changed;
    for (let i = 0; i < delta.changedCount; ++i) {
      const id = delta.changedIds[i];
      const b = i * 14;
      center.set(data[b], data[b + 1], data[b + 2]);
      scales.set(data[b + 3], data[b + 4], data[b + 5]);
      // The API writes rotations w, x, y, z.
      quaternion.set(data[b + 7], data[b + 8], data[b + 9], data[b + 6]);
      if (quaternion.lengthSq() > 0) quaternion.normalize();
      else quaternion.identity();
      // Spark takes the values as they are (what the rasterizer writes to the image).
      color.r = data[b + 11];
      color.g = data[b + 12];
      color.b = data[b + 13];
      const opacity = data[b + 10];
      let slot = this.slots.get(id);
      if (slot === undefined) {
        slot = this.free.length > 0 ? this.free.pop() : packed.numSplats;
        this.slots.set(id, slot);
      }
      packed.setSplat(slot, center, scales, quaternion, opacity, color);
    }
    for (const id of delta.removed) {
      const slot = this.slots.get(id);
      if (slot === undefined) continue;
      this.slots.delete(id);
      packed.setSplat(slot, center.set(0, 0, 0), HIDDEN_SCALE, IDENTITY, 0, BLACK);
      this.free.push(slot);
    }
    this.version = delta.version;
    packed.needsUpdate = true;
    this.mesh.updateVersion();
    this.boundsDirty = true;
  }

  // A robust box around the Gaussians' centres (5th to 95th percentile per axis), for
  // framing the view; empty without Gaussians.
  robustBounds() {
    if (!this.boundsDirty) return this.bounds;
    this.boundsDirty = false;
    this.bounds.makeEmpty();
    const n = this.count;
    if (n === 0) return this.bounds;
    const stride = Math.max(1, Math.floor(n / 20000));
    const xs = [];
    const ys = [];
    const zs = [];
    let k = 0;
    for (const slot of this.slots.values()) {
      if (k++ % stride !== 0) continue;
      const s = this.packed.getSplat(slot);
      xs.push(s.center.x);
      ys.push(s.center.y);
      zs.push(s.center.z);
    }
    const q = (values, f) => values[Math.min(values.length - 1, Math.floor(f * values.length))];
    for (const v of [xs, ys, zs]) v.sort((a, b) => a - b);
    this.bounds.min.set(q(xs, 0.05), q(ys, 0.05), q(zs, 0.05));
    this.bounds.max.set(q(xs, 0.95), q(ys, 0.95), q(zs, 0.95));
    return this.bounds;
  }
}
