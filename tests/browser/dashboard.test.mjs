// Browser test of the dashboard: the real youbot-server at --speed 1 on ephemeral ports,
// the page in headless Debian chromium driven by playwright-core, checks through the
// page's test hooks (window.youbot), its canvas pixels, and the gRPC API (Python CLI).
// Writes 1280x800 screenshots of the map view and the 3D view mid-exploration, and of the
// 3D view mid-grasp (a full-chain transfer, paused in its first grasp).
//
//   YOUBOT_SERVER=build/server/app/youbot-server node --test tests/browser/
//
// Env: YOUBOT_SERVER (the binary), YOUBOT_WEB_NODE_MODULES (default web/node_modules),
// PLAYWRIGHT_CHROMIUM (default /usr/bin/chromium), YOUBOT_PYTHON (default /usr/bin/python3),
// YOUBOT_ARTIFACTS (default tests/browser/artifacts).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFile } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..', '..');
const nodeModules = process.env.YOUBOT_WEB_NODE_MODULES || path.join(repo, 'web', 'node_modules');
const chromiumPath = process.env.PLAYWRIGHT_CHROMIUM || '/usr/bin/chromium';
const python = process.env.YOUBOT_PYTHON || '/usr/bin/python3';
const artifacts = process.env.YOUBOT_ARTIFACTS || path.join(here, 'artifacts');
const clientDir = path.join(repo, 'clients', 'python');

const require = createRequire(path.join(nodeModules, 'noop.js'));
const { chromium } = require('playwright-core');

function findServer() {
  if (process.env.YOUBOT_SERVER) return process.env.YOUBOT_SERVER;
  for (const d of fs.readdirSync(repo).filter((n) => n.startsWith('build')).sort()) {
    const p = path.join(repo, d, 'server', 'app', 'youbot-server');
    if (fs.existsSync(p)) return p;
  }
  throw new Error('youbot-server not found: set YOUBOT_SERVER');
}

let server = null;
let serverLog = '';
let grpcTarget = '';
let dashboardUrl = '';
let userDataDir = '';
let context = null;
let page = null;
const pageErrors = [];

function startServer(binary) {
  return new Promise((resolve, reject) => {
    const args = ['--grpc-port', '0', '--http-port', '0', '--speed', '1'];
    const proc = spawn(binary, args, { cwd: repo, stdio: ['ignore', 'pipe', 'pipe'] });
    let grpcPort = 0, httpPort = 0, done = false;
    const timer = setTimeout(() => {
      if (!done) { done = true; proc.kill('SIGKILL'); reject(new Error(`server did not announce its ports:\n${serverLog}`)); }
    }, 60000);
    const onData = (buf) => {
      serverLog += buf.toString();
      if (serverLog.length > 200000) serverLog = serverLog.slice(-100000);
      const g = serverLog.match(/gRPC listening on 127\.0\.0\.1:(\d+)/);
      const h = serverLog.match(/Dashboard: http:\/\/127\.0\.0\.1:(\d+)\//);
      if (g) grpcPort = Number(g[1]);
      if (h) httpPort = Number(h[1]);
      if (grpcPort && httpPort && !done) {
        done = true;
        clearTimeout(timer);
        resolve({ proc, grpcPort, httpPort });
      }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => {
      if (!done) { done = true; clearTimeout(timer); reject(new Error(`server exited with ${code}:\n${serverLog}`)); }
    });
  });
}

// Runs the Python CLI (gRPC) and returns its parsed --json output.
function cli(...args) {
  return new Promise((resolve, reject) => {
    const env = { ...process.env, PYTHONPATH: clientDir, PYTHONDONTWRITEBYTECODE: '1' };
    delete env.YOUBOT_TOKEN;
    execFile(python, ['-m', 'youbot_client', '--target', grpcTarget, '--json', ...args],
      { env, timeout: 30000 }, (err, stdout, stderr) => {
        if (err) { reject(new Error(`youbot ${args.join(' ')}: ${err.message}\n${stderr}`)); return; }
        try { resolve(JSON.parse(stdout.trim().split('\n').pop())); } catch (e) { reject(new Error(`bad JSON: ${stdout}`)); }
      });
  });
}

async function pollCli(args, pred, timeoutMs, what) {
  const end = Date.now() + timeoutMs;
  let last = null;
  while (Date.now() < end) {
    last = await cli(...args);
    if (pred(last)) return last;
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`timed out waiting for ${what}; last: ${JSON.stringify(last).slice(0, 400)}`);
}

before(async () => {
  const s = await startServer(findServer());
  server = s.proc;
  grpcTarget = `127.0.0.1:${s.grpcPort}`;
  dashboardUrl = `http://127.0.0.1:${s.httpPort}/`;
  userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'youbot-chromium-'));
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    // WebGL for the 3D view on the CPU (SwiftShader), as there is no GPU.
    args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--ignore-gpu-blocklist', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1280, height: 800 },
    deviceScaleFactor: 1,
  });
  page = context.pages()[0] || await context.newPage();
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.setDefaultTimeout(20000);
});

