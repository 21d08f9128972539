// The side panel and top bar: read-outs of the latest frames, the mission panel (start,
// cancel, progress, past missions), the telemetry plots, the scenario controls and the
// command buttons.

import { toNum } from './schema.js';
import { drawHistogram, drawSeries } from './charts.js';

const TOKEN_KEY = 'youbot.token';
const $ = (id) => document.querySelector(`[data-testid="${id}"]`);

function fmtTime(t) {
  if (!(t >= 0)) return '–';
  const m = Math.floor(t / 60);
  const s = t - 60 * m;
  return `${m}:${s.toFixed(1).padStart(4, '0')}`;
}

function fmt(v, digits = 2) {
  return Number.isFinite(v) ? v.toFixed(digits) : '–';
}

export class Panel {
  constructor({ store, view, hooks, send }) {
    this.store = store;
    this.view = view;
    this.hooks = hooks;
    this.send = send;
    this.schema = null;
    this._pending = false;
    this._stateTimes = [];
    this._poseTimes = [];
    this._latency = []; // [performance.now(), s] of pose and state frames
    this._lastCharts = 0;
    this._missionKey = '';
    this.charts = {}; // what each plot drew last, for tests
    this.onView = () => {};
    this._bind();
    setInterval(() => this.requestUpdate(), 500);
  }

  setSchema(schema) {
    this.schema = schema;
  }

  token() {
    return $('token-input').value.trim();
  }

  _bind() {
    const tokenInput = $('token-input');
    try { tokenInput.value = localStorage.getItem(TOKEN_KEY) || ''; } catch (_) { /* storage off */ }
    tokenInput.addEventListener('input', () => {
      try { localStorage.setItem(TOKEN_KEY, tokenInput.value.trim()); } catch (_) { /* storage off */ }
    });

    $('estop-button').addEventListener('click', () => this.send({ command: 'estop', reason: 'dashboard E-STOP' }));
    $('pause-button').addEventListener('click', () => this.send({ command: 'pause' }));
    $('resume-button').addEventListener('click', () => this.send({ command: 'resume' }));
    $('drive-button').addEventListener('click', () => this.send({ command: 'scripted_drive' }));
    $('release-button').addEventListener('click', () => this.send({ command: 'release_estop' }));
    $('explore-button').addEventListener('click', () => {
      const max = Number($('explore-max').value);
      const cmd = { command: 'start_explore' };
      if (Number.isFinite(max) && max > 0) cmd.max_duration = max;
      this.send(cmd);
    });
    $('identify-button').addEventListener('click', () => this.send({
      command: 'start_identify_tables', explore_first: $('identify-explore-first').checked,
    }));
    $('transfer-button').addEventListener('click', () => this.send({
      command: 'start_transfer_objects', source: $('transfer-source').value, target: 'EMPTY',
      full_chain: $('transfer-full-chain').checked,
    }));
    for (const tab of document.querySelectorAll('[data-view-tab]')) {
      tab.addEventListener('click', () => this.setView(tab.dataset.viewTab));
    }
    // The server cancels the running mission; the command's own "id" is its echo id.
    $('cancel-button').addEventListener('click', () => this.send({ command: 'cancel_mission' }));
    $('speed-button').addEventListener('click', () => {
      const speed = Number($('speed-input').value);
      if (!Number.isFinite(speed) || speed < 0) { this.log('error', 'speed must be a number >= 0'); return; }
      this.send({ command: 'set_speed', speed });
    });
    const mode = () => $('mode-select').value;
    $('reset-default').addEventListener('click', () => {
      const cmd = { command: 'reset', default: true, cancel_mission: true };
      if (mode()) cmd.mode = mode();
      this.send(cmd);
    });
    $('reset-seed').addEventListener('click', () => {
      const seed = Number($('seed-input').value);
      if (!Number.isInteger(seed) || seed < 0) { this.log('error', 'seed must be a whole number >= 0'); return; }
      const cmd = { command: 'reset', seed, cancel_mission: true };
      if (mode()) cmd.mode = mode();
      this.send(cmd);
    });

    $('fit').addEventListener('click', () => this.view.fitScene());
    $('zoom-in').addEventListener('click', () => this.view.zoomBy(1.25));
    $('zoom-out').addEventListener('click', () => this.view.zoomBy(0.8));
    const follow = $('follow');
    follow.addEventListener('click', () => {
      this.view.follow = !this.view.follow;
      this.view.requestDraw();
      this.requestUpdate();
    });
    for (const box of document.querySelectorAll('[data-layer]')) {
      box.addEventListener('change', () => {
        this.view.layers[box.dataset.layer] = box.checked;
        this.view.requestDraw();
      });
    }
    $('pose-source').addEventListener('change', (e) => {
      this.view.poseSource = e.target.value;
      this.view.requestDraw();
    });
    window.addEventListener('keydown', (e) => {
      if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
      if (e.key === '1') this.setView('map');
      else if (e.key === '2') this.setView('3d');
      else if (e.key === '3') this.setView('split');
      else if (e.key === 'f') follow.click();
      else if (e.key === '0') this.view.fitScene();
      else if (e.key === '+' || e.key === '=') this.view.zoomBy(1.25);
      else if (e.key === '-') this.view.zoomBy(0.8);
    });
  }

