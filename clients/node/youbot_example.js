#!/usr/bin/env node
// youbot from Node.js: connect, print the robot's state, run a mission and print its
// progress until it ends. Uses @grpc/grpc-js and loads the .proto files at run time with
// @grpc/proto-loader, so nothing is generated ahead of time.
//
//   node youbot_example.js [--target host:port] [--token T] [--tls-ca FILE | --tls]
//                          [--mission explore|scripted_drive] [--max-duration S]
//                          [--speed-scale X] [--timeout S] [--proto-dir DIR]
//
// Exit codes: 0 the mission succeeded, 1 it failed or was canceled or an RPC failed,
// 2 bad command-line arguments.
'use strict';

const fs = require('node:fs');
const path = require('node:path');
const { parseArgs } = require('node:util');
const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

const USAGE = `usage: node youbot_example.js [options]
  --target HOST:PORT   server address (default 127.0.0.1:50051)
  --token TOKEN        bearer token, when the server was started with --token
  --tls-ca FILE        TLS, trusting the PEM certificate(s) in FILE (a server started with
                       --tls-cert/--tls-key); default: $YOUBOT_TLS_CA when set
  --tls                TLS, trusting the system's root certificates
  --mission KIND       explore (default) or scripted_drive (forward, sideways, turn)
  --max-duration S     explore: sim-time limit, 0 = none (default 0)
  --speed-scale X      scripted_drive: scale of every segment's speed, (0, 1] (default 1)
  --timeout S          wall-time limit for the whole run (default 600)
  --proto-dir DIR      folder holding youbot/v1/*.proto (default ../../proto)
  --help               print this text`;

const TERMINAL = new Set(['SUCCEEDED', 'FAILED', 'CANCELED']);

// The missions this example can start: the RPC and its request.
const MISSIONS = {
  explore: (options, requestId) => ['Explore', { request_id: requestId, max_duration: options.maxDuration }],
  scripted_drive: (options, requestId) => ['ScriptedDrive', { request_id: requestId, speed_scale: options.speedScale }],
};

function parseCommandLine(argv) {
  const { values, positionals } = parseArgs({
    args: argv,
    strict: true,
    allowPositionals: true,
    options: {
      target: { type: 'string', default: '127.0.0.1:50051' },
      token: { type: 'string', default: '' },
      'tls-ca': { type: 'string', default: process.env.YOUBOT_TLS_CA || '' },
      tls: { type: 'boolean', default: false },
      mission: { type: 'string', default: 'explore' },
      'max-duration': { type: 'string', default: '0' },
      'speed-scale': { type: 'string', default: '1' },
      timeout: { type: 'string', default: '600' },
      'proto-dir': { type: 'string', default: path.resolve(__dirname, '..', '..', 'proto') },
      help: { type: 'boolean', default: false },
    },
  });
  if (positionals.length > 0) throw new Error(`unexpected argument: ${positionals[0]}`);
  const number = (name) => {
    const v = Number(values[name]);
    if (!Number.isFinite(v) || v < 0) throw new Error(`--${name} needs a number >= 0`);
    return v;
  };
  if (!Object.keys(MISSIONS).includes(values.mission)) {
    throw new Error(`--mission: unknown kind "${values.mission}" (known: ${Object.keys(MISSIONS).join(', ')})`);
  }
  const speedScale = number('speed-scale');
  if (speedScale <= 0 || speedScale > 1) throw new Error('--speed-scale must be in (0, 1]');
  let tlsCa = null;
  if (values['tls-ca']) {
    try {
      tlsCa = fs.readFileSync(values['tls-ca']);
    } catch (error) {
      throw new Error(`--tls-ca: cannot read ${values['tls-ca']}: ${error.message}`);
    }
    if (!tlsCa.includes('-----BEGIN CERTIFICATE-----')) {
      throw new Error(`--tls-ca: ${values['tls-ca']} holds no PEM certificate`);
    }
  }
  return {
    help: values.help,
    target: values.target,
    token: values.token,
    tls: values.tls || tlsCa !== null,
    tlsCa,
    mission: values.mission,
    maxDuration: number('max-duration'),
    speedScale,
    timeout: number('timeout'),
    protoDir: values['proto-dir'],
  };
}

// Loads youbot.v1 from the .proto files; enums as names, 64-bit integers as strings.
function loadApi(protoDir) {
  const files = ['robot', 'mission', 'simulation'].map((n) => `youbot/v1/${n}.proto`);
  const definition = protoLoader.loadSync(files, {
    includeDirs: [protoDir],
    keepCase: true,
    longs: String,
    enums: String,
    defaults: true,
    oneofs: true,
  });
  return grpc.loadPackageDefinition(definition).youbot.v1;
}

// Unary call as a promise, with the bearer token and a deadline.
function call(client, method, request, session, seconds = 30) {
  return new Promise((resolve, reject) => {
    client[method](request, session.metadata(), { deadline: session.deadline(seconds) },
      (error, response) => (error ? reject(error) : resolve(response)));
  });
}