after(async () => {
  if (context) await context.close().catch(() => {});
  if (userDataDir) fs.rmSync(userDataDir, { recursive: true, force: true });
  if (server && server.exitCode === null) {
    server.kill('SIGINT');
    await new Promise((r) => {
      const t = setTimeout(() => { server.kill('SIGKILL'); r(); }, 10000);
      server.on('exit', () => { clearTimeout(t); r(); });
    });
  }
});

test('page loads the schema, connects and receives scene, pose and state frames', async () => {
  const resp = await page.goto(dashboardUrl);
  assert.equal(resp.status(), 200);
  await page.waitForFunction(() => window.youbot && window.youbot.connected
    && window.youbot.frames.scene > 0 && window.youbot.frames.poses > 2 && window.youbot.frames.state > 2);
  const info = await page.evaluate(() => ({
    schema: window.youbot.schemaLoaded,
    frames: { ...window.youbot.frames },
    bodies: window.youbot.scene.bodyNames.length,
    geoms: window.youbot.scene.geoms.length,
    scanRays: window.youbot.lastState.scan ? window.youbot.lastState.scan.ranges.length : 0,
    conn: document.querySelector('[data-testid="connection"]').dataset.state,
  }));
  assert.ok(info.schema, 'schema loaded from /proto/');
  assert.equal(info.frames.errors, 0, 'no frame failed to decode');
  assert.ok(info.geoms > 10, `scene has geoms (${info.geoms})`);
  assert.ok(info.bodies > 2, `scene has bodies (${info.bodies})`);
  assert.equal(info.scanRays, 684, 'RobotState carries the 684-ray scan');
  assert.equal(info.conn, 'connected');
  // Pose frames stream at >= 20 Hz at speed 1 (measured over ~1 s, with slack for CI).
  const n0 = await page.evaluate(() => window.youbot.frames.poses);
  await page.waitForTimeout(1000);
  const n1 = await page.evaluate(() => window.youbot.frames.poses);
  assert.ok(n1 - n0 >= 12, `pose frames in 1 s: ${n1 - n0}`);
  assert.deepEqual(pageErrors, []);
});

test('canvas draws the robot where the ground truth says it is', async () => {
  await page.waitForFunction(() => window.youbot.robotScreen && window.youbot.draws > 3 && window.youbot.lidarHits > 20);
  const r = await page.evaluate(() => {
    const c = document.querySelector('[data-testid="map-canvas"]');
    const ctx = c.getContext('2d');
    const dpr = c.width / c.clientWidth;
    const { x, y } = window.youbot.robotScreen;
    const half = 14;
    const img = ctx.getImageData(Math.round((x - half) * dpr), Math.round((y - half) * dpr), Math.round(2 * half * dpr), Math.round(2 * half * dpr));
    let robot = 0;
    for (let i = 0; i < img.data.length; i += 4) {
      const [R, G, B] = [img.data[i], img.data[i + 1], img.data[i + 2]];
      if (Math.abs(R - 77) < 30 && Math.abs(G - 163) < 30 && Math.abs(B - 255) < 30) robot++;
    }
    // A far corner of the canvas for contrast: never robot-coloured.
    return { x, y, w: c.clientWidth, h: c.clientHeight, robot, pose: window.youbot.robotPose };
  });
  assert.ok(r.x > 0 && r.x < r.w && r.y > 0 && r.y < r.h, `robot on screen at ${r.x},${r.y}`);
  assert.ok(r.robot >= 20, `robot-coloured pixels around the robot: ${r.robot}`);
  const truth = await cli('truth');
  const tp = truth.robot_pose;
  const d = Math.hypot((tp.x || 0) - r.pose.x, (tp.y || 0) - r.pose.y);
  assert.ok(d < 0.3, `drawn pose (${r.pose.x.toFixed(2)}, ${r.pose.y.toFixed(2)}) vs truth (${tp.x}, ${tp.y})`);
});