  // 'map', '3d' or 'split'; kept in the URL hash so a reload shows the same view.
  setView(name) {
    if (!['map', '3d', 'split'].includes(name)) name = 'map';
    $('viewport').dataset.view = name;
    for (const tab of document.querySelectorAll('[data-view-tab]')) {
      tab.setAttribute('aria-selected', String(tab.dataset.viewTab === name));
    }
    try { history.replaceState(null, '', `#${name}`); } catch (_) { /* file: or sandboxed */ }
    this.view.requestDraw();
    this.onView(name);
  }

  // The server's auth rule, from /api/status: the access card asks for the token.
  setTokenRequired(required) {
    const card = $('access-card');
    card.dataset.required = String(!!required);
    $('token-required').textContent = required ? '· this server needs a token' : '· no token needed';
  }

  // Latency of a frame: its publish_wall_time (server clock, same host) to now.
  noteLatency(publishWallTime) {
    if (!(publishWallTime > 0)) return;
    const now = performance.now();
    this._latency.push([now, Date.now() / 1000 - publishWallTime]);
    while (this._latency.length && now - this._latency[0][0] > 2000) this._latency.shift();
  }

  latencyStats() {
    const v = this._latency.map((x) => x[1]).sort((a, b) => a - b);
    if (!v.length) return null;
    const q = (p) => v[Math.min(v.length - 1, Math.floor(p * (v.length - 1) + 0.5))];
    return { p50: q(0.5), p99: q(0.99), n: v.length };
  }

  notePoses() {
    const now = performance.now();
    this._poseTimes.push(now);
    while (this._poseTimes.length && now - this._poseTimes[0] > 2000) this._poseTimes.shift();
  }

  static rate(times) {
    const n = times.length;
    return n > 1 ? (1000 * (n - 1)) / (times[n - 1] - times[0]) : 0;
  }

  setConnection(state, detail, conn) {
    const el = $('connection');
    el.dataset.state = state;
    let text = state;
    if (state === 'waiting' && conn) {
      const secs = Math.max(0, (conn.reconnectAt - performance.now()) / 1000);
      text = `retry in ${secs.toFixed(1)} s`;
    }
    el.querySelector('.conn-text').textContent = text;
    this._conn = conn;
  }

  banner(text) {
    const b = $('banner');
    b.textContent = text;
    b.classList.toggle('hidden', !text);
  }

  // kind: the ServerEvent kind of a server event ("mission", "replan", "loop_closure",
  // "grasp", "error", "estop", ...), kept as data-kind; page-side lines have none.
  log(level, text, simTime, kind) {
    const li = document.createElement('li');
    li.className = level;
    if (kind) li.dataset.kind = kind;
    const t = document.createElement('span');
    t.className = 't';
    t.textContent = simTime !== undefined ? fmtTime(simTime) : new Date().toLocaleTimeString();
    li.append(t, document.createTextNode(text));
    const ol = $('event-log');
    ol.prepend(li);
    while (ol.children.length > 100) ol.lastChild.remove();
  }

  noteState(state) {
    const now = performance.now();
    this._stateTimes.push(now);
    while (this._stateTimes.length && now - this._stateTimes[0] > 2000) this._stateTimes.shift();
  }

  noteReply(r) {
    const ok = r.ok;
    const text = `${r.command || 'command'} ${ok ? 'ok' : r.code || 'failed'}${r.message ? `: ${r.message}` : ''}`;
    this.log(ok ? 'info' : 'error', text);
    if (!ok && (r.code === 'UNAUTHENTICATED' || r.code === 'PERMISSION_DENIED')) {
      const input = $('token-input');
      input.classList.add('invalid');
      setTimeout(() => input.classList.remove('invalid'), 2500);
    }
  }


