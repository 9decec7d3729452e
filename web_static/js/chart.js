// A small line chart on a 2D canvas: series of (sim time, value) with shared axes, "nice" tick
// steps, a legend, and crisp lines at any device pixel ratio.

function niceStep(range, ticks) {
  const raw = range / Math.max(1, ticks);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const f = raw / mag;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

function fmt(v) {
  if (Math.abs(v) >= 1000) return `${(v / 1000).toFixed(v % 1000 === 0 ? 0 : 1)}k`;
  return Number.isInteger(v) ? String(v) : v.toFixed(1);
}

export class LineChart {
  // series: [{key, label, colour}]
  constructor(canvas, series) {
    this.canvas = canvas;
    this.series = series.map((s) => ({ ...s, points: [] }));
    this.pending = false;
    new ResizeObserver(() => this.draw()).observe(canvas);
  }

  clear() {
    for (const s of this.series) s.points = [];
    this.schedule();
  }

  // Adds a sample; samples must advance in time (older or equal ones are ignored, so a replayed
  // event history does not draw twice).
  add(t, values) {
    for (const s of this.series) {
      const v = values[s.key];
      if (typeof v !== 'number' || !Number.isFinite(v)) continue;
      const last = s.points[s.points.length - 1];
      if (last && t <= last[0]) {
        if (t === last[0]) last[1] = v;
        continue;
      }
      s.points.push([t, v]);
      if (s.points.length > 4000) s.points.splice(0, s.points.length - 4000);
    }
    this.schedule();
  }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  draw() {
    const c = this.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(c.clientWidth * dpr));
    const h = Math.max(1, Math.round(c.clientHeight * dpr));
    if (c.width !== w || c.height !== h) {
      c.width = w;
      c.height = h;
    }
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const W = c.clientWidth;
    const H = c.clientHeight;
    g.clearRect(0, 0, W, H);
    const pad = { l: 42, r: 10, t: 18, b: 22 };
    const all = this.series.flatMap((s) => s.points);
    g.font = '11px system-ui, sans-serif';
    g.fillStyle = '#8b97a6';
    if (all.length === 0) {
      g.fillText('no samples yet', pad.l, H / 2);
      return;
    }
    let t0 = Math.min(...all.map((p) => p[0]));
    let t1 = Math.max(...all.map((p) => p[0]));
    if (t1 - t0 < 1e-6) t1 = t0 + 1;
    let v1 = Math.max(...all.map((p) => p[1]));
    const v0 = 0;
    if (v1 <= v0) v1 = v0 + 1;
    const yStep = niceStep(v1 - v0, 4);
    v1 = Math.ceil(v1 / yStep) * yStep;
    const xStep = niceStep(t1 - t0, 5);
    t0 = Math.floor(t0 / xStep) * xStep;
    const X = (t) => pad.l + ((t - t0) / (t1 - t0)) * (W - pad.l - pad.r);
    const Y = (v) => H - pad.b - ((v - v0) / (v1 - v0)) * (H - pad.t - pad.b);

    g.strokeStyle = '#2c3440';
    g.lineWidth = 1;
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    for (let v = v0; v <= v1 + 1e-9; v += yStep) {
      const y = Math.round(Y(v)) + 0.5;
      g.beginPath();
      g.moveTo(pad.l, y);
      g.lineTo(W - pad.r, y);
      g.stroke();
      g.fillText(fmt(v), pad.l - 4, y);
    }
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (let t = t0; t <= t1 + 1e-9; t += xStep) {
      if (t < t0) continue;
      g.fillText(`${fmt(t)}s`, X(t), H - pad.b + 4);
    }

    let lx = pad.l;
    g.textAlign = 'left';
    for (const s of this.series) {
      if (s.points.length === 0) continue;
      g.strokeStyle = s.colour;
      g.lineWidth = 1.8;
      g.beginPath();
      s.points.forEach(([t, v], i) => (i ? g.lineTo(X(t), Y(v)) : g.moveTo(X(t), Y(v))));
      g.stroke();
      g.fillStyle = s.colour;
      g.fillRect(lx, 4, 10, 3);
      g.fillStyle = '#dbe2ea';
      g.fillText(s.label, lx + 14, 0);
      lx += 20 + g.measureText(s.label).width + 12;
    }
  }
}
