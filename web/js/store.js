// The page's model of the server: the latest frame of every kind, kept as decoded.

import { geomSamples, normQuat } from './geometry.js';
import { toNum } from './schema.js';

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
    // Pose of the autonomy's map frame in the world frame of the scene, {x, y, yaw}.
    // The map frame is the robot's start pose, so it is taken once per Reset from the
    // first true base pose and estimate that share a sim time. Null until then.
    this.mapToWorld = null;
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
  }

  // A map-frame pose {x, y, yaw} in the world frame (identity before alignment).
  mapPoseToWorld(p) {
    const T = this.mapToWorld;
    if (!T || !p) return p;
    const c = Math.cos(T.yaw), s = Math.sin(T.yaw);
    return { x: T.x + c * p.x - s * p.y, y: T.y + s * p.x + c * p.y, yaw: (p.yaw || 0) + T.yaw };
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
    }
  }

  setPoses(p) {
    const pos = p.positions || [], ori = p.orientations || [];
    this.poses = { simTime: p.sim_time, positions: pos, orientations: ori, count: Math.floor(pos.length / 3) };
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
    if (this.events.length > 200) this.events.splice(0, this.events.length - 200);
  }
}
