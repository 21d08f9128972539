// The dashboard's WebSocket: binary DashboardFrames in, JSON commands out, reconnecting
// with exponential backoff (0.5 s doubling to 8 s, with jitter) whenever it drops.

export class Connection {
  constructor({ url, onFrame, onStateChange, minDelay = 500, maxDelay = 8000 }) {
    this.url = url;
    this.onFrame = onFrame;
    this.onStateChange = onStateChange || (() => {});
    this.minDelay = minDelay;
    this.maxDelay = maxDelay;
    this.delay = minDelay;
    this.ws = null;
    this.state = 'idle';
    this.attempts = 0;
    this.reconnectAt = 0;
    this.timer = null;
    this.stopped = false;
    this.bytes = 0;
  }

  static defaultUrl() {
    const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
    return `${scheme}//${location.host}/ws`;
  }

  start() {
    this.stopped = false;
    this._open();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.timer);
    if (this.ws) this.ws.close();
    this._set('closed');
  }

  get connected() {
    return this.state === 'connected';
  }

  // Sends a JSON command. Returns false when there is no open socket.
  send(obj) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(obj));
    return true;
  }

  _set(state, detail) {
    this.state = state;
    this.onStateChange(state, detail);
  }

  _open() {
    clearTimeout(this.timer);
    this.attempts += 1;
    this._set(this.attempts > 1 ? 'reconnecting' : 'connecting');
    let ws;
    try {
      ws = new WebSocket(this.url);
    } catch (err) {
      this._schedule(String(err));
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.delay = this.minDelay;
      this._set('connected');
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        this.onFrame(null, ev.data);
        return;
      }
      this.bytes += ev.data.byteLength;
      this.onFrame(ev.data, null);
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      if (this.stopped) return;
      this._schedule(ev.reason || `code ${ev.code}`);
    };
    ws.onerror = () => {
      // onclose follows and schedules the retry.
    };
  }

  _schedule(reason) {
    const jitter = 0.8 + Math.random() * 0.4;
    const wait = Math.min(this.maxDelay, this.delay) * jitter;
    this.delay = Math.min(this.maxDelay, this.delay * 2);
    this.reconnectAt = performance.now() + wait;
    this._set('waiting', reason);
    this.timer = setTimeout(() => this._open(), wait);
  }
}
