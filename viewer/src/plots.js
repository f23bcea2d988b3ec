// Small time plots on a 2-D canvas: the curves are drawn once into an offscreen canvas,
// and each animation frame only copies it and draws the cursor.

export class TimePlot {
  // t: times; curves: [{values, color, width}]; refs: [{value, color}] (dashed lines);
  // scale multiplies every value for display; mark: a time drawn as a red line (a failure).
  constructor(canvas, { t, curves, refs = [], scale = 1, mark = null, zeroLine = false, onSeek = null }) {
    this.canvas = canvas;
    this.t = t;
    this.curves = curves;
    this.refs = refs;
    this.scale = scale;
    this.mark = mark;
    this.zeroLine = zeroLine;
    this.back = document.createElement('canvas');
    this.cursor = 0;
    this.range();
    if (onSeek) {
      const seek = (e) => {
        const r = canvas.getBoundingClientRect();
        const f = (e.clientX - r.left - this.box.x0) / (this.box.x1 - this.box.x0);
        onSeek(this.t0 + Math.min(1, Math.max(0, f)) * (this.t1 - this.t0));
      };
      canvas.addEventListener('pointerdown', (e) => {
        canvas.setPointerCapture(e.pointerId);
        seek(e);
      });
      canvas.addEventListener('pointermove', (e) => {
        if (canvas.hasPointerCapture(e.pointerId)) seek(e);
      });
    }
  }

  range() {
    let lo = Infinity, hi = -Infinity;
    const use = (v) => {
      if (v === null || !Number.isFinite(v)) return;
      v *= this.scale;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    };
    for (const c of this.curves) for (const v of c.values) use(v);
    for (const r of this.refs) use(r.value);
    if (this.zeroLine) use(0);
    if (!(hi > lo)) {
      const m = Number.isFinite(lo) ? lo : 0;
      lo = m - 1;
      hi = m + 1;
    }
    const pad = 0.08 * (hi - lo);
    this.lo = lo - pad;
    this.hi = hi + pad;
    this.t0 = this.t[0];
    this.t1 = this.t[this.t.length - 1] > this.t0 ? this.t[this.t.length - 1] : this.t0 + 1;
  }

  layout() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(50, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(40, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width === w && this.canvas.height === h && this.drawn) return;
    this.canvas.width = this.back.width = w;
    this.canvas.height = this.back.height = h;
    this.dpr = dpr;
    this.box = { x0: 46, x1: this.canvas.clientWidth - 6, y0: 6, y1: this.canvas.clientHeight - 18 };
    this.drawBack();
    this.drawn = true;
  }

  X(t) { return this.box.x0 + (t - this.t0) / (this.t1 - this.t0) * (this.box.x1 - this.box.x0); }
  Y(v) { return this.box.y1 - (v * this.scale - this.lo) / (this.hi - this.lo) * (this.box.y1 - this.box.y0); }

  drawBack() {
    const g = this.back.getContext('2d');
    const { x0, x1, y0, y1 } = this.box;
    g.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    g.clearRect(0, 0, this.back.width, this.back.height);
    g.fillStyle = '#fff';
    g.fillRect(x0, y0, x1 - x0, y1 - y0);
    g.strokeStyle = '#c9d1da';
    g.lineWidth = 1;
    g.strokeRect(x0 + 0.5, y0 + 0.5, x1 - x0 - 1, y1 - y0 - 1);
    g.fillStyle = '#5b6775';
    g.font = '10px system-ui, sans-serif';
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    for (const v of niceTicks(this.lo, this.hi, 4)) {
      const y = this.Y(v / this.scale);
      if (y < y0 - 0.5 || y > y1 + 0.5) continue;
      g.fillText(formatTick(v), x0 - 4, y);
      g.strokeStyle = '#eef1f4';
      g.beginPath();
      g.moveTo(x0 + 1, Math.round(y) + 0.5);
      g.lineTo(x1 - 1, Math.round(y) + 0.5);
      g.stroke();
    }
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (const t of niceTicks(this.t0, this.t1, 6)) g.fillText(formatTick(t) + (t === 0 ? ' s' : ''), this.X(t), y1 + 3);
    if (this.zeroLine) {
      g.strokeStyle = '#9aa5b1';
      g.beginPath();
      g.moveTo(x0, this.Y(0) + 0.5);
      g.lineTo(x1, this.Y(0) + 0.5);
      g.stroke();
    }
    g.save();
    g.beginPath();
    g.rect(x0, y0, x1 - x0, y1 - y0);
    g.clip();
    for (const r of this.refs) {
      g.strokeStyle = r.color;
      g.setLineDash([5, 4]);
      g.lineWidth = 1.2;
      g.beginPath();
      g.moveTo(x0, this.Y(r.value));
      g.lineTo(x1, this.Y(r.value));
      g.stroke();
    }
    g.setLineDash([]);
    for (const c of this.curves) {
      g.strokeStyle = c.color;
      g.lineWidth = c.width || 1.5;
      g.beginPath();
      let pen = false;
      // At most about two points per pixel column.
      const step = Math.max(1, Math.floor(this.t.length / ((x1 - x0) * 2)));
      for (let i = 0; i < this.t.length; i += step) {
        const v = c.values[i];
        if (v === null || !Number.isFinite(v)) { pen = false; continue; }
        const x = this.X(this.t[i]), y = this.Y(v);
        if (pen) g.lineTo(x, y); else g.moveTo(x, y);
        pen = true;
      }
      const last = this.t.length - 1;
      if (pen && last % step !== 0 && Number.isFinite(c.values[last])) g.lineTo(this.X(this.t[last]), this.Y(c.values[last]));
      g.stroke();
    }
    if (this.mark !== null) {
      g.strokeStyle = '#b3261e';
      g.lineWidth = 2;
      g.beginPath();
      g.moveTo(this.X(this.mark), y0);
      g.lineTo(this.X(this.mark), y1);
      g.stroke();
    }
    g.restore();
  }

  // Draws the plot with its cursor at sample i.
  draw(i) {
    this.layout();
    const g = this.canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, this.canvas.width, this.canvas.height);
    g.drawImage(this.back, 0, 0);
    g.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    const x = this.X(this.t[i]);
    g.strokeStyle = '#1d2733';
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(Math.round(x) + 0.5, this.box.y0);
    g.lineTo(Math.round(x) + 0.5, this.box.y1);
    g.stroke();
    for (const c of this.curves) {
      const v = c.values[i];
      if (v === null || !Number.isFinite(v)) continue;
      g.fillStyle = c.color;
      g.beginPath();
      g.arc(x, this.Y(v), 3, 0, 2 * Math.PI);
      g.fill();
    }
  }
}

function niceTicks(lo, hi, count) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  const raw = span / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(Math.abs(v) < 1e-12 * span ? 0 : v);
  return out;
}

function formatTick(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-3) return v.toExponential(1);
  return String(Number(v.toPrecision(4)));
}
