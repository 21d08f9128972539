// youbot dashboard: entry point. Loads the schema, opens the WebSocket, keeps the store,
// draws the map view and runs the side panel. Test hooks live on window.youbot.

import { Schema, PAYLOAD_KINDS, toNum } from './schema.js';
import { Connection } from './connection.js';
import { Store } from './store.js';
import { MapView } from './mapview.js';
import { Panel } from './panel.js';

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
  switch (kind) {
    case 'scene':
      store.setScene(payload);
      view.fitted = false;
      panel.log('info', `scene: ${payload.geoms.length} geoms, ${payload.body_names.length} bodies (reset ${toNum(payload.reset_count)})`);
      break;
    case 'poses':
      store.setPoses(payload);
      break;
    case 'state':
      store.state = payload;
      hooks.lastState = payload;
      panel.noteState(payload);
      break;
    case 'map':
      store.map = payload;
      hooks.lastMap = payload;
      break;
    case 'mission':
      store.mission = payload;
      hooks.lastMission = payload;
      panel.noteMission(payload);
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
      panel.log(payload.kind === 'error' ? 'error' : 'info', `${payload.kind}: ${payload.text}`, payload.sim_time);
      break;
    default:
      break;
  }
  if (kind === 'scene' || kind === 'poses' || kind === 'state' || kind === 'map') view.requestDraw();
  panel.requestUpdate();
}

async function boot() {
  panel.setConnection('loading schema');
  try {
    schema = await Schema.load();
    hooks.schemaLoaded = true;
    panel.setSchema(schema);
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
}

boot();
