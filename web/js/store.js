// The page's model of the server: the latest frame of every kind, kept as decoded, the
// map grid (full frames and changed tiles merged), and the series the plots draw
// (trajectories, coverage, tick times, pose error), restored from the history frame on
// connect.
//
// Pose error after a reload: the history carries the estimate's trajectory (map frame)
// and the base body's (world), not the error itself. The page rebuilds the error series:
//   1. the map-to-world alignment of this world: the one this tab took live (kept in
//      sessionStorage, checked against the history's first true sample), else a
//      least-squares rigid fit (2D Kabsch) of the first metre of the two trajectories;
//   2. the truth interpolated in time at each estimate sample (both sampled every 5 cm
//      or 1 s; no sample when the bracketing truth samples are more than 1.5 s apart);
//   3. the distance between the estimate carried into the world and that truth.

import { geomSamples, normQuat } from './geometry.js';
import { toNum } from './schema.js';

const ALIGN_KEY = 'youbot.mapToWorld';
const FIT_SPAN = 1.0; // m of path the fallback alignment fits over
const MAX_TRUTH_GAP = 1.5; // s between the truth samples an error sample interpolates

// Names the sim may give the robot's base body.
const BASE_PATTERNS = [/^(youbot[_./-]?)?base(_link)?$/i, /base_link/i, /(^|[_./-])base($|[_./-])/i, /base/i];

export class Store {
  constructor() {
    this.scene = null;
    this.poses = null;
    this.state = null;
    this.map = null;
    this.mission = null;
    this.status = null;
    this.events = [];
    this.baseBody = -1;
    this.lastPublish = 0;
    this.resetCount = -1;
    this.missions = new Map(); // id -> Mission, the newest kept
    this.mapUpdates = 0; // tile frames applied
    this.mapMisses = 0; // tile frames that did not fit (the next full frame repairs)
    this.mapGridVersion = 0; // bumps whenever the grid's cells change
    this._clearSeries();
    // Pose of the autonomy's map frame in the world frame of the scene, {x, y, yaw}.
    // The map frame is the robot's start pose, so it is taken once per Reset from the
    // first true base pose and estimate that share a sim time. Null until then.
    this.mapToWorld = null;
    this.alignmentSource = null; // 'live', 'kept' (this tab, before a reload) or 'fit'
  }

  // Captures mapToWorld = truth * estimate^-1 when the two poses are of the same instant.
  alignMap(truth) {
    if (this.mapToWorld || !truth || !this.state || !this.state.estimated_pose || !this.poses) return;
    if (Math.abs((this.poses.simTime || 0) - (this.state.sim_time || 0)) > 0.06) return;
    const e = this.state.estimated_pose;
    const yaw = truth.yaw - (e.yaw || 0);
    const c = Math.cos(yaw), s = Math.sin(yaw);
    this.mapToWorld = {
      x: truth.x - (c * (e.x || 0) - s * (e.y || 0)),
      y: truth.y - (s * (e.x || 0) + c * (e.y || 0)),
      yaw,
    };
    this.alignmentSource = 'live';
    this._saveAlignment();
  }

  // Keeps this world's alignment for a reload of the tab: keyed by the reset count and
  // the first true sample of the world, so another world or server never reuses it.
  _saveAlignment() {
    const first = this.truthTrajectory[0];
    if (!this.mapToWorld || !first || !this.scene) return;
    try {
      sessionStorage.setItem(ALIGN_KEY, JSON.stringify({ resetCount: this.scene.resetCount, first, T: this.mapToWorld }));
    } catch (_) { /* storage disabled */ }
  }

  _loadAlignment(resetCount, first) {
    try {
      const v = JSON.parse(sessionStorage.getItem(ALIGN_KEY) || 'null');
      if (!v || v.resetCount !== resetCount || !first || !v.first) return null;
      // The robot rests at the start, so the first samples of one world agree closely.
      if (Math.abs(v.first[0] - first[0]) > 1.0 || Math.hypot(v.first[1] - first[1], v.first[2] - first[2]) > 0.02) return null;
      const T = v.T;
      return T && [T.x, T.y, T.yaw].every(Number.isFinite) ? T : null;
    } catch (_) {
      return null;
    }
  }