  // One line per mission, newest first: id, kind, state, and its result or error.
  _updateMissionList() {
    const schema = this.schema;
    if (!schema) return;
    const list = this.store.missionList();
    const key = list.map((m) => `${m.id}:${m.state}:${m.phase}`).join('|');
    if (key === this._missionKey) return;
    this._missionKey = key;
    const ol = $('mission-list');
    ol.replaceChildren();
    for (const m of list.slice(0, 30)) {
      const li = document.createElement('li');
      const state = schema.enumName(schema.MissionState, m.state);
      li.dataset.state = state;
      li.dataset.id = m.id;
      const id = document.createElement('span'); id.className = 'id'; id.textContent = `#${m.id}`;
      const kind = document.createElement('span'); kind.textContent = schema.enumName(schema.MissionKind, m.kind);
      const st = document.createElement('span'); st.className = 'st'; st.textContent = state;
      const res = document.createElement('span'); res.className = 'res';
      res.textContent = Panel.missionResult(m, schema);
      res.title = res.textContent;
      li.append(id, kind, st, res);
      ol.append(li);
    }
  }

  static missionResult(m, schema) {
    const dur = m.finished_sim_time > 0 ? ` in ${fmt(m.finished_sim_time - (m.created_sim_time || 0), 0)} s` : '';
    if (m.error) return `${m.error}`;
    if (m.explore) return `${fmt(m.explore.explored_area, 1)} m² mapped, ${fmt(m.explore.path_length, 1)} m driven${dur}`;
    if (m.identify_tables) {
      const t = (m.identify_tables.tables || []).map((x) => schema.enumName(schema.TableKind, x.kind)).join(', ');
      return `tables: ${t || 'none'}${dur}`;
    }
    if (m.transfer_objects) {
      const r = m.transfer_objects;
      return `${r.moved || 0} moved (${r.standing || 0} standing), ${r.failed || 0} failed${dur}`;
    }
    return m.phase ? `${m.phase}${dur}` : dur.trim();
  }

  // Read-outs every update; the plots at most twice a second.
  _updateTelemetry(st, status) {
    const simTime = st ? st.sim_time : status ? status.sim_time : NaN;
    $('tele-sim-time').textContent = Number.isFinite(simTime) ? `${fmt(simTime, 1)} s` : '–';
    const rtf = status ? status.real_time_factor : NaN;
    $('tele-rtf').textContent = Number.isFinite(rtf) && status
      ? `${fmt(rtf, 2)}× (asked ${status.speed === 0 ? 'max' : `${fmt(status.speed, 1)}×`}), tick p99 ${fmt(status.autonomy_tick_p99_ms, 2)} ms`
      : '–';
    const m = this.store.map;
    $('coverage').textContent = m ? `${fmt(this.store.freeArea, 1)} m² known free` : '–';
    $('map-info').textContent = m && m.grid
      ? `v${toNum(m.version)} ${m.grid.width}×${m.grid.height} @ ${fmt(m.grid.resolution * 100, 0)} cm · ${this.store.mapUpdates} tile updates`
      : '–';
    const now = performance.now();
    if (now - this._lastCharts < 500) return;
    this._lastCharts = now;
    const ticks = this.store.ticks.slice(-600).map((x) => x[1]);
    this.charts.ticks = drawHistogram($('tick-histogram'), ticks);
    this.charts.coverage = drawSeries($('coverage-chart'), this.store.coverage, { color: '#3fd0c9', unit: 'm²' });
    this.charts.error = drawSeries($('error-chart'), this.store.poseError, { color: '#f2cc60', unit: 'm', digits: 3 });
  }

  requestUpdate() {
    if (this._pending) return;
    this._pending = true;
    requestAnimationFrame(() => {
      this._pending = false;
      this.update();
    });
  }

