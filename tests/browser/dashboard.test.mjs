// Browser test of the dashboard: the real youbot-server at --speed 1 on ephemeral ports,
// the page in headless Debian chromium driven by playwright-core, checks through the
// page's test hooks (window.youbot), its canvas pixels, and the gRPC API (Python CLI).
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
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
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

test('E-STOP button latches the e-stop, seen through gRPC GetState; Release clears it', async () => {
  await page.click('[data-testid="estop-button"]');
  const st = await pollCli(['state'], (s) => s.emergency_stopped === true, 10000, 'emergency_stopped true');
  assert.equal(st.emergency_stopped, true);
  await page.waitForFunction(() => document.querySelector('[data-testid="estop-state"]').dataset.estopped === 'true');
  const reply = await page.evaluate(() => window.youbot.replies.find((r) => r.command === 'estop'));
  assert.ok(reply && reply.ok, `estop reply: ${JSON.stringify(reply)}`);
  await page.click('[data-testid="release-button"]');
  await pollCli(['state'], (s) => s.emergency_stopped === false, 10000, 'emergency_stopped false');
  await page.waitForFunction(() => document.querySelector('[data-testid="estop-state"]').dataset.estopped === 'false');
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
