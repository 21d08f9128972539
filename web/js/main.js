// youbot dashboard: entry point. Loads the schema, opens the WebSocket, keeps the store,
// draws the map view and the 3D view and runs the side panel. Test hooks live on
// window.youbot.

import { Schema, PAYLOAD_KINDS, toNum } from './schema.js';
import { Connection } from './connection.js';
import { Store } from './store.js';
import { MapView } from './mapview.js';
import { Panel } from './panel.js';

// three.js is loaded on its own, so the page works (without the 3D view) if it cannot.
let view3d = null;
async function load3D(container, store) {
  try {
    const { View3D } = await import('./view3d.js');
    view3d = new View3D(container, store);
  } catch (err) {
    hooks.view3dError = String(err.message || err);
  }
  return view3d;
}

const store = new Store();
const frames = Object.fromEntries(PAYLOAD_KINDS.map((k) => [k, 0]));
frames.text = 0;
frames.errors = 0;

const canvas = document.getElementById('map');
const view = new MapView(canvas, store);

// Hooks for tests and for poking around from the console.
const hooks = {
  frames,
  connected: false,
  connection: 'idle',
  schemaLoaded: false,
  lastState: null,
  lastStatus: null,
  lastMission: null,
  lastMap: null,
  lastEvent: null,
  lastText: null,
  lastReply: null,
  replies: [],
  get scene() { return store.scene; },
  get draws() { return view.draws; },
  get robotScreen() { return view.robotScreen; },
  get robotPose() { return view.robotPose; },
  get scaleBar() { return view.scaleBar; },
  get lidarHits() { return view.lidarHits || 0; },
  get layerStats() { return view.stats; },
  get view3d() { return view3d; },
  get charts() { return panel.charts; },
  sent: [],
  store,
  view,
  send: null,
};
window.youbot = hooks;

let conn = null;
let schema = null;
const panel = new Panel({ store, view, hooks, send: (cmd) => sendCommand(cmd) });
hooks.panel = panel;
panel.onView = (name) => { if (view3d) view3d.setVisible(name !== 'map'); };

let nextId = 1;
// Sends one JSON command with the token and a fresh id; the server answers with a
// CommandReply frame that echoes the id. Returns the id, or null when not connected.
function sendCommand(cmd) {
  const id = `c${nextId++}`;
  const msg = { token: panel.token(), id, ...cmd };
  const ok = conn ? conn.send(msg) : false;
  hooks.sent.push({ time: Date.now(), id, command: cmd.command, ok });
  if (!ok) {
    panel.log('error', `not connected: ${cmd.command} not sent`);
    return null;
  }
  const { token, ...shown } = msg;
  panel.log('dim', `→ ${JSON.stringify(shown)}`);
  return id;
}
hooks.send = sendCommand;

function onFrame(buffer, text) {
  if (text !== null) {
    frames.text += 1;
    hooks.lastText = text;
    let msg = text;
    let level = 'info';
    try {
      const j = JSON.parse(text);
      if (j && (j.ok === false || j.error)) level = 'error';
      msg = j.error || j.message || text;
    } catch (_) { /* plain text */ }
    panel.log(level, `server: ${msg}`);
    return;
  }
  if (!schema) return;
  let decoded;
  try {
    decoded = schema.decode(buffer);
  } catch (err) {
    frames.errors += 1;
    if (frames.errors < 5) panel.log('error', `bad frame: ${err.message}`);
    return;
  }
  const { kind, frame, payload } = decoded;
  frames[kind] = (frames[kind] || 0) + 1;
  store.lastPublish = frame.publish_wall_time || 0;
  if (kind === 'poses' || kind === 'state') panel.noteLatency(frame.publish_wall_time);
  switch (kind) {
    case 'scene':
      store.setScene(payload);
      view.fitted = false;
      panel.log('info', `scene: ${payload.geoms.length} geoms, ${payload.body_names.length} bodies (reset ${toNum(payload.reset_count)})`);
      break;
    case 'poses':
      store.setPoses(payload);
      panel.notePoses();
      break;
    case 'state':
      store.onState(payload);
      hooks.lastState = payload;
      panel.noteState(payload);
      break;
    case 'map':
      store.setMap(payload);
      hooks.lastMap = store.map;
      break;
    case 'map_update':
      store.applyMapUpdate(payload);
      hooks.lastMap = store.map;
      break;
    case 'history':
      store.setHistory(payload);
      hooks.lastHistory = payload;
      break;
    case 'mission':
      store.setMission(payload);
      hooks.lastMission = payload;
      // Its transitions reach the event log as the server's "mission" events (every state
      // and phase change, "error" for a failure), which latest-wins frames may skip.
      break;
    case 'status':
      store.status = payload;
      hooks.lastStatus = payload;
      break;
    case 'reply': {
      hooks.lastReply = payload;
      hooks.replies.push({ id: payload.id, command: payload.command, ok: payload.ok, code: payload.code, message: payload.message });
      if (hooks.replies.length > 100) hooks.replies.shift();
      panel.noteReply(payload);
      break;
    }
    case 'event':
      store.addEvent(payload);
      hooks.lastEvent = payload;
      panel.log(payload.kind === 'error' ? 'error' : 'info', `${payload.kind}: ${payload.text}`, payload.sim_time, payload.kind);
      break;
    default:
      break;
  }
  if (kind === 'scene' || kind === 'poses' || kind === 'state' || kind === 'map' || kind === 'map_update' || kind === 'history') {
    view.requestDraw();
    if (view3d) view3d.requestDraw();
  }
  panel.requestUpdate();
}

async function boot() {
  panel.setConnection('loading schema');
  try {
    schema = await Schema.load();
    hooks.schemaLoaded = true;
    panel.setSchema(schema);
    view.kindName = (k) => schema.enumName(schema.TableKind, k);
  } catch (err) {
    panel.banner(`Could not load the protocol schema: ${err.message}`);
    panel.log('error', `schema: ${err.message}`);
    hooks.schemaError = String(err.message || err);
    return;
  }
  conn = new Connection({
    url: Connection.defaultUrl(),
    onFrame,
    onStateChange: (state, detail) => {
      hooks.connection = state;
      hooks.connected = state === 'connected';
      panel.setConnection(state, detail, conn);
      if (state === 'connected') panel.log('info', 'connected');
      else if (state === 'waiting') panel.log('error', `disconnected (${detail}); retrying`);
    },
  });
  hooks.conn = conn;
  conn.start();
  view.requestDraw();
  fetch('api/status', { cache: 'no-store' }).then((r) => r.json()).then((j) => {
    hooks.tokenRequired = !!(j.auth && j.auth.token_required);
    panel.setTokenRequired(hooks.tokenRequired);
  }).catch(() => {});
}

load3D(document.querySelector('[data-testid="view3d"]'), store).then((v3) => {
  const q = (id) => document.querySelector(`[data-testid="${id}"]`);
  if (v3 && v3.renderer) {
    q('follow3d').addEventListener('click', () => {
      v3.follow = !v3.follow;
      q('follow3d').setAttribute('aria-pressed', String(v3.follow));
      v3.requestDraw();
    });
    q('frame3d').addEventListener('click', () => {
      v3.follow = false;
      q('follow3d').setAttribute('aria-pressed', 'false');
      v3.frameScene();
      v3.requestDraw();
    });
    q('map3d').addEventListener('change', (e) => { v3.showMap = e.target.checked; v3.requestDraw(); });
  }
  panel.setView((location.hash || '#map').slice(1));
});

boot();