  update() {
    const st = this.store.state;
    const status = this.store.status;
    const schema = this.schema;
    if (this._conn && this._conn.state === 'waiting') this.setConnection('waiting', '', this._conn);

    const simTime = st ? st.sim_time : status ? status.sim_time : NaN;
    $('sim-time').textContent = fmtTime(simTime);
    const rtf = st && st.real_time_factor ? st.real_time_factor : status ? status.real_time_factor : NaN;
    $('rtf').textContent = Number.isFinite(rtf) ? `${rtf.toFixed(2)}×` : '–';
    const rate = Panel.rate(this._stateTimes);
    $('state-rate').textContent = rate > 0 ? `${rate.toFixed(0)} Hz` : '–';
    const poseRate = Panel.rate(this._poseTimes);
    $('pose-rate').textContent = poseRate > 0 ? `${poseRate.toFixed(0)} Hz` : '–';
    this.hooks.poseRate = poseRate;
    const lat = this.latencyStats();
    this.hooks.latency = lat;
    $('latency').textContent = lat ? `${(1000 * lat.p50).toFixed(0)} ms` : '–';
    $('follow').setAttribute('aria-pressed', String(this.view.follow));

    const badge = $('estop-state');
    if (st) {
      const p = st.estimated_pose || { x: 0, y: 0, yaw: 0 };
      $('pose-xy').textContent = `${fmt(p.x)}, ${fmt(p.y)} m`;
      $('pose-yaw').textContent = `${fmt((p.yaw * 180) / Math.PI, 1)}°`;
      const v = st.measured_velocity || { forward: 0, lateral: 0, yaw_rate: 0 };
      $('robot-speed').textContent = `${fmt(Math.hypot(v.forward || 0, v.lateral || 0))} m/s`;
      $('velocity').textContent = `${fmt(v.forward)} ${fmt(v.lateral)} m/s ${fmt(v.yaw_rate)} r/s`;
      const c = st.commanded_velocity || { forward: 0, lateral: 0, yaw_rate: 0 };
      $('command').textContent = `${fmt(c.forward)} ${fmt(c.lateral)} m/s ${fmt(c.yaw_rate)} r/s${st.manual_control ? ' (manual)' : ''}`;
      $('loc-mode').textContent = schema ? schema.enumName(schema.LocalizationMode, st.localization_mode) : String(st.localization_mode);
      $('gripper').textContent = `${fmt(st.gripper_opening * 1000, 0)} mm${st.gripper_closed ? ', closed' : ''}`;
      $('tick').textContent = `${fmt(st.autonomy_tick_ms, 2)} ms`;
      $('estop-detail').textContent = st.emergency_stopped ? `STOPPED${st.emergency_reason ? `: ${st.emergency_reason}` : ''}` : 'clear';
      badge.dataset.estopped = String(!!st.emergency_stopped);
      badge.textContent = st.emergency_stopped ? 'E-STOPPED' : 'running';
    } else {
      badge.dataset.estopped = 'unknown';
    }

    if (status) {
      $('scenario').textContent = status.scenario_name || '–';
      $('speed').textContent = status.speed === 0 ? 'as fast as possible' : `${fmt(status.speed, 2)}×${status.paused ? ' (paused)' : ''}`;
      $('speed-top').textContent = status.paused ? 'paused' : status.speed === 0 ? 'max' : `${fmt(status.speed, 1)}×`;
      $('reset-count').textContent = String(toNum(status.reset_count));
      $('viewers').textContent = status.viewers ? String(status.viewers) : '–';
      $('paused').textContent = status.paused ? 'paused' : 'running';
      if (!st) {
        badge.dataset.estopped = String(!!status.emergency_stopped);
        badge.textContent = status.emergency_stopped ? 'E-STOPPED' : 'running';
      }
    }

    const m = this.store.mission;
    const missionEl = $('mission');
    if (m && schema) {
      const kind = schema.enumName(schema.MissionKind, m.kind);
      const state = schema.enumName(schema.MissionState, m.state);
      const pr = m.progress;
      const frac = pr ? Math.max(0, Math.min(1, pr.fraction || 0)) : 0;
      missionEl.textContent = `#${m.id} ${kind} ${state}${m.phase ? ` · ${m.phase}` : ''} · ${(100 * frac).toFixed(0)}%`;
      missionEl.dataset.state = state;
      $('mission-progress').style.width = `${(100 * frac).toFixed(1)}%`;
      const parts = [];
      if (pr) {
        if (pr.coverage) parts.push(`${fmt(pr.coverage, 1)} m²`);
        if (pr.frontier_count) parts.push(`${pr.frontier_count} frontiers`);
        if (pr.distance_travelled) parts.push(`${fmt(pr.distance_travelled, 1)} m driven`);
        if (pr.elapsed) parts.push(`${fmt(pr.elapsed, 0)} s`);
        if (pr.item_count) parts.push(`object ${pr.item}/${pr.item_count}`);
        if (pr.detail) parts.push(pr.detail);
      }
      if (m.error) parts.push(m.error);
      $('mission-detail').textContent = parts.join(' · ');
    } else if (st && st.active_mission_id) {
      missionEl.textContent = `mission ${st.active_mission_id}`;
    }
    this._updateMissionList();
    this._updateTelemetry(st, status);

    const f = this.hooks.frames;
    $('frame-counts').textContent = `scene ${f.scene} · poses ${f.poses} · state ${f.state} · map ${f.map}`;
  }
}