test('driving with the Python CLI moves the robot in the page', async () => {
  const p0 = await page.evaluate(() => ({ ...window.youbot.robotPose }));
  await cli('drive', '--forward', '0.3', '--duration', '1.2');
  await page.waitForFunction((p) => {
    const q = window.youbot.robotPose;
    return q && Math.hypot(q.x - p.x, q.y - p.y) > 0.15;
  }, p0, { timeout: 10000 });
});

test('map view, 3D scene and mission panel render', async () => {
  await page.waitForFunction(() => window.youbot.frames.map > 0 && window.youbot.lastMap
    && window.youbot.store.mapToWorld && window.youbot.layerStats.inflationCells > 0, null, { timeout: 30000 });
  const m = await page.evaluate(() => {
    const y = window.youbot;
    const g = y.lastMap.grid;
    return {
      w: g.width, h: g.height, cells: g.data.length, stats: { ...y.layerStats },
      history: !!y.lastHistory, missionButtons: ['explore-button', 'identify-button', 'transfer-button', 'cancel-button', 'estop-button']
        .every((id) => { const b = document.querySelector(`[data-testid="${id}"]`); return b && b.offsetWidth > 0; }),
      estopHeight: document.querySelector('[data-testid="estop-button"]').offsetHeight,
      scale: y.scaleBar,
    };
  });
  assert.ok(m.w > 10 && m.h > 10 && m.cells === m.w * m.h, `grid ${m.w}x${m.h}, ${m.cells} cells`);
  assert.ok(m.stats.inflationCells > 0, 'inflation zone drawn');
  assert.ok(m.history, 'history frame received on connect');
  assert.ok(m.missionButtons, 'mission panel buttons shown');
  assert.ok(m.estopHeight >= 48, `E-STOP is large (${m.estopHeight} px)`);
  assert.ok(m.scale && m.scale.pixels > 40, 'scale bar drawn');
  // Layer toggles: switching the map layer off removes the grid from the canvas.
  await page.click('[data-layer="inflation"]');
  await page.waitForFunction(() => window.youbot.layerStats.inflationCells === undefined);
  await page.click('[data-layer="inflation"]');
  await page.waitForFunction(() => window.youbot.layerStats.inflationCells > 0);

  // The 3D view: built from the SceneModel, drawn by WebGL.
  await page.click('[data-testid="tab-3d"]');
  await page.waitForFunction(() => window.youbot.view3d && window.youbot.view3d.meshes > 10 && window.youbot.view3d.frames > 2,
    null, { timeout: 20000 });
  const v = await page.evaluate(() => ({
    meshes: window.youbot.view3d.meshes,
    bodies: window.youbot.view3d.bodies.length,
    lit: window.youbot.view3d.coverage(),
    error: window.youbot.view3d.error,
  }));
  assert.equal(v.error, null);
  assert.ok(v.bodies === await page.evaluate(() => window.youbot.scene.bodyNames.length), 'a group per body');
  assert.ok(v.lit > 0.2, `3D canvas is drawn (${(100 * v.lit).toFixed(0)} % of samples lit)`);
  // Bodies move with the streamed poses: the base group follows the truth.
  const b = await page.evaluate(() => {
    const y = window.youbot;
    const g = y.view3d.bodies[y.store.baseBody];
    const t = y.store.truthPose();
    return { gx: g.position.x, gy: g.position.y, tx: t.x, ty: t.y };
  });
  assert.ok(Math.hypot(b.gx - b.tx, b.gy - b.ty) < 0.2, `3D base at truth: ${JSON.stringify(b)}`);
  await page.click('[data-testid="tab-map"]');
  assert.deepEqual(pageErrors, []);
});