function formatPose(p) {
  return `x=${p.x.toFixed(3)} y=${p.y.toFixed(3)} yaw=${p.yaw.toFixed(3)}`;
}

function formatMission(m) {
  const p = m.progress || {};
  const parts = [`mission ${m.id} ${m.kind} ${m.state}`];
  if (m.phase) parts.push(`phase=${m.phase}`);
  parts.push(`progress=${(100 * (p.fraction || 0)).toFixed(1)}%`);
  parts.push(`coverage=${(p.coverage || 0).toFixed(1)}m2`);
  parts.push(`distance=${(p.distance_travelled || 0).toFixed(2)}m`);
  parts.push(`frontiers=${p.frontier_count || 0}`);
  parts.push(`elapsed=${(p.elapsed || 0).toFixed(1)}s`);
  if (p.detail) parts.push(`detail="${p.detail}"`);
  if (m.error) parts.push(`error="${m.error}"`);
  return parts.join(' ');
}

function grpcError(error) {
  const name = Object.keys(grpc.status).find((k) => grpc.status[k] === error.code) || error.code;
  return `${name}: ${error.details || error.message}`;
}

// Streams WatchMission and prints each change; resolves with the last mission seen.
function watch(missions, id, session) {
  return new Promise((resolve, reject) => {
    let last = null;
    const stream = missions.WatchMission({ id }, session.metadata());
    session.onCancel(() => stream.cancel());
    stream.on('data', (m) => {
      last = m;
      console.log(formatMission(m));
    });
    stream.on('error', (error) => {
      if (error.code === grpc.status.CANCELLED && last) resolve(last);
      else reject(error);
    });
    stream.on('end', () => resolve(last));
  });
}

async function run(options) {
  const api = loadApi(options.protoDir);
  // TLS with the given CA (or the system roots), else plaintext.
  const credentials = options.tls
    ? grpc.credentials.createSsl(options.tlsCa)
    : grpc.credentials.createInsecure();
  const robot = new api.RobotService(options.target, credentials);
  const missions = new api.MissionService(options.target, credentials);
  const cancelers = [];
  const session = {
    metadata() {
      const md = new grpc.Metadata();
      if (options.token) md.set('authorization', `Bearer ${options.token}`);
      return md;
    },
    deadline(seconds) {
      return new Date(Date.now() + 1000 * seconds);
    },
    onCancel(fn) {
      cancelers.push(fn);
    },
  };

  await new Promise((resolve, reject) => {
    robot.waitForReady(session.deadline(Math.min(10, options.timeout || 10)),
      (error) => (error ? reject(new Error(`cannot reach ${options.target}: ${error.message}`)) : resolve()));
  });

  const state = await call(robot, 'GetState', {}, session);
  console.log(`state sim_time=${state.sim_time.toFixed(3)} pose ${formatPose(state.estimated_pose)}` +
    ` mode=${state.localization_mode} estop=${state.emergency_stopped}`);

  const requestId = `node-example-${process.pid}-${Date.now()}`;
  const [rpc, request] = MISSIONS[options.mission](options, requestId);
  const started = await call(missions, rpc, request, session);
  console.log(`started ${formatMission(started)}`);

  // Ctrl-C and the wall-time limit both cancel the mission, then let the watch end.
  let stopping = false;
  const cancel = async (why) => {
    if (stopping) return;
    stopping = true;
    console.log(`canceling mission ${started.id}: ${why}`);
    try {
      await call(missions, 'CancelMission', { id: started.id }, session, 10);
    } catch (error) {
      console.error(`cancel failed: ${grpcError(error)}`);
    }
    // A server that ignores the cancel must not keep us here.
    setTimeout(() => cancelers.forEach((fn) => fn()), 10000).unref();
  };
  process.on('SIGINT', () => cancel('interrupted'));
  const timer = options.timeout > 0
    ? setTimeout(() => cancel(`no end within ${options.timeout} s`), 1000 * options.timeout)
    : null;

  let last;
  try {
    last = await watch(missions, started.id, session);
  } finally {
    if (timer) clearTimeout(timer);
  }
  if (!last || !TERMINAL.has(last.state)) {
    // The stream ended early (server restart, cancel); ask once more.
    last = await call(missions, 'GetMission', { id: started.id }, session);
  }
  console.log(`final ${formatMission(last)}`);
  robot.close();
  missions.close();
  return last.state === 'SUCCEEDED' ? 0 : 1;
}

async function main() {
  let options;
  try {
    options = parseCommandLine(process.argv.slice(2));
  } catch (error) {
    console.error(`error: ${error.message}\n${USAGE}`);
    return 2;
  }
  if (options.help) {
    console.log(USAGE);
    return 0;
  }
  try {
    return await run(options);
  } catch (error) {
    console.error(`error: ${error.code !== undefined ? grpcError(error) : error.message}`);
    return 1;
  }
}

main().then((code) => process.exit(code));
