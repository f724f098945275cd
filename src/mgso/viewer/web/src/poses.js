// Poses: world_from_cam, OpenCV camera axes (x right, y down, z forward), quaternions
// [w, x, y, z] as the API writes them.
import * as THREE from "three";

// three.js cameras look down -z with y up: the OpenCV camera turned 180° about its x axis.
const OPENCV_TO_THREE = new THREE.Quaternion(1, 0, 0, 0);

export function poseQuaternion(q) {
  const quat = new THREE.Quaternion(q[1], q[2], q[3], q[0]);
  if (quat.lengthSq() > 0) quat.normalize();
  return quat;
}

// The three.js camera orientation (world from three camera) of an OpenCV pose, optionally
// turned by `turnRadians` about the camera's own (OpenCV, downward) y axis first.
export function threeCameraQuaternion(q, turnRadians = 0) {
  const quat = poseQuaternion(q);
  if (turnRadians) quat.multiply(new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), turnRadians));
  return quat.multiply(OPENCV_TO_THREE);
}

// The OpenCV camera's forward (z) axis in the world.
export function forwardOf(q) {
  return new THREE.Vector3(0, 0, 1).applyQuaternion(poseQuaternion(q));
}

// A WebGL projection matrix equal to the pinhole K (DSO convention: pixel centres at
// integer coordinates, so a pixel's GL window centre is +0.5) for a `width` × `height`
// image, near/far clip planes.
export function pinholeProjection(camera, near = 0.01, far = 1000) {
  const { width: w, height: h, fx, fy } = camera;
  const cx = camera.cx + 0.5;
  const cy = camera.cy + 0.5;
  const m = new THREE.Matrix4();
  // prettier-ignore
  m.set(
    2 * fx / w, 0, 1 - 2 * cx / w, 0,
    0, 2 * fy / h, 2 * cy / h - 1, 0,
    0, 0, -(far + near) / (far - near), -2 * far * near / (far - near),
    0, 0, -1, 0,
  );
  return m;
}

// Positions of a list of trajectory entries, as [x, y, z] arrays.
export function positionsOf(entries) {
  return entries.map((e) => [e.p[0], e.p[1], e.p[2]]);
}

// Box around points given as [x, y, z] arrays.
export function boxOf(points) {
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  for (const p of points) box.expandByPoint(v.set(p[0], p[1], p[2]));
  return box;
}
