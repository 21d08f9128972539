// Top-down 2D view on a canvas: the scene's geoms at their body poses, the occupancy
// grid and its inflation zone (nearest-neighbour, sharp at any zoom), the planned path,
// frontiers, the driven trajectory, tables and objects, the lidar hits, the estimated
// pose with its covariance ellipse and the true pose as a ghost. World frame: x right,
// y up, metres. Mouse: drag pans, wheel zooms about the cursor, double-click fits.

import { GEOM, compose, footprint, quatYaw } from './geometry.js';

// youBot base (DESIGN.md): 0.57 x 0.36 m.
const BASE_LENGTH = 0.57;
const BASE_WIDTH = 0.36;
// The autonomy's costmap radii (server/autonomy/mapping/costmap.h, CostmapOptions
// defaults): the robot centre may not come closer than lethal to an occupied cell, may
// not turn in place within circumscribed, and costs fade out at inflation.
export const INFLATION = { lethal: 0.25, circumscribed: 0.36, inflation: 0.8 };
// 95 % of a 2D Gaussian lies inside 2.447 sigma.
const ELLIPSE_SIGMA = 2.447;
const KIND_COLORS = { EMPTY: '#3fb950', EASY: '#4da3ff', HARD: '#f0883e' };

export const COLORS = {
  background: '#0b0f14',
  grid: 'rgba(140, 160, 190, 0.07)',
  gridMajor: 'rgba(140, 160, 190, 0.14)',
  robot: '#4da3ff',
  robotFill: 'rgba(77, 163, 255, 0.28)',
  estimate: '#f2cc60',
  lidar: '#ff5c5c',
  path: '#3fd0c9',
  frontier: '#d36cff',
  goal: '#3fd0c9',
  trajectory: '#f2cc60',
  truth: '#e6edf3',
  covariance: '#f2cc60',
  table: '#c9d4e3',
  text: '#c9d4e3',
  textDim: '#7d8898',
};

function css(rgba, alphaScale = 1) {
  const r = Math.round(255 * (rgba[0] ?? 0.5));
  const g = Math.round(255 * (rgba[1] ?? 0.5));
  const b = Math.round(255 * (rgba[2] ?? 0.5));
  const a = (rgba[3] ?? 1) * alphaScale;
  return `rgba(${r}, ${g}, ${b}, ${a.toFixed(3)})`;
}

function niceLength(target) {
  const p = Math.pow(10, Math.floor(Math.log10(target)));
  for (const m of [1, 2, 5, 10]) if (m * p >= target) return m * p;
  return 10 * p;
}