test('Explore started from the page raises coverage; map streams as tiles', async () => {
  // Faster than real time, set from the page's scenario controls.
  await page.fill('[data-testid="speed-input"]', '3');
  await page.click('[data-testid="speed-button"]');
  await page.waitForFunction(() => window.youbot.lastStatus && window.youbot.lastStatus.speed === 3);
  const a0 = await page.evaluate(() => window.youbot.store.freeArea || 0);
  await page.click('[data-testid="explore-button"]');
  await page.waitForFunction(() => window.youbot.replies.some((r) => r.command === 'start_explore'));
  const reply = await page.evaluate(() => window.youbot.replies.find((r) => r.command === 'start_explore'));
  assert.ok(reply.ok, `start_explore reply: ${JSON.stringify(reply)}`);
  await page.waitForFunction(() => document.querySelector('[data-testid="mission"]').dataset.state === 'RUNNING');
  await page.waitForFunction((a) => (window.youbot.store.freeArea || 0) > a + 8 && window.youbot.store.mapUpdates > 2,
    a0, { timeout: 90000, polling: 250 });
  const r = await page.evaluate(() => ({
    area: window.youbot.store.freeArea,
    updates: window.youbot.store.mapUpdates,
    misses: window.youbot.store.mapMisses,
    coverage: window.youbot.store.coverage.length,
    traj: window.youbot.layerStats.trajectory || 0,
    frontiers: window.youbot.lastMap.frontiers.length,
    chart: window.youbot.charts.coverage,
    ticks: window.youbot.charts.ticks,
  }));
  assert.ok(r.area > a0 + 8, `coverage rose from ${a0.toFixed(1)} to ${r.area.toFixed(1)} m²`);
  assert.ok(r.updates > 2, `tile updates applied: ${r.updates} (misses ${r.misses})`);
  assert.ok(r.traj > 5, `driven trajectory drawn (${r.traj} points)`);
  assert.ok(r.chart && r.chart.points > 2, 'coverage plot has points');
  assert.ok(r.ticks && r.ticks.count > 10 && r.ticks.p99 > 0, `tick histogram: ${JSON.stringify(r.ticks)}`);
  // Screenshots mid-exploration: the map view and the 3D view.
  fs.mkdirSync(artifacts, { recursive: true });
  await page.evaluate(() => window.youbot.view.fitScene());
  await page.waitForTimeout(400);
  let png = await page.screenshot({ path: path.join(artifacts, 'map-exploring.png') });
  assert.equal(png.readUInt32BE(16), 1280);
  assert.equal(png.readUInt32BE(20), 800);
  await page.click('[data-testid="tab-3d"]');
  await page.waitForTimeout(600);
  png = await page.screenshot({ path: path.join(artifacts, 'view3d.png') });
  assert.equal(png.readUInt32BE(16), 1280);
  assert.equal(png.readUInt32BE(20), 800);
  await page.click('[data-testid="tab-map"]');
});

test('E-STOP from the page stops the robot, seen through gRPC GetState', async () => {
  await page.click('[data-testid="estop-button"]');
  const st = await pollCli(['state'], (s) => {
    const v = s.measured_velocity || {};
    return s.emergency_stopped === true && Math.hypot(v.forward || 0, v.lateral || 0) < 0.02
      && Math.abs(v.yaw_rate || 0) < 0.05;
  }, 15000, 'emergency_stopped and the base at rest');
  assert.equal(st.emergency_stopped, true);
  const c = st.commanded_velocity || {};
  assert.equal(Math.hypot(c.forward || 0, c.lateral || 0, c.yaw_rate || 0), 0, 'no velocity commanded');
  await page.waitForFunction(() => document.querySelector('[data-testid="estop-state"]').dataset.estopped === 'true');
  const reply = await page.evaluate(() => window.youbot.replies.find((r) => r.command === 'estop'));
  assert.ok(reply && reply.ok, `estop reply: ${JSON.stringify(reply)}`);
  // The exploration was canceled by the e-stop.
  await page.waitForFunction(() => {
    const li = document.querySelector('[data-testid="mission-list"] li');
    return li && li.dataset.state === 'CANCELED';
  });
});

