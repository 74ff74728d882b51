// Figures of channels against flexion or activity % (uPlot), each with a cursor that follows
// the time slider: a vertical line at the current sample's x and a dot on every series.
import uPlot from "uplot";

export const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
  "#17becf", "#bcbd22", "#7f7f7f"];

// Series with their own x arrays on one table: the union of the x values, sorted, with null
// where a series has no sample (uPlot wants one x array).
function align(series) {
  const xs = new Set();
  for (const s of series) for (const x of s.x) if (Number.isFinite(x)) xs.add(x);
  const x = Float64Array.from(xs).sort();
  const at = new Map();
  x.forEach((v, i) => at.set(v, i));
  const columns = series.map((s) => {
    const col = new Array(x.length).fill(null);
    s.x.forEach((xv, i) => {
      if (Number.isFinite(xv) && Number.isFinite(s.y[i])) col[at.get(xv)] = s.y[i];
    });
    return col;
  });
  return [Array.from(x), ...columns];
}

export class Figure {
  // series: [{label, x, y, color, dash, cursor: true if it follows the slider}]
  constructor(container, { title, xLabel, yLabel, series }) {
    this.title = title;
    this.series = series;
    this.cursor = series.map(() => -1);  // the sample index each series is at
    this.cursorX = NaN;
    const el = document.createElement("div");
    el.className = "figure";
    container.appendChild(el);
    this.el = el;
    const finite = series.flatMap((s) => Array.from(s.x).filter(Number.isFinite));
    const xmin = Math.min(...finite), xmax = Math.max(...finite);
    const self = this;
    this.plot = new uPlot(
      {
        title,
        width: 420,
        height: 250,
        scales: { x: { time: false, range: () => [xmin, xmax > xmin ? xmax : xmin + 1] } },
        axes: [{ label: xLabel }, { label: yLabel, size: 60 }],
        legend: { show: true, live: false },
        cursor: { show: false },
        series: [
          {},
          ...series.map((s) => ({
            label: s.label,
            stroke: s.color,
            dash: s.dash,
            width: s.width || 1.5,
            spanGaps: true,
            points: { show: s.points || false, size: 6, fill: s.color },
          })),
        ],
        hooks: { draw: [(u) => self.drawCursor(u)] },
      },
      align(series),
      el,
    );
    el.dataset.series = String(series.length);
  }

  drawCursor(u) {
    const ctx = u.ctx;
    let lineX = null;
    ctx.save();
    this.series.forEach((s, k) => {
      const i = this.cursor[k];
      if (i < 0 || !Number.isFinite(s.x[i]) || !Number.isFinite(s.y[i])) return;
      const px = u.valToPos(s.x[i], "x", true), py = u.valToPos(s.y[i], "y", true);
      if (lineX === null) lineX = px;
      ctx.fillStyle = s.color;
      ctx.beginPath();
      ctx.arc(px, py, 4 * devicePixelRatio, 0, 2 * Math.PI);
      ctx.fill();
    });
    if (lineX !== null) {
      ctx.strokeStyle = "rgba(0,0,0,0.45)";
      ctx.lineWidth = devicePixelRatio;
      ctx.beginPath();
      ctx.moveTo(lineX, u.bbox.top);
      ctx.lineTo(lineX, u.bbox.top + u.bbox.height);
      ctx.stroke();
    }
    ctx.restore();
  }

  // indexOf(series) => the sample index that series is at now (or -1).
  setCursor(indexOf) {
    this.cursor = this.series.map(indexOf);
    const k = this.series.findIndex((s, k) => this.cursor[k] >= 0 && Number.isFinite(s.x[this.cursor[k]]));
    this.cursorX = k >= 0 ? this.series[k].x[this.cursor[k]] : NaN;
    this.plot.redraw(false);
  }

  destroy() {
    this.plot.destroy();
    this.el.remove();
  }
}