export class MapView {
  constructor(canvas, store) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.store = store;
    this.scale = 40; // px per metre (CSS px)
    this.center = [0, 0]; // world point at the canvas centre
    this.follow = false;
    this.poseSource = 'auto'; // 'auto' (estimate once aligned) | 'truth' | 'estimate'
    this.layers = {
      scene: true, map: true, inflation: true, lidar: true, path: true, frontiers: true,
      trajectory: true, tables: true, objects: true, robot: true, covariance: true, truth: true, grid: true,
    };
    this.kindName = (k) => String(k); // set by main.js from the schema
    this.stats = {}; // what the last draw put on each layer, for tests
    this.draws = 0;
    this.robotScreen = null; // CSS px of the drawn robot centre
    this.robotPose = null;
    this.cursorWorld = null;
    this.fitted = false;
    this._pending = false;
    this._mapCanvas = null;
    this._mapVersion = -1;
    this._mapObj = null;
    this._inflCanvas = null;
    this._inflVersion = -1;
    this._installInput();
    new ResizeObserver(() => this.requestDraw()).observe(canvas);
  }

  requestDraw() {
    if (this._pending) return;
    this._pending = true;
    requestAnimationFrame(() => {
      this._pending = false;
      this.draw();
    });
  }

  // World (m) to CSS px.
  toScreen(x, y) {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    return [w / 2 + (x - this.center[0]) * this.scale, h / 2 - (y - this.center[1]) * this.scale];
  }

  toWorld(sx, sy) {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    return [this.center[0] + (sx - w / 2) / this.scale, this.center[1] - (sy - h / 2) / this.scale];
  }

  fitTo(bounds, margin = 0.06) {
    if (!bounds) return;
    const w = this.canvas.clientWidth || 800, h = this.canvas.clientHeight || 600;
    const bw = Math.max(1, bounds.maxX - bounds.minX), bh = Math.max(1, bounds.maxY - bounds.minY);
    this.scale = Math.min(w / bw, h / bh) * (1 - 2 * margin);
    this.center = [(bounds.minX + bounds.maxX) / 2, (bounds.minY + bounds.maxY) / 2];
    this.fitted = true;
    this.requestDraw();
  }

  fitScene() {
    this.fitTo(this.sceneBounds() || this.mapBounds());
  }

  zoomBy(factor, sx, sy) {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (sx === undefined) { sx = w / 2; sy = h / 2; }
    const before = this.toWorld(sx, sy);
    this.scale = Math.min(2000, Math.max(2, this.scale * factor));
    const after = this.toWorld(sx, sy);
    this.center[0] += before[0] - after[0];
    this.center[1] += before[1] - after[1];
    this.requestDraw();
  }

  _installInput() {
    const c = this.canvas;
    let drag = null;
    c.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, cx: this.center[0], cy: this.center[1] };
      c.setPointerCapture(e.pointerId);
      c.classList.add('dragging');
    });
    c.addEventListener('pointermove', (e) => {
      const r = c.getBoundingClientRect();
      this.cursorWorld = this.toWorld(e.clientX - r.left, e.clientY - r.top);
      if (drag) {
        this.center = [drag.cx - (e.clientX - drag.x) / this.scale, drag.cy + (e.clientY - drag.y) / this.scale];
        if (Math.hypot(e.clientX - drag.x, e.clientY - drag.y) > 3) this.follow = false;
      }
      this.requestDraw();
    });
    const end = (e) => {
      drag = null;
      c.classList.remove('dragging');
      try { c.releasePointerCapture(e.pointerId); } catch (_) { /* not captured */ }
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('pointerleave', () => { this.cursorWorld = null; this.requestDraw(); });
    c.addEventListener('wheel', (e) => {
      e.preventDefault();
      const r = c.getBoundingClientRect();
      this.zoomBy(Math.pow(1.0015, -e.deltaY), e.clientX - r.left, e.clientY - r.top);
    }, { passive: false });
    c.addEventListener('dblclick', () => this.fitScene());
  }

  // Bounds of the static scene (geoms on the world body), without planes.
  sceneBounds() {
    const s = this.store.scene;
    if (!s) return null;
    let b = null;
    for (const g of s.geoms) {
      if (!g.samples || g.body !== 0) continue;
      const fp = footprint(g.samples, { p: g.lp, q: g.lq });
      for (const [x, y] of fp.hull) {
        if (!b) b = { minX: x, maxX: x, minY: y, maxY: y };
        b.minX = Math.min(b.minX, x); b.maxX = Math.max(b.maxX, x);
        b.minY = Math.min(b.minY, y); b.maxY = Math.max(b.maxY, y);
      }
    }
    return b;
  }

  mapBounds() {
    const m = this.store.map;
    if (!m || !m.grid || !m.grid.width) return null;
    const g = m.grid, o = g.origin || { x: 0, y: 0, yaw: 0 };
    let b = null;
    for (const [u, v] of [[0, 0], [g.width, 0], [0, g.height], [g.width, g.height]]) {
      const c = Math.cos(o.yaw || 0), s = Math.sin(o.yaw || 0);
      const mx = (o.x || 0) + c * u * g.resolution - s * v * g.resolution;
      const my = (o.y || 0) + s * u * g.resolution + c * v * g.resolution;
      const w = this.store.mapPoseToWorld({ x: mx, y: my, yaw: 0 });
      if (!b) b = { minX: w.x, maxX: w.x, minY: w.y, maxY: w.y };
      b.minX = Math.min(b.minX, w.x); b.maxX = Math.max(b.maxX, w.x);
      b.minY = Math.min(b.minY, w.y); b.maxY = Math.max(b.maxY, w.y);
    }
    return b;
  }

  // The pose the robot is drawn at: the scene's base body (true pose, same frame as the
  // walls) or the autonomy's estimate from RobotState (the map frame).
  currentRobotPose() {
    const st = this.store;
    const truth = st.baseBody >= 0 ? st.bodyPose(st.baseBody) : null;
    const truthPose = truth ? { x: truth.p[0], y: truth.p[1], yaw: quatYaw(truth.q) } : null;
    st.alignMap(truthPose);
    const est = st.state && st.state.estimated_pose;
    // The estimate lives in the map frame; drawn in the scene's world frame.
    const estPose = est ? st.mapPoseToWorld({ x: est.x || 0, y: est.y || 0, yaw: est.yaw || 0 }) : null;
    let primary = null;
    if (this.poseSource === 'estimate') primary = estPose || truthPose;
    else if (this.poseSource === 'truth') primary = truthPose || estPose;
    else primary = (st.mapToWorld && estPose) || truthPose || estPose;
    return { primary, truth: truthPose, estimate: estPose };
  }

  draw() {
    const c = this.canvas, ctx = this.ctx;
    const dpr = window.devicePixelRatio || 1;
    const w = c.clientWidth, h = c.clientHeight;
    if (!w || !h) return;
    if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) {
      c.width = Math.round(w * dpr);
      c.height = Math.round(h * dpr);
    }
    if (!this.fitted && this.store.scene) this.fitScene();
    const poses = this.currentRobotPose();
    if (this.follow && poses.primary) this.center = [poses.primary.x, poses.primary.y];

    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = COLORS.background;
    ctx.fillRect(0, 0, w, h);

    // World transform: CSS px = (w/2 + (x - cx) s, h/2 - (y - cy) s), times dpr.
    const s = this.scale;
    const world = () => ctx.setTransform(dpr * s, 0, 0, -dpr * s,
      dpr * (w / 2 - this.center[0] * s), dpr * (h / 2 + this.center[1] * s));
    const px = 1 / s; // one CSS pixel in metres

    if (this.layers.grid) this._drawGrid(ctx, w, h, dpr);
    world();
    // Map-frame layers (grid, path, frontiers) sit on the world through mapToWorld.
    const T = this.store.mapToWorld;
    const inMapFrame = (fn) => {
      ctx.save();
      if (T) { ctx.translate(T.x, T.y); ctx.rotate(T.yaw); }
      fn();
      ctx.restore();
    };
    this.stats = {};
    if (this.layers.map) inMapFrame(() => this._drawMap(ctx));
    if (this.layers.inflation) inMapFrame(() => this._drawInflation(ctx));
    if (this.layers.scene) this._drawScene(ctx, px);
    if (this.layers.trajectory) inMapFrame(() => this._drawTrail(ctx, this.store.trajectory, COLORS.trajectory, px, 'trajectory'));
    if (this.layers.truth) this._drawTrail(ctx, this.store.truthTrajectory, COLORS.truth, px, 'truthTrajectory', [4 * px, 4 * px]);
    if (this.layers.path || this.layers.frontiers) inMapFrame(() => this._drawPlan(ctx, px));
    if (this.layers.tables || this.layers.objects) inMapFrame(() => this._drawTables(ctx, px));
    if (this.layers.lidar && poses.primary) this._drawLidar(ctx, poses.primary, px);
    this.robotScreen = null;
    this.robotPose = poses.primary;
    if (this.layers.covariance) inMapFrame(() => this._drawCovariance(ctx, px));
    if (this.layers.robot) {
      // The other pose as a ghost: the truth (when ground truth is shown) behind the
      // estimate, or the estimate behind the truth.
      const ghost = poses.primary === poses.truth ? poses.estimate : (this.layers.truth ? poses.truth : null);
      if (ghost && poses.primary && Math.hypot(ghost.x - poses.primary.x, ghost.y - poses.primary.y) > 0.02 ||
          ghost && poses.primary && Math.abs(ghost.yaw - poses.primary.yaw) > 0.03) {
        this._drawRobot(ctx, ghost, px, ghost === poses.truth ? 'truth' : 'estimate');
        this.stats.ghost = ghost === poses.truth ? 'truth' : 'estimate';
      }
      if (poses.primary) {
        this._drawRobot(ctx, poses.primary, px, false);
        const [sx, sy] = this.toScreen(poses.primary.x, poses.primary.y);
        this.robotScreen = { x: sx, y: sy };
      }
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this._drawOverlay(ctx, w, h);
    this.draws += 1;
  }

  _drawGrid(ctx, w, h, dpr) {
    const step = niceLength(40 / this.scale);
    const [x0, y1] = this.toWorld(0, 0);
    const [x1, y0] = this.toWorld(w, h);
    ctx.lineWidth = 1;
    for (const major of [false, true]) {
      const st = major ? step * 5 : step;
      ctx.strokeStyle = major ? COLORS.gridMajor : COLORS.grid;
      ctx.beginPath();
      for (let x = Math.ceil(x0 / st) * st; x <= x1; x += st) {
        const sx = Math.round(this.toScreen(x, 0)[0]) + 0.5;
        ctx.moveTo(sx, 0); ctx.lineTo(sx, h);
      }
      for (let y = Math.ceil(y0 / st) * st; y <= y1; y += st) {
        const sy = Math.round(this.toScreen(0, y)[1]) + 0.5;
        ctx.moveTo(0, sy); ctx.lineTo(w, sy);
      }
      ctx.stroke();
    }
  }

  _mapImage() {
    const m = this.store.map;
    if (!m || !m.grid || !m.grid.width || !m.grid.height) return null;
    if (this._mapObj === m && this._mapCanvas) return this._mapCanvas;
    const g = m.grid;
    const W = g.width, H = g.height, data = g.data || new Uint8Array(0);
    if (!this._mapCanvas || this._mapCanvas.width !== W || this._mapCanvas.height !== H) {
      this._mapCanvas = document.createElement('canvas');
      this._mapCanvas.width = W;
      this._mapCanvas.height = H;
    }
    const mctx = this._mapCanvas.getContext('2d');
    const img = mctx.createImageData(W, H);
    const px = img.data;
    // Image row r shows grid row r: drawn under the y-up world transform, row 0 lands at
    // the origin and rows grow along +y, the OccupancyGrid convention.
    for (let i = 0, n = W * H; i < n; i++) {
      const raw = i < data.length ? data[i] : 255;
      const v = raw > 127 ? raw - 256 : raw;
      const o = i * 4;
      if (v < 0) {
        px[o] = 0; px[o + 1] = 0; px[o + 2] = 0; px[o + 3] = 0;
      } else {
        // free: slate; occupied: near white; in between: blend.
        const t = Math.min(100, v) / 100;
        px[o] = 38 + t * (235 - 38);
        px[o + 1] = 48 + t * (238 - 48);
        px[o + 2] = 62 + t * (242 - 62);
        px[o + 3] = 255;
      }
    }
    mctx.putImageData(img, 0, 0);
    this._mapObj = m;
    return this._mapCanvas;
  }

  // The inflation zone of the grid: a distance transform (3-4 chamfer, in cells) from the
  // occupied cells, painted in bands: lethal, circumscribed, then fading to the radius.
  _inflationImage() {
    const st = this.store, m = st.map;
    if (!m || !m.grid || !m.grid.width || !m.grid.height) return null;
    if (this._inflVersion === st.mapGridVersion && this._inflCanvas) return this._inflCanvas;
    const g = m.grid, W = g.width, H = g.height, data = g.data;
    const res = g.resolution || 0.05;
    const INF = 1e9;
    const d = new Float32Array(W * H);
    for (let i = 0; i < W * H; i++) d[i] = data[i] >= 65 && data[i] <= 100 ? 0 : INF;
    for (let y = 0; y < H; y++) {
      for (let x = 0; x < W; x++) {
        const i = y * W + x;
        let v = d[i];
        if (v === 0) continue;
        if (x > 0) v = Math.min(v, d[i - 1] + 3);
        if (y > 0) {
          v = Math.min(v, d[i - W] + 3);
          if (x > 0) v = Math.min(v, d[i - W - 1] + 4);
          if (x < W - 1) v = Math.min(v, d[i - W + 1] + 4);
        }
        d[i] = v;
      }
    }
    for (let y = H - 1; y >= 0; y--) {
      for (let x = W - 1; x >= 0; x--) {
        const i = y * W + x;
        let v = d[i];
        if (v === 0) continue;
        if (x < W - 1) v = Math.min(v, d[i + 1] + 3);
        if (y < H - 1) {
          v = Math.min(v, d[i + W] + 3);
          if (x < W - 1) v = Math.min(v, d[i + W + 1] + 4);
          if (x > 0) v = Math.min(v, d[i + W - 1] + 4);
        }
        d[i] = v;
      }
    }
    if (!this._inflCanvas || this._inflCanvas.width !== W || this._inflCanvas.height !== H) {
      this._inflCanvas = document.createElement('canvas');
      this._inflCanvas.width = W;
      this._inflCanvas.height = H;
    }
    const ictx = this._inflCanvas.getContext('2d');
    const img = ictx.createImageData(W, H);
    const px = img.data;
    let cells = 0;
    for (let i = 0; i < W * H; i++) {
      if (d[i] === 0 || d[i] >= INF) continue;
      const dist = (d[i] / 3) * res;
      const o = 4 * i;
      if (dist < INFLATION.lethal) { px[o] = 248; px[o + 1] = 81; px[o + 2] = 73; px[o + 3] = 120; }
      else if (dist < INFLATION.circumscribed) { px[o] = 240; px[o + 1] = 136; px[o + 2] = 62; px[o + 3] = 80; }
      else if (dist < INFLATION.inflation) {
        const f = 1 - (dist - INFLATION.circumscribed) / (INFLATION.inflation - INFLATION.circumscribed);
        px[o] = 211; px[o + 1] = 108; px[o + 2] = 255; px[o + 3] = Math.round(10 + 30 * f);
      } else continue;
      cells++;
    }
    ictx.putImageData(img, 0, 0);
    this._inflVersion = st.mapGridVersion;
    this._inflCells = cells;
    return this._inflCanvas;
  }

  // An image of one pixel per grid cell, placed on the grid (map frame), sharp.
  _drawGridImage(ctx, img, alpha) {
    const g = this.store.map.grid, o = g.origin || { x: 0, y: 0, yaw: 0 };
    ctx.save();
    ctx.imageSmoothingEnabled = false;
    ctx.translate(o.x || 0, o.y || 0);
    ctx.rotate(o.yaw || 0);
    ctx.scale(g.resolution, g.resolution);
    ctx.globalAlpha = alpha;
    ctx.drawImage(img, 0, 0);
    ctx.restore();
  }

  _drawInflation(ctx) {
    const img = this._inflationImage();
    if (!img) return;
    this._drawGridImage(ctx, img, 1);
    this.stats.inflationCells = this._inflCells;
  }

  _drawTrail(ctx, series, color, px, key, dash) {
    if (!series || series.length < 2) return;
    ctx.save();
    ctx.strokeStyle = color;
    ctx.globalAlpha = 0.75;
    ctx.lineWidth = 1.5 * px;
    ctx.lineJoin = 'round';
    if (dash) ctx.setLineDash(dash);
    ctx.beginPath();
    ctx.moveTo(series[0][1], series[0][2]);
    for (let i = 1; i < series.length; i++) ctx.lineTo(series[i][1], series[i][2]);
    ctx.stroke();
    ctx.restore();
    this.stats[key] = series.length;
  }

  // Tables the autonomy knows (the map's, else the last identification's), with kind
  // labels, and the objects it saw on them. Map frame.
  _drawTables(ctx, px) {
    const m = this.store.map;
    let tables = m && m.tables && m.tables.length ? m.tables : null;
    if (!tables) {
      for (const mission of this.store.missionList()) {
        const r = mission.identify_tables;
        if (r && r.tables && r.tables.length) { tables = r.tables; break; }
      }
    }
    if (!tables) return;
    let objects = 0;
    for (const t of tables) {
      const kind = this.kindName(t.kind || 0);
      const color = KIND_COLORS[kind] || COLORS.table;
      if (this.layers.tables) {
        ctx.beginPath();
        ctx.arc(t.x || 0, t.y || 0, t.radius || 0.4, 0, 2 * Math.PI);
        ctx.lineWidth = 2 * px;
        ctx.strokeStyle = color;
        ctx.globalAlpha = 0.9;
        ctx.stroke();
        ctx.globalAlpha = 0.12;
        ctx.fillStyle = color;
        ctx.fill();
        ctx.globalAlpha = 1;
        // Label upright on screen: undo the y flip locally.
        ctx.save();
        ctx.translate((t.x || 0), (t.y || 0) + (t.radius || 0.4) + 6 * px);
        ctx.scale(px, -px);
        ctx.fillStyle = color;
        ctx.font = '600 12px system-ui, sans-serif';
        ctx.textAlign = 'center';
        const conf = t.confidence ? ` ${(100 * t.confidence).toFixed(0)}%` : '';
        ctx.fillText(`${kind === 'TABLE_KIND_UNSPECIFIED' ? 'table' : kind}${conf}`, 0, 0);
        ctx.restore();
      }
      if (this.layers.objects) {
        for (const o of t.objects || []) {
          const sz = o.size || { x: 0.05, y: 0.05 };
          ctx.save();
          ctx.translate(o.x || 0, o.y || 0);
          ctx.rotate(o.yaw || 0);
          ctx.fillStyle = '#ffd166';
          ctx.strokeStyle = '#0b0f14';
          ctx.lineWidth = px;
          const sx = Math.max(sz.x || 0.05, 3 * px), sy = Math.max(sz.y || 0.05, 3 * px);
          if (o.shape === 2) { // CYLINDER
            ctx.beginPath();
            ctx.arc(0, 0, sx / 2, 0, 2 * Math.PI);
            ctx.fill(); ctx.stroke();
          } else {
            ctx.fillRect(-sx / 2, -sy / 2, sx, sy);
            ctx.strokeRect(-sx / 2, -sy / 2, sx, sy);
          }
          ctx.restore();
          objects++;
        }
      }
    }
    this.stats.tables = tables.length;
    this.stats.objects = objects;
  }

  // The estimate's 95 % position ellipse and its heading spread (2 sigma). Map frame.
  _drawCovariance(ctx, px) {
    const st = this.store.state;
    if (!st || !st.estimated_pose || !st.pose_covariance || st.pose_covariance.length < 9) return;
    const c = st.pose_covariance;
    const a = c[0], b = c[1], d = c[4];
    const mid = (a + d) / 2, rad = Math.sqrt(((a - d) / 2) ** 2 + b * b);
    const l1 = Math.max(0, mid + rad), l2 = Math.max(0, mid - rad);
    const ang = 0.5 * Math.atan2(2 * b, a - d);
    const r1 = ELLIPSE_SIGMA * Math.sqrt(l1), r2 = ELLIPSE_SIGMA * Math.sqrt(l2);
    const p = st.estimated_pose;
    this.stats.ellipse = { major: r1, minor: r2 };
    ctx.save();
    ctx.translate(p.x || 0, p.y || 0);
    ctx.strokeStyle = COLORS.covariance;
    ctx.fillStyle = COLORS.covariance;
    ctx.lineWidth = 1.5 * px;
    if (r1 > 0.002) {
      ctx.save();
      ctx.rotate(ang);
      ctx.beginPath();
      ctx.ellipse(0, 0, Math.max(r1, px), Math.max(r2, px), 0, 0, 2 * Math.PI);
      ctx.globalAlpha = 0.15;
      ctx.fill();
      ctx.globalAlpha = 0.9;
      ctx.stroke();
      ctx.restore();
    }
    const sy = Math.sqrt(Math.max(0, c[8]));
    if (sy > 0.005) {
      const spread = Math.min(Math.PI, 2 * sy), len = 0.6;
      ctx.globalAlpha = 0.2;
      ctx.beginPath();
      ctx.moveTo(0, 0);
      ctx.arc(0, 0, len, (p.yaw || 0) - spread, (p.yaw || 0) + spread);
      ctx.closePath();
      ctx.fill();
    }
    ctx.restore();
  }

  _drawMap(ctx) {
    const img = this._mapImage();
    if (img) this._drawGridImage(ctx, img, 0.9);
  }

  _drawScene(ctx, px) {
    const st = this.store;
    if (!st.scene) return;
    const items = [];
    for (const g of st.scene.geoms) {
      if (!g.samples) continue;
      const bp = st.bodyPose(g.body);
      if (!bp) continue;
      const pose = compose(bp.p, bp.q, g.lp, g.lq);
      const fp = footprint(g.samples, pose);
      if (fp.hull.length < 3) continue;
      items.push({ g, fp });
    }
    items.sort((a, b) => a.fp.top - b.fp.top);
    const mapOn = this.layers.map && st.map;
    ctx.lineJoin = 'round';
    for (const { g, fp } of items) {
      ctx.beginPath();
      ctx.moveTo(fp.hull[0][0], fp.hull[0][1]);
      for (let i = 1; i < fp.hull.length; i++) ctx.lineTo(fp.hull[i][0], fp.hull[i][1]);
      ctx.closePath();
      // Under a live map the scene is a faint reference, so the map stays readable.
      ctx.fillStyle = css(g.rgba, mapOn ? 0.35 : 0.9);
      ctx.fill();
      ctx.lineWidth = px;
      ctx.strokeStyle = 'rgba(0, 0, 0, 0.45)';
      ctx.stroke();
    }
  }

  _drawPlan(ctx, px) {
    const m = this.store.map;
    if (!m) return;
    if (this.layers.frontiers && m.frontiers) {
      ctx.fillStyle = COLORS.frontier;
      ctx.globalAlpha = 0.8;
      for (const f of m.frontiers) {
        if (!f.centroid) continue;
        const r = Math.max(4 * px, Math.min(0.3, 0.02 * Math.sqrt(f.size || 1)));
        ctx.beginPath();
        ctx.arc(f.centroid.x, f.centroid.y, r, 0, 2 * Math.PI);
        ctx.fill();
      }
      ctx.globalAlpha = 1;
    }
    if (this.layers.path && m.path && m.path.length > 1) {
      ctx.strokeStyle = COLORS.path;
      ctx.lineWidth = 2.5 * px;
      ctx.lineJoin = 'round';
      ctx.beginPath();
      ctx.moveTo(m.path[0].x, m.path[0].y);
      for (let i = 1; i < m.path.length; i++) ctx.lineTo(m.path[i].x, m.path[i].y);
      ctx.stroke();
    }
    if (this.layers.path && m.goal_valid && m.goal) {
      const r = 7 * px;
      ctx.strokeStyle = COLORS.goal;
      ctx.lineWidth = 2 * px;
      ctx.beginPath();
      ctx.moveTo(m.goal.x - r, m.goal.y - r); ctx.lineTo(m.goal.x + r, m.goal.y + r);
      ctx.moveTo(m.goal.x - r, m.goal.y + r); ctx.lineTo(m.goal.x + r, m.goal.y - r);
      ctx.stroke();
    }
  }

  _drawLidar(ctx, pose, px) {
    const st = this.store.state;
    const scan = st && st.scan;
    if (!scan || !scan.ranges || !scan.ranges.length) return;
    const mount = scan.mount || { x: 0, y: 0, yaw: 0 };
    const c = Math.cos(pose.yaw), s = Math.sin(pose.yaw);
    const lx = pose.x + c * (mount.x || 0) - s * (mount.y || 0);
    const ly = pose.y + s * (mount.x || 0) + c * (mount.y || 0);
    const base = pose.yaw + (mount.yaw || 0);
    const max = scan.range_max || 5;
    const d = 2.5 * px;
    ctx.fillStyle = COLORS.lidar;
    const n = scan.ranges.length;
    let hits = 0;
    for (let i = 0; i < n; i++) {
      const r = scan.ranges[i];
      if (!(r > 0) || r >= max) continue;
      const a = base + scan.angle_min + i * scan.angle_increment;
      ctx.fillRect(lx + r * Math.cos(a) - d / 2, ly + r * Math.sin(a) - d / 2, d, d);
      hits++;
    }
    this.lidarHits = hits;
  }

  // ghost: false (the drawn robot), 'estimate' (dashed yellow) or 'truth' (dashed white).
  _drawRobot(ctx, pose, px, ghost) {
    ctx.save();
    ctx.translate(pose.x, pose.y);
    ctx.rotate(pose.yaw);
    const L = BASE_LENGTH, W = BASE_WIDTH;
    ctx.lineWidth = 2 * px;
    const ghostColor = ghost === 'truth' ? COLORS.truth : COLORS.estimate;
    if (ghost) {
      ctx.setLineDash([5 * px, 4 * px]);
      ctx.strokeStyle = ghostColor;
      ctx.strokeRect(-L / 2, -W / 2, L, W);
      ctx.setLineDash([]);
    } else {
      ctx.fillStyle = COLORS.robotFill;
      ctx.fillRect(-L / 2, -W / 2, L, W);
      ctx.strokeStyle = COLORS.robot;
      ctx.strokeRect(-L / 2, -W / 2, L, W);
    }
    // Heading: a solid arrow from the centre to the front, never thinner than a few px.
    const tip = L / 2 + Math.max(0.06, 10 * px);
    const half = Math.max(0.09, 7 * px);
    ctx.fillStyle = ghost ? ghostColor : COLORS.robot;
    ctx.beginPath();
    ctx.moveTo(tip, 0);
    ctx.lineTo(tip - Math.max(0.2, 16 * px), half);
    ctx.lineTo(tip - Math.max(0.2, 16 * px), -half);
    ctx.closePath();
    ctx.fill();
    if (!ghost) {
      ctx.beginPath();
      ctx.arc(0, 0, Math.max(0.05, 4 * px), 0, 2 * Math.PI);
      ctx.fill();
    }
    ctx.restore();
  }

  _drawOverlay(ctx, w, h) {
    // Scale bar, bottom left: a round length near 120 px.
    const len = niceLength(120 / this.scale);
    const barPx = len * this.scale;
    const x0 = 18, y0 = h - 22;
    ctx.fillStyle = 'rgba(11, 15, 20, 0.7)';
    ctx.fillRect(x0 - 8, y0 - 22, barPx + 16 + 60, 34);
    ctx.strokeStyle = COLORS.text;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x0, y0 - 6); ctx.lineTo(x0, y0); ctx.lineTo(x0 + barPx, y0); ctx.lineTo(x0 + barPx, y0 - 6);
    ctx.stroke();
    ctx.fillStyle = COLORS.text;
    ctx.font = '12px ui-monospace, SFMono-Regular, Menlo, Consolas, monospace';
    ctx.textBaseline = 'bottom';
    const label = len >= 1 ? `${len} m` : `${Math.round(len * 100)} cm`;
    ctx.fillText(label, x0 + barPx + 8, y0 + 4);
    this.scaleBar = { metres: len, pixels: barPx };

    if (this.cursorWorld) {
      const t = `x ${this.cursorWorld[0].toFixed(2)}  y ${this.cursorWorld[1].toFixed(2)}`;
      ctx.fillStyle = COLORS.textDim;
      ctx.textAlign = 'right';
      ctx.fillText(t, w - 14, h - 12);
      ctx.textAlign = 'left';
    }
    if (!this.store.scene && !this.store.map) {
      ctx.fillStyle = COLORS.textDim;
      ctx.font = '15px system-ui, sans-serif';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      ctx.fillText('waiting for the scene…', w / 2, h / 2);
      ctx.textAlign = 'left';
    }
  }
}
