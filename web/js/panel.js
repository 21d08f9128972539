// The side panel and top bar: read-outs of the latest frames and the command buttons.

import { toNum } from './schema.js';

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
    $('explore-button').addEventListener('click', () => this.send({ command: 'start_explore' }));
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
      if (e.key === 'f') follow.click();
      else if (e.key === '0') this.view.fitScene();
      else if (e.key === '+' || e.key === '=') this.view.zoomBy(1.25);
      else if (e.key === '-') this.view.zoomBy(0.8);
    });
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

  log(level, text, simTime) {
    const li = document.createElement('li');
    li.className = level;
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

  noteMission(m) {
    const key = `${m.id}:${m.state}`;
    if (key !== this._lastMissionKey) {
      this._lastMissionKey = key;
      const st = this.schema ? this.schema.enumName(this.schema.MissionState, m.state) : m.state;
      this.log(m.error ? 'error' : 'info', `mission ${m.id} ${st}${m.error ? `: ${m.error}` : ''}`);
    }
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
    const n = this._stateTimes.length;
    const rate = n > 1 ? (1000 * (n - 1)) / (this._stateTimes[n - 1] - this._stateTimes[0]) : 0;
    $('state-rate').textContent = n > 1 ? `${rate.toFixed(0)} Hz` : '–';
    $('follow').setAttribute('aria-pressed', String(this.view.follow));

    const badge = $('estop-state');
    if (st) {
      const p = st.estimated_pose || { x: 0, y: 0, yaw: 0 };
      $('pose-xy').textContent = `${fmt(p.x)}, ${fmt(p.y)} m`;
      $('pose-yaw').textContent = `${fmt((p.yaw * 180) / Math.PI, 1)}°`;
      const v = st.measured_velocity || { forward: 0, lateral: 0, yaw_rate: 0 };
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
      missionEl.textContent = `${kind} ${state}${m.phase ? ` · ${m.phase}` : ''} · ${(100 * frac).toFixed(0)}%`;
      missionEl.dataset.state = state;
      $('mission-progress').style.width = `${(100 * frac).toFixed(1)}%`;
    } else if (st && st.active_mission_id) {
      missionEl.textContent = `mission ${st.active_mission_id}`;
    }

    const f = this.hooks.frames;
    $('frame-counts').textContent = `scene ${f.scene} · poses ${f.poses} · state ${f.state} · map ${f.map}`;
  }
}
