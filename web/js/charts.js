// Small canvas plots for the telemetry card: a time series and a histogram. Both size
// the canvas to its CSS box (times devicePixelRatio) and return what they drew, for tests.

const AXIS = '#56606e';
const TEXT = '#7d8898';
const FONT = '10px ui-monospace, SFMono-Regular, Menlo, Consolas, monospace';

function prepare(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (!w || !h) return null;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.font = FONT;
  return { ctx, w, h };
}

function niceMax(v) {
  if (!(v > 0)) return 1;
  const p = Math.pow(10, Math.floor(Math.log10(v)));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= v) return m * p;
  return 10 * p;
}

// series: [[t, value], ...] oldest first. Draws value against t, y from 0.
export function drawSeries(canvas, series, { color = '#4da3ff', unit = '', digits = 1, fill = true } = {}) {
  const c = prepare(canvas);
  if (!c) return { points: 0 };
  const { ctx, w, h } = c;
  const left = 34, right = 6, top = 6, bottom = 14;
  const pw = w - left - right, ph = h - top - bottom;
  ctx.strokeStyle = AXIS;
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(left + 0.5, top); ctx.lineTo(left + 0.5, top + ph + 0.5); ctx.lineTo(left + pw, top + ph + 0.5);
  ctx.stroke();
  if (!series.length) {
    ctx.fillStyle = TEXT;
    ctx.fillText('no data yet', left + 8, top + ph / 2);
    return { points: 0 };
  }
  const t0 = series[0][0], t1 = Math.max(t0 + 1e-3, series[series.length - 1][0]);
  let vmax = 0;
  for (const s of series) if (s[1] > vmax) vmax = s[1];
  const ymax = niceMax(vmax);
  const X = (t) => left + ((t - t0) / (t1 - t0)) * pw;
  const Y = (v) => top + ph - (Math.max(0, v) / ymax) * ph;
  ctx.beginPath();
  ctx.moveTo(X(series[0][0]), Y(series[0][1]));
  // At most ~2 points per pixel column.
  const step = Math.max(1, Math.floor(series.length / (2 * pw)));
  for (let i = step; i < series.length; i += step) ctx.lineTo(X(series[i][0]), Y(series[i][1]));
  ctx.lineTo(X(series[series.length - 1][0]), Y(series[series.length - 1][1]));
  ctx.strokeStyle = color;
  ctx.lineWidth = 1.5;
  ctx.stroke();
  if (fill) {
    ctx.lineTo(X(t1), top + ph);
    ctx.lineTo(X(t0), top + ph);
    ctx.closePath();
    ctx.globalAlpha = 0.15;
    ctx.fillStyle = color;
    ctx.fill();
    ctx.globalAlpha = 1;
  }
  ctx.fillStyle = TEXT;
  ctx.textAlign = 'right';
  ctx.fillText(ymax.toFixed(ymax < 10 ? 1 : 0), left - 4, top + 8);
  ctx.fillText('0', left - 4, top + ph);
  ctx.textAlign = 'left';
  ctx.fillText(`${(t1 - t0).toFixed(0)} s`, left + pw - 30, h - 2);
  const last = series[series.length - 1][1];
  ctx.fillStyle = color;
  ctx.textAlign = 'right';
  ctx.fillText(`${last.toFixed(digits)} ${unit}`, left + pw, top + 9);
  ctx.textAlign = 'left';
  return { points: series.length, last, max: vmax };
}

// values: numbers. Bins from 0 to a round max near the p99; the last bin holds the rest.
export function drawHistogram(canvas, values, { color = '#3fd0c9', unit = 'ms', bins = 24 } = {}) {
  const c = prepare(canvas);
  if (!c) return { count: 0 };
  const { ctx, w, h } = c;
  const left = 6, right = 6, top = 16, bottom = 14;
  const pw = w - left - right, ph = h - top - bottom;
  if (!values.length) {
    ctx.fillStyle = TEXT;
    ctx.fillText('no ticks yet', left + 8, top + ph / 2);
    return { count: 0 };
  }
  const sorted = Float64Array.from(values).sort();
  const q = (p) => sorted[Math.min(sorted.length - 1, Math.floor(p * (sorted.length - 1) + 0.5))];
  const p50 = q(0.5), p99 = q(0.99), max = sorted[sorted.length - 1];
  const hi = niceMax(Math.max(p99 * 1.25, 1e-3));
  const counts = new Array(bins).fill(0);
  for (const v of values) counts[Math.min(bins - 1, Math.max(0, Math.floor((v / hi) * bins)))] += 1;
  const cmax = Math.max(...counts);
  const bw = pw / bins;
  ctx.fillStyle = color;
  for (let i = 0; i < bins; i++) {
    const bh = (counts[i] / cmax) * ph;
    ctx.fillRect(left + i * bw + 0.5, top + ph - bh, Math.max(1, bw - 1), bh);
  }
  const px = (v) => left + Math.min(1, v / hi) * pw;
  ctx.strokeStyle = '#f2cc60';
  ctx.beginPath();
  ctx.moveTo(px(p99) + 0.5, top - 2); ctx.lineTo(px(p99) + 0.5, top + ph);
  ctx.stroke();
  ctx.strokeStyle = AXIS;
  ctx.beginPath();
  ctx.moveTo(left, top + ph + 0.5); ctx.lineTo(left + pw, top + ph + 0.5);
  ctx.stroke();
  ctx.fillStyle = TEXT;
  ctx.fillText('0', left, h - 2);
  ctx.textAlign = 'right';
  ctx.fillText(`${hi} ${unit}`, left + pw, h - 2);
  ctx.textAlign = 'left';
  ctx.fillStyle = '#c9d4e3';
  ctx.fillText(`n ${values.length}  p50 ${p50.toFixed(2)}  p99 ${p99.toFixed(2)}  max ${max.toFixed(2)} ${unit}`, left, 10);
  return { count: values.length, p50, p99, max };
}