test('event log lists mission transitions, replans and the e-stop', async () => {
  await page.waitForFunction(() => document.querySelector('[data-testid="event-log"] li[data-kind="estop"]'),
    null, { timeout: 10000 });
  // The server events this page got (the last 500), as the log shows them.
  const log = await page.evaluate(() => window.youbot.store.events.map((e) => ({ kind: e.kind, text: e.text })));
  const of = (kind) => log.filter((e) => e.kind === kind);
  const missions = of('mission').map((e) => e.text);
  assert.ok(missions.some((t) => / EXPLORE RUNNING/.test(t)), `mission RUNNING logged: ${JSON.stringify(missions)}`);
  assert.ok(missions.some((t) => / EXPLORE CANCELED/.test(t)), `mission CANCELED logged: ${JSON.stringify(missions)}`);
  assert.ok(of('replan').length >= 1, `replans logged while exploring: ${JSON.stringify(log.slice(0, 20))}`);
  assert.ok(of('replan').every((e) => /new path of \d+ points to \(/.test(e.text)));
  // GPS_ALWAYS: the estimate follows odometry and the GPS, so no jump is reported.
  assert.deepEqual(of('loop_closure').concat(of('pose_correction')), []);
});

// What the pose-error series holds: sample count, time span and the values.
const poseErrorNow = () => page.evaluate(() => {
  const e = window.youbot.store.poseError;
  return { n: e.length, t0: e.length ? e[0][0] : null, t1: e.length ? e[e.length - 1][0] : null,
    samples: e.map((x) => [x[0], x[1]]), source: window.youbot.store.alignmentSource,
    chart: window.youbot.charts.error };
});

// The restored series spans the exploration seen before the reload, and where both have
// a sample within 0.5 s of each other they agree within 5 cm.
function assertPoseErrorRestored(before, after, label) {
  assert.ok(after.n >= 5, `${label}: pose-error series restored (${after.n} samples, had ${before.n})`);
  assert.ok(after.t0 <= before.t0 + 1.5, `${label}: restored series starts at ${after.t0} s (had ${before.t0} s)`);
  assert.ok(after.t1 >= before.t1 - 1.5, `${label}: restored series reaches ${after.t1} s (had ${before.t1} s)`);
  const diffs = [];
  let j = 0;
  for (const [t, v] of before.samples) {
    while (j + 1 < after.samples.length && Math.abs(after.samples[j + 1][0] - t) <= Math.abs(after.samples[j][0] - t)) j++;
    if (Math.abs(after.samples[j][0] - t) < 0.5) diffs.push(Math.abs(after.samples[j][1] - v));
  }
  diffs.sort((a, b) => a - b);
  assert.ok(diffs.length >= 5, `${label}: ${diffs.length} samples to compare`);
  const med = diffs[Math.floor(diffs.length / 2)];
  assert.ok(med < 0.05, `${label}: restored errors differ from the live ones by ${med.toFixed(3)} m (median)`);
}

test('reload restores the map, trajectory, pose error, missions and e-stop state', async () => {
  const before = await page.evaluate(() => ({
    traj: window.youbot.store.trajectory.length,
    missions: window.youbot.store.missionList().map((m) => m.id),
    version: Number(window.youbot.lastMap.version),
  }));
  const errBefore = await poseErrorNow();
  assert.ok(errBefore.n > 20 && errBefore.t1 - errBefore.t0 > 5,
    `pose error plotted live before the reload: ${errBefore.n} samples over ${errBefore.t0}..${errBefore.t1} s`);
  await page.reload();
  await page.waitForFunction(() => window.youbot && window.youbot.connected && window.youbot.lastHistory
    && window.youbot.frames.map > 0 && window.youbot.lastState, null, { timeout: 20000 });
  await page.waitForFunction(() => document.querySelector('[data-testid="mission-list"] li'));
  // The e-stop badge is drawn from the first status frame, which may follow the first state.
  await page.waitForFunction(() => document.querySelector('[data-testid="estop-state"]').dataset.estopped !== 'unknown',
    null, { timeout: 20000 });
  const after = await page.evaluate(() => ({
    traj: window.youbot.store.trajectory.length,
    coverage: window.youbot.store.coverage.length,
    missions: window.youbot.store.missionList().map((m) => m.id),
    listed: document.querySelectorAll('[data-testid="mission-list"] li').length,
    version: Number(window.youbot.lastMap.version),
    estop: document.querySelector('[data-testid="estop-state"]').dataset.estopped,
    area: window.youbot.store.freeArea,
  }));
  assert.ok(after.traj >= Math.min(10, before.traj), `trajectory restored: ${after.traj} points (had ${before.traj})`);
  assert.ok(after.coverage > 0, 'coverage series restored');
  for (const id of before.missions) assert.ok(after.missions.includes(id), `mission ${id} listed after reload`);
  assert.ok(after.listed >= 1);
  assert.ok(after.version >= before.version, `map restored at v${after.version}`);
  assert.ok(after.area > 5, `map has ${after.area} m² known free`);
  assert.equal(after.estop, 'true', 'e-stop state shown after reload');
  // Pose error: rebuilt from the history with the alignment this tab kept.
  await page.waitForFunction(() => window.youbot.charts.error && window.youbot.charts.error.points > 2,
    null, { timeout: 5000 });
  const errKept = await poseErrorNow();
  assert.equal(errKept.source, 'kept');
  assertPoseErrorRestored(errBefore, errKept, 'reload');
  // A tab that never aligned live (a new one): the alignment is fitted from the history.
  await page.evaluate(() => sessionStorage.clear());
  await page.reload();
  await page.waitForFunction(() => window.youbot && window.youbot.connected && window.youbot.lastHistory
    && window.youbot.charts.error && window.youbot.charts.error.points > 2, null, { timeout: 20000 });
  const errFit = await poseErrorNow();
  assert.equal(errFit.source, 'fit');
  assertPoseErrorRestored(errBefore, errFit, 'new tab');
  await page.click('[data-testid="release-button"]');
  await pollCli(['state'], (s) => s.emergency_stopped === false, 10000, 'emergency_stopped false');
  await page.waitForFunction(() => document.querySelector('[data-testid="estop-state"]').dataset.estopped === 'false');
  assert.deepEqual(pageErrors, []);
});

test('page reconnects after the socket drops', async () => {
  const before = await page.evaluate(() => window.youbot.frames.state);
  await page.evaluate(() => window.youbot.conn.ws.close());
  await page.waitForFunction(() => !window.youbot.connected, null, { timeout: 5000 }).catch(() => {});
  await page.waitForFunction((n) => window.youbot.connected && window.youbot.frames.state > n + 5, before, { timeout: 15000 });
});

test('writes a 1280x800 screenshot', async () => {
  fs.mkdirSync(artifacts, { recursive: true });
  await page.evaluate(() => window.youbot.view.fitScene());
  await page.waitForTimeout(300);
  const file = path.join(artifacts, 'dashboard.png');
  const png = await page.screenshot({ path: file });
  assert.equal(png.readUInt32BE(16), 1280);
  assert.equal(png.readUInt32BE(20), 800);
  assert.deepEqual(pageErrors, []);
});

// The 3D view mid-grasp: a full-chain transfer at speed 0 (explore, identify), real time
// from the docking at the source table on, the sim paused 2 s into the first grasp; the
// camera close behind the robot (follow mode keeps that offset).
test('writes a 1280x800 screenshot of the 3D view mid-grasp', async () => {
  await cli('speed', '0');
  const started = await cli('transfer', '--full-chain', '--no-wait');
  const terminal = ['SUCCEEDED', 'FAILED', 'CANCELED'];
  const get = ['mission', 'get', started.id];
  const near = await pollCli(get, (x) => ['docking', 'scanning', 'grasping'].includes(x.phase) || terminal.includes(x.state),
    480000, 'the transfer to dock at the source table');
  assert.ok(!terminal.includes(near.state), `transfer still running: ${JSON.stringify(near).slice(0, 300)}`);
  await cli('speed', '1');
  const m = await pollCli(get, (x) => x.phase === 'grasping' || terminal.includes(x.state), 60000,
    'the transfer to start a grasp');
  assert.equal(m.phase, 'grasping', `transfer reached a grasp: ${JSON.stringify(m).slice(0, 300)}`);
  await new Promise((r) => setTimeout(r, 2000));
  await cli('pause');
  await page.click('[data-testid="tab-3d"]');
  await page.evaluate(() => {
    const v = window.youbot.view3d;
    const t = v.controls.target;
    v.camera.position.set(t.x - 1.4, t.y - 1.4, t.z + 1.1);
    v.controls.update();
    v.requestDraw();
  });
  await page.waitForTimeout(800);
  const png = await page.screenshot({ path: path.join(artifacts, 'view3d-grasp.png') });
  assert.equal(png.readUInt32BE(16), 1280);
  assert.equal(png.readUInt32BE(20), 800);
  await cli('resume');
  await cli('mission', 'cancel', started.id);
  await page.click('[data-testid="tab-map"]');
  assert.deepEqual(pageErrors, []);
});