  // The truth [x, y] at sim time t, linear between the samples around t, or null.
  static _truthAt(truth, t, from) {
    let i = from;
    while (i < truth.length && truth[i][0] < t) i++;
    if (i >= truth.length) return null;
    if (i === 0 || truth[i][0] === t) return truth[i][0] === t ? { i, p: [truth[i][1], truth[i][2]] } : null;
    const a = truth[i - 1], b = truth[i];
    if (b[0] - a[0] > MAX_TRUTH_GAP) return null;
    const u = (t - a[0]) / (b[0] - a[0]);
    return { i: i - 1, p: [a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])] };
  }

  // Pairs of (estimate, interpolated truth) at the estimate's samples.
  _pairs(maxSpan = Infinity) {
    const out = [];
    let from = 0, span = 0, prev = null;
    for (const [t, x, y] of this.trajectory) {
      const hit = Store._truthAt(this.truthTrajectory, t, from);
      if (!hit) continue;
      from = hit.i;
      if (prev) span += Math.hypot(x - prev[0], y - prev[1]);
      prev = [x, y];
      out.push({ t, e: [x, y], w: hit.p });
      if (span > maxSpan) break;
    }
    return out;
  }

  // Least-squares rigid transform map -> world of the first FIT_SPAN m (2D Kabsch), or
  // null while the path is too short to fix the rotation.
  _fitAlignment() {
    const P = this._pairs(FIT_SPAN);
    if (P.length < 3) return null;
    let ex = 0, ey = 0, wx = 0, wy = 0;
    for (const q of P) { ex += q.e[0]; ey += q.e[1]; wx += q.w[0]; wy += q.w[1]; }
    ex /= P.length; ey /= P.length; wx /= P.length; wy /= P.length;
    let sxx = 0, sxy = 0, spread = 0;
    for (const q of P) {
      const ax = q.e[0] - ex, ay = q.e[1] - ey, bx = q.w[0] - wx, by = q.w[1] - wy;
      sxx += ax * bx + ay * by; // cos part
      sxy += ax * by - ay * bx; // sin part
      spread += ax * ax + ay * ay;
    }
    if (spread / P.length < 0.01) return null; // the robot had not moved 10 cm yet
    const yaw = Math.atan2(sxy, sxx);
    const c = Math.cos(yaw), s = Math.sin(yaw);
    return { x: wx - (c * ex - s * ey), y: wy - (s * ex + c * ey), yaw };
  }

  // Rebuilds the pose-error series from the two trajectories (see the top of the file).
  _rebuildPoseError() {
    this.poseError = [];
    if (!this.mapToWorld) return;
    for (const q of this._pairs()) {
      const e = this.mapPoseToWorld({ x: q.e[0], y: q.e[1], yaw: 0 });
      this.poseError.push([q.t, Math.hypot(e.x - q.w[0], e.y - q.w[1])]);
    }
  }

  // A map-frame pose {x, y, yaw} in the world frame (identity before alignment).
  mapPoseToWorld(p) {
    const T = this.mapToWorld;
    if (!T || !p) return p;
    const c = Math.cos(T.yaw), s = Math.sin(T.yaw);
    return { x: T.x + c * p.x - s * p.y, y: T.y + s * p.x + c * p.y, yaw: (p.yaw || 0) + T.yaw };
  }

  _clearSeries() {
    this.trajectory = []; // [t, x, y] of the estimate, map frame
    this.truthTrajectory = []; // [t, x, y] of the base body, world frame
    this.coverage = []; // [t, m^2 known free]
    this.ticks = []; // [t, ms]
    this.poseError = []; // [t, m] estimate vs truth, once aligned
  }

  static _push(series, sample, max = 20000) {
    series.push(sample);
    if (series.length > max) series.splice(0, series.length - max);
  }

  static _triples(flat, stride) {
    const out = [];
    for (let i = 0; i + stride <= flat.length; i += stride) out.push(Array.from(flat.slice(i, i + stride)));
    return out;
  }

  // The history frame: series since the last Reset and the recent missions.
  setHistory(h) {
    const rc = toNum(h.reset_count);
    if (this.scene && this.scene.resetCount !== rc) return; // of another world
    this.trajectory = Store._triples(h.trajectory || [], 3);
    this.truthTrajectory = Store._triples(h.truth_trajectory || [], 3);
    this.coverage = Store._triples(h.coverage || [], 2);
    this.ticks = Store._triples(h.tick_ms || [], 2);
    if (!this.mapToWorld) {
      const kept = this._loadAlignment(rc, this.truthTrajectory[0]);
      const T = kept || this._fitAlignment();
      if (T) {
        this.mapToWorld = T;
        this.alignmentSource = kept ? 'kept' : 'fit';
      }
    }
    this._rebuildPoseError();
    for (const m of h.missions || []) if (!this.missions.has(m.id)) this.missions.set(m.id, m);
  }

  setMission(m) {
    this.mission = m;
    this.missions.set(m.id, m);
    if (this.missions.size > 50) this.missions.delete(this.missions.keys().next().value);
  }

  // Past and current missions, newest first (by numeric id when ids are numbers).
  missionList() {
    const list = Array.from(this.missions.values());
    const key = (m) => { const n = Number(String(m.id).replace(/\D+/g, '')); return Number.isFinite(n) ? n : 0; };
    list.sort((a, b) => key(b) - key(a) || (b.created_sim_time || 0) - (a.created_sim_time || 0));
    return list;
  }

  onState(st) {
    this.state = st;
    const t = st.sim_time || 0;
    const p = st.estimated_pose;
    if (p) {
      const last = this.trajectory[this.trajectory.length - 1];
      if (!last || t < last[0] || Math.hypot((p.x || 0) - last[1], (p.y || 0) - last[2]) >= 0.03 || t - last[0] >= 1) {
        Store._push(this.trajectory, [t, p.x || 0, p.y || 0]);
      }
    }
    const lastTick = this.ticks[this.ticks.length - 1];
    if (!lastTick || lastTick[0] !== t) Store._push(this.ticks, [t, st.autonomy_tick_ms || 0], 4000);
  }

  // A full map frame: the grid's cells are copied so tile frames can be merged into them.
  setMap(m) {
    const g = m.grid || {};
    const data = new Uint8Array(g.data ? g.data.length : 0);
    if (g.data) data.set(g.data);
    this.map = { ...m, grid: { ...g, data } };
    this.mapGridVersion += 1;
    this._noteCoverage();
  }

  // A tile frame: applies when this page has its base version, else waits for a full one.
  applyMapUpdate(u) {
    const snap = u.snapshot || {};
    const g = snap.grid || {};
    const m = this.map;
    if (!m || toNum(m.version) !== toNum(u.base_version) || m.grid.width !== g.width || m.grid.height !== g.height) {
      this.mapMisses += 1;
      return false;
    }
    const data = m.grid.data;
    const W = g.width;
    for (const t of u.tiles || []) {
      const td = t.data || new Uint8Array(0);
      for (let r = 0; r < t.height; r++) {
        const src = td.subarray(r * t.width, (r + 1) * t.width);
        data.set(src, (t.y + r) * W + t.x);
      }
    }
    this.map = { ...snap, grid: { ...g, data } };
    this.mapUpdates += 1;
    this.mapGridVersion += 1;
    this._noteCoverage();
    return true;
  }

  _noteCoverage() {
    const g = this.map.grid;
    let free = 0;
    const d = g.data;
    for (let i = 0; i < d.length; i++) if (d[i] < 50) free++; // 0..49 free; -1 is 255
    const area = free * (g.resolution || 0) * (g.resolution || 0);
    this.freeArea = area;
    const t = this.map.sim_time || 0;
    const last = this.coverage[this.coverage.length - 1];
    if (!last || last[0] !== t) Store._push(this.coverage, [t, area], 8000);
  }

  // True base pose (world) at the poses' sim time, or null.
  truthPose() {
    if (this.baseBody < 0) return null;
    const b = this.bodyPose(this.baseBody);
    if (!b) return null;
    const [w, x, y, z] = b.q;
    return { x: b.p[0], y: b.p[1], yaw: Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) };
  }

  setScene(scene) {
    const geoms = (scene.geoms || []).map((g) => {
      const size = g.size ? [g.size.x || 0, g.size.y || 0, g.size.z || 0] : [0, 0, 0];
      const lpp = g.local_pose && g.local_pose.position;
      const lpq = g.local_pose && g.local_pose.orientation;
      const lp = lpp ? [lpp.x || 0, lpp.y || 0, lpp.z || 0] : [0, 0, 0];
      const lq = lpq ? normQuat([lpq.w || 0, lpq.x || 0, lpq.y || 0, lpq.z || 0]) : [1, 0, 0, 0];
      const rgba = g.rgba && g.rgba.length >= 3 ? Array.from(g.rgba) : [0.5, 0.5, 0.5, 1];
      if (rgba.length < 4) rgba.push(1);
      // Invisible geoms (alpha 0: collision volumes drawn by other geoms) are not drawn.
      const samples = rgba[3] < 0.05 ? null : geomSamples(g.type, size);
      return { type: g.type, body: g.body || 0, size, lp, lq, rgba, name: g.name || '', samples };
    });
    const names = Array.from(scene.body_names || []);
    const resetCount = toNum(scene.reset_count);
    const newWorld = !this.scene || this.scene.resetCount !== resetCount;
    this.scene = { resetCount, bodyNames: names, geoms };
    this.baseBody = -1;
    for (const re of BASE_PATTERNS) {
      const i = names.findIndex((n, idx) => idx > 0 && re.test(n));
      if (i >= 0) { this.baseBody = i; break; }
    }
    // Poses of the previous model no longer line up with the new body list.
    if (this.poses && this.poses.count !== names.length) this.poses = null;
    // A new world: a new start pose, so a new map frame; the old map is gone too. (The
    // same scene again, as on a reconnect, keeps both.)
    if (newWorld) {
      this.mapToWorld = null;
      this.map = null;
      this._clearSeries();
    }
  }

  setPoses(p) {
    const pos = p.positions || [], ori = p.orientations || [];
    this.poses = { simTime: p.sim_time, positions: pos, orientations: ori, count: Math.floor(pos.length / 3) };
    const truth = this.truthPose();
    if (!truth) return;
    const t = p.sim_time || 0;
    const last = this.truthTrajectory[this.truthTrajectory.length - 1];
    if (!last || t < last[0] || Math.hypot(truth.x - last[1], truth.y - last[2]) >= 0.03 || t - last[0] >= 1) {
      Store._push(this.truthTrajectory, [t, truth.x, truth.y]);
    }
    // Pose error: the estimate carried into the world against the truth of the same instant.
    const st = this.state;
    if (this.mapToWorld && st && st.estimated_pose && Math.abs((st.sim_time || 0) - t) < 0.03) {
      const e = this.mapPoseToWorld({ x: st.estimated_pose.x || 0, y: st.estimated_pose.y || 0, yaw: 0 });
      const lastErr = this.poseError[this.poseError.length - 1];
      if (!lastErr || t - lastErr[0] >= 0.1 || t < lastErr[0]) {
        Store._push(this.poseError, [t, Math.hypot(e.x - truth.x, e.y - truth.y)], 8000);
      }
    }
  }

  // World pose {p, q} of body i; the world body (0) is the identity even before poses come.
  bodyPose(i) {
    const P = this.poses;
    if (P && P.positions.length >= 3 * (i + 1) && P.orientations.length >= 4 * (i + 1)) {
      const o = P.orientations;
      return {
        p: [P.positions[3 * i], P.positions[3 * i + 1], P.positions[3 * i + 2]],
        q: normQuat([o[4 * i], o[4 * i + 1], o[4 * i + 2], o[4 * i + 3]]),
      };
    }
    if (i === 0) return { p: [0, 0, 0], q: [1, 0, 0, 0] };
    return null;
  }

  addEvent(ev) {
    this.events.push(ev);
    if (this.events.length > 500) this.events.splice(0, this.events.length - 500);
  }
}
