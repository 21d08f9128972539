// Small 3D helpers for the top-down view: quaternions (w, x, y, z as in MuJoCo), rigid
// transforms, each geom's outline seen from above, and a convex hull.

export const GEOM = {
  PLANE: 1,
  SPHERE: 2,
  CAPSULE: 3,
  ELLIPSOID: 4,
  CYLINDER: 5,
  BOX: 6,
  MESH: 7,
};

export function quatMul(a, b) {
  return [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
  ];
}

export function quatRotate(q, v) {
  const [w, x, y, z] = q;
  // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z)
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [
    v[0] + w * tx + (y * tz - z * ty),
    v[1] + w * ty + (z * tx - x * tz),
    v[2] + w * tz + (x * ty - y * tx),
  ];
}

export function quatYaw(q) {
  const [w, x, y, z] = q;
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

export function normQuat(q) {
  const n = Math.hypot(q[0], q[1], q[2], q[3]);
  if (!(n > 1e-9)) return [1, 0, 0, 0];
  return [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
}

// Composes world pose of a body with a local pose: returns {p, q} in the world.
export function compose(bp, bq, lp, lq) {
  const r = quatRotate(bq, lp);
  return { p: [bp[0] + r[0], bp[1] + r[1], bp[2] + r[2]], q: quatMul(bq, lq) };
}

function ring(rx, ry, z, n) {
  const pts = [];
  for (let i = 0; i < n; i++) {
    const a = (2 * Math.PI * i) / n;
    pts.push([rx * Math.cos(a), ry * Math.sin(a), z]);
  }
  return pts;
}

// Points in the geom's own frame whose projection's convex hull is the geom seen from
// above (exact for boxes, close for round shapes). Null for shapes not drawn (planes).
export function geomSamples(type, size) {
  const sx = size[0], sy = size[1], sz = size[2];
  switch (type) {
    case GEOM.BOX:
    case GEOM.MESH: {
      if (!(sx > 0 && sy > 0)) return null;
      const pts = [];
      for (const a of [-1, 1]) for (const b of [-1, 1]) for (const c of [-1, 1]) pts.push([a * sx, b * sy, c * (sz || 0)]);
      return pts;
    }
    case GEOM.CYLINDER:
      return [...ring(sx, sx, -sy, 24), ...ring(sx, sx, sy, 24)];
    case GEOM.CAPSULE:
      // Cylinder of radius r and half length h, capped by spheres: sample the caps' rings.
      return [
        ...ring(sx, sx, -sy, 20), ...ring(sx, sx, sy, 20),
        ...ring(sx * 0.7, sx * 0.7, -sy - sx * 0.7, 12), ...ring(sx * 0.7, sx * 0.7, sy + sx * 0.7, 12),
        [0, 0, -sy - sx], [0, 0, sy + sx],
      ];
    case GEOM.SPHERE:
      return [...ring(sx, sx, 0, 24), [0, 0, sx], [0, 0, -sx]];
    case GEOM.ELLIPSOID: {
      const pts = ring(sx, sy, 0, 24);
      for (let i = 0; i < 24; i++) {
        const a = (2 * Math.PI * i) / 24;
        pts.push([sx * Math.cos(a), 0, sz * Math.sin(a)], [0, sy * Math.cos(a), sz * Math.sin(a)]);
      }
      return pts;
    }
    default:
      return null;
  }
}

// Convex hull of 2D points (monotone chain), counter-clockwise, no repeated end point.
export function convexHull(points) {
  if (points.length < 3) return points.slice();
  const p = points.slice().sort((a, b) => (a[0] - b[0]) || (a[1] - b[1]));
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [];
  for (const pt of p) {
    while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], pt) <= 1e-12) lower.pop();
    lower.push(pt);
  }
  const upper = [];
  for (let i = p.length - 1; i >= 0; i--) {
    const pt = p[i];
    while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], pt) <= 1e-12) upper.pop();
    upper.push(pt);
  }
  upper.pop();
  lower.pop();
  return lower.concat(upper);
}

// World-frame outline (2D hull) and top height of a geom at world pose {p, q}.
export function footprint(samples, pose) {
  let top = -Infinity;
  const pts = new Array(samples.length);
  for (let i = 0; i < samples.length; i++) {
    const r = quatRotate(pose.q, samples[i]);
    const z = pose.p[2] + r[2];
    if (z > top) top = z;
    pts[i] = [pose.p[0] + r[0], pose.p[1] + r[1]];
  }
  return { hull: convexHull(pts), top };
}
