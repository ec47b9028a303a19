// The plots: e_x, pitch and commanded thrust of the episode in uPlot, the
// warning shaded, the shot and the time shown as lines; a click seeks.
import uPlot from 'uplot';
import { data, dt, $, track, auxAt, pitchDeg } from './data.js';

// `slots` gives each policy's colour; `seek(t)` moves the page to a time.
export function makePlots({ state, slots, seek }) {
  const plotDefs = [
    { id: 'plot-ex', title: 'e_x (m)', value: (t, k) => t.pose[k * 7] },
    { id: 'plot-pitch', title: 'pitch (deg)', value: (t, k) => pitchDeg(t, k) },
    { id: 'plot-thrust', title: 'commanded thrust u_thrust (N)', value: (t, k) => auxAt(t, k, 'u_thrust') },
  ];
  let plots = [];
  function cursorPlugin() {
    return {
      hooks: {
        draw: [(u) => {
          const ctx = u.ctx;
          const followed = track(state.followed, state.episode);
          const line = (t, color, dash) => {
            const x = u.valToPos(t, 'x', true);
            if (!Number.isFinite(x)) return;
            ctx.save();
            ctx.strokeStyle = color;
            ctx.lineWidth = 1.5 * devicePixelRatio;
            ctx.setLineDash(dash);
            ctx.beginPath();
            ctx.moveTo(x, u.bbox.top);
            ctx.lineTo(x, u.bbox.top + u.bbox.height);
            ctx.stroke();
            ctx.restore();
          };
          if (followed && followed.warning >= 0) {
            const x0 = u.valToPos(followed.t0_s + followed.warning * dt, 'x', true);
            const off = followed.shot >= 0 ? followed.shot : followed.warning;
            const x1 = u.valToPos(followed.t0_s + off * dt, 'x', true);
            ctx.save();
            ctx.fillStyle = 'rgba(255, 60, 40, 0.12)';
            ctx.fillRect(x0, u.bbox.top, Math.max(1, x1 - x0), u.bbox.height);
            ctx.restore();
          }
          if (followed && followed.shot >= 0) line(followed.t0_s + followed.shot * dt, '#58b8ff', [4, 3]);
          line(state.time, '#ffffff', []);
        }],
      },
    };
  }
  function buildPlots() {
    for (const p of plots) p.destroy();
    plots = [];
    const n = Math.max(...data.policies.map((_, p) => (track(p, state.episode) || { n: 0 }).n), 1);
    const x = Array.from({ length: n }, (_, k) => k * dt);
    for (const def of plotDefs) {
      const el = $(def.id);
      const series = [{}];
      const columns = [x];
      data.policies.forEach((name, p) => {
        const t = track(p, state.episode);
        const column = new Array(n).fill(null);
        if (t) for (let k = 0; k < t.n; ++k) column[k] = def.value(t, k);
        columns.push(column);
        series.push({ label: name, stroke: slots[p].color, width: 1.5, show: state.visible[p], value: (u, v) => (v == null ? '–' : v.toFixed(3)) });
      });
      // As in the figures, a lost policy does not set the range: its curve leaves the plot.
      const keep = data.policies.map((_, p) => track(p, state.episode)).filter((t) => t && !t.lost);
      let lo = Infinity, hi = -Infinity;
      for (const t of keep.length ? keep : data.policies.map((_, p) => track(p, state.episode)).filter(Boolean))
        for (let k = 0; k < t.n; ++k) {
          const v = def.value(t, k);
          if (Number.isFinite(v)) (lo = Math.min(lo, v)), (hi = Math.max(hi, v));
        }
      const pad = Math.max(1e-3, 0.08 * (hi - lo));
      const range = Number.isFinite(lo) ? [lo - pad, hi + pad] : [-1, 1];
      const u = new uPlot({
        title: def.title,
        width: Math.max(200, el.clientWidth),
        height: 150,
        series,
        scales: { x: { time: false }, y: { range: () => range } },
        axes: [
          { stroke: '#8a93a0', grid: { stroke: '#262c35' }, ticks: { stroke: '#2c323c' }, label: 't (s)', labelSize: 16, size: 30 },
          { stroke: '#8a93a0', grid: { stroke: '#262c35' }, ticks: { stroke: '#2c323c' }, size: 46 },
        ],
        legend: { show: true, live: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
        plugins: [cursorPlugin()],
      }, columns, el);
      u.over.addEventListener('click', (e) => seek(u.posToVal(e.offsetX, 'x')));
      plots.push(u);
    }
  }
  function redrawPlots() {
    for (const u of plots) u.redraw(false, false);
  }
  function resizePlots() {
    plotDefs.forEach((def, i) => plots[i] && plots[i].setSize({ width: Math.max(200, $(def.id).clientWidth), height: 150 }));
  }
  function showSeries(p, on) {
    for (const u of plots) u.setSeries(p + 1, { show: on });
  }
  return { buildPlots, redrawPlots, resizePlots, showSeries };
}
