// genu view: the page of a run, of runs compared side by side, or of a sweep. Reads
// window.GENU_VIEW (data.js, written by genu view) and builds the 3D views, the time
// controls, the plots and the sweep's tables; window.genuViewer exposes the state to tests.
import "uplot/dist/uPlot.min.css";
import "./style.css";
import { KneeScene, heat } from "./scene.js";
import { Figure, PALETTE } from "./plots.js";
import { channel, prepareRun, sampleAtActivity, scaleFor, shortName } from "./data.js";

const FIGURES = [
  { title: "Condylar AP (LAP, MAP)", channels: ["lateral_ap_mm", "medial_ap_mm"] },
  { title: "Axial rotation", channels: ["axial_rotation_deg"] },
  { title: "Tibiofemoral force (lateral, medial, total)", channels: ["tf_lateral_force_N", "tf_medial_force_N", "tf_total_force_N"] },
  { title: "Quadriceps force F_Q", channels: ["quadriceps_force_N"] },
  { title: "Patellofemoral force", channels: ["patellofemoral_force_N"] },
  { title: "Ligament forces", channels: (names) => names.filter((n) => /^ligament_.*_force_N$/.test(n)) },
];
const X_AXES = { activity_pct: "activity (%)", flexion_deg: "flexion (deg)", time_s: "time (s)" };

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function fmt(v, digits = 4) {
  if (v === null || v === undefined || !Number.isFinite(v)) return "–";
  return Number(v.toPrecision(digits)).toString();
}

const state = { sample: 0, forceUnit: "N", x: "activity_pct", playing: false, extra: [] };
const view = window.GENU_VIEW;
const api = (window.genuViewer = { ready: false, errors: [], scenes: [], figures: [], state });

function start() {
  const app = document.getElementById("app");
  app.textContent = "";
  if (!view || view.format !== "genu-view-1") {
    app.append(el("p", { class: "error" }, "data.js is missing or not written by genu view."));
    return;
  }
  const t0 = performance.now();
  const runs = view.runs.map(prepareRun);
  api.timings = { data_ms: t0, decode_ms: performance.now() - t0 };
  api.runs = runs;
  document.getElementById("title").textContent = view.sweep
    ? `sweep ${view.sweep.name} (${view.sweep.design}, ${view.sweep.variants.length} variants) — ${view.sweep.label}`
    : runs.map((r) => `${r.label} (${r.status})`).join("  vs  ");

  const controls = el("section", { class: "controls" });
  app.append(controls);
  if (runs.length) buildRuns(app, controls, runs);
  if (view.sweep) buildSweep(app, controls, view.sweep);
  api.ready = true;
  // Loaded: the first frame of the 3D views has been drawn after everything was built.
  requestAnimationFrame(() => requestAnimationFrame(() => {
    api.timings.scenes = api.scenes.map((s) => ({ ...s.timings, first_draw_ms: s.firstDrawMs }));
    api.loadedMs = performance.now();
  }));
}

// ---- Time: the slider, play/pause and the readout --------------------------------------------

function timeControls(controls, count, onSample, readout) {
  const slider = el("input", { type: "range", min: "0", max: String(count - 1), value: "0", id: "slider" });
  const play = el("button", { id: "play" }, "▶ play");
  const text = el("span", { id: "readout" });
  const set = (i) => {
    state.sample = i;
    slider.value = String(i);
    onSample(i);
    text.textContent = readout(i);
  };
  slider.addEventListener("input", () => set(Number(slider.value)));
  let last = 0;
  const step = (t) => {
    if (!state.playing) return;
    if (t - last > 33) {
      last = t;
      set(state.sample + 1 >= count ? 0 : state.sample + 1);
    }
    requestAnimationFrame(step);
  };
  play.addEventListener("click", () => {
    state.playing = !state.playing;
    play.textContent = state.playing ? "❚❚ pause" : "▶ play";
    if (state.playing) requestAnimationFrame(step);
  });
  controls.append(el("div", { class: "time" }, play, slider, text));
  api.setSample = set;
  api.sampleCount = count;
  set(0);
}

function unitToggle(controls, onChange) {
  const sel = el("select", { id: "force-unit" }, el("option", { value: "N" }, "forces in N"), el("option", { value: "BW" }, "forces in BW"));
  sel.addEventListener("change", () => {
    state.forceUnit = sel.value;
    onChange();
  });
  return sel;
}

// ---- Runs: 3D side by side, plots, outcomes ---------------------------------------------------

function buildRuns(app, controls, runs) {
  const views = el("section", { class: "views" });
  app.append(views);
  const legend = el("div", { class: "legend" });
  runs.forEach((run, r) => {
    const box = el("div", { class: "view" });
    const canvas = el("div", { class: "canvas" });
    box.append(el("h2", {}, run.label + (run.status === "completed" ? "" : ` — ${run.status}: ${run.reason}`)), canvas);
    views.append(box);
    const t = performance.now();
    const scene = new KneeScene(canvas, run);
    api.timings[`scene${r}_ms`] = performance.now() - t;
    api.scenes.push(scene);
    if (r === 0) {
      legend.append(colourBar("ligament force", 0, scene.bundlePeakN, "N"), colourBar("contact pressure", 0, scene.pressurePeakKPa / 1000, "MPa"));
    }
  });
  const buttons = el("div", { class: "buttons" });
  for (const v of ["sagittal", "frontal", "axial"]) {
    buttons.append(el("button", { id: `view-${v}`, onclick: () => api.scenes.forEach((s) => s.setView(v)) }, v));
  }
  controls.append(buttons, legend);

  // Each run at the sample nearest the first run's activity % (runs of different lengths).
  const sampleOf = (r, i) => (r === 0 ? i : sampleAtActivity(runs[r], channel(runs[0], "activity_pct")[i]));
  const plots = el("section", { class: "plots", id: "plots" });
  const onSample = (i) => {
    api.scenes.forEach((s, r) => s.setSample(sampleOf(r, i)));
    api.figures.forEach((f) => f.setCursor((s) => (s.run === undefined ? -1 : sampleOf(s.run, i))));
  };
  const readout = (i) => {
    const f = channel(runs[0], "flexion_deg")[i], a = channel(runs[0], "activity_pct")[i];
    return `flexion ${fmt(f, 3)}°, activity ${fmt(a, 3)} %, t = ${fmt(channel(runs[0], "time_s")[i], 3)} s`;
  };

  const names = Object.keys(runs[0].channels);
  const rebuild = () => {
    api.figures.forEach((f) => f.destroy());
    api.figures = [];
    const figures = FIGURES.map((f) => ({ title: f.title, channels: typeof f.channels === "function" ? f.channels(names) : f.channels }))
      .concat(state.extra.map((c) => ({ title: c, channels: [c] })));
    for (const fig of figures) {
      const present = fig.channels.filter((c) => runs[0].channels[c]);
      if (!present.length) continue;
      const series = [];
      let units = "";
      runs.forEach((run, r) => present.forEach((c, k) => {
        if (!run.channels[c]) return;
        const s = scaleFor(run.channels[c].units, state.forceUnit, run.body_weight_N);
        units = s.units;
        series.push({
          label: (runs.length > 1 ? `${run.label}: ` : "") + shortName(c),
          x: channel(run, state.x), y: run.channels[c].values.map((v) => v * s.k),
          color: PALETTE[k % PALETTE.length], dash: r ? [6, 4] : undefined, run: r,
        });
      }));
      api.figures.push(new Figure(plots, { title: fig.title, xLabel: X_AXES[state.x], yLabel: units, series }));
    }
    for (const o of view.overlays) api.figures.push(overlayFigure(plots, runs, o));
    onSample(state.sample);
  };

  const xSel = el("select", { id: "x-axis" }, ...Object.entries(X_AXES).map(([k, v]) => el("option", { value: k }, `against ${v}`)));
  xSel.addEventListener("change", () => { state.x = xSel.value; rebuild(); });
  const add = el("select", { id: "add-channel" }, el("option", { value: "" }, "add a plot of…"), ...names.sort().map((n) => el("option", { value: n }, n)));
  add.addEventListener("change", () => { if (add.value) { state.extra.push(add.value); add.value = ""; rebuild(); } });
  controls.append(el("div", { class: "plot-controls" }, xSel, unitToggle(controls, rebuild), add));
  timeControls(controls, runs[0].samples, onSample, readout);
  app.append(plots);
  const t = performance.now();
  rebuild();
  api.timings.plots_ms = performance.now() - t;
  app.append(outcomeTable(runs));
}

// A measured CSV column against the predicted channel, over the CSV's own x axis.
function overlayFigure(container, runs, o) {
  const series = [];
  let units = "";
  runs.forEach((run, r) => {
    if (!run.channels[o.channel] || !run.channels[o.x_name]) return;
    const s = scaleFor(run.channels[o.channel].units, state.forceUnit, run.body_weight_N);
    units = s.units;
    series.push({ label: `${run.label}: ${shortName(o.channel)} (predicted)`, x: channel(run, o.x_name),
      y: run.channels[o.channel].values.map((v) => v * s.k), color: PALETTE[r], dash: r ? [6, 4] : undefined, run: r });
  });
  const k = series.length && units === "BW" ? 1 / runs[0].body_weight_N : 1;
  series.push({ label: `${o.file}: ${o.column} (measured)`, x: o.x, y: o.y.map((v) => (v === null ? NaN : v * k)),
    color: "#000000", dash: [2, 3], points: true });
  return new Figure(container, { title: `Predicted against measured: ${o.column}`, xLabel: X_AXES[o.x_name], yLabel: units, series });
}

function colourBar(label, lo, hi, units) {
  const bar = el("canvas", { width: "120", height: "10" });
  const ctx = bar.getContext("2d");
  for (let x = 0; x < 120; x++) {
    ctx.fillStyle = `#${heat(x / 119).getHexString()}`;
    ctx.fillRect(x, 0, 1, 10);
  }
  return el("span", { class: "bar" }, `${label} ${fmt(lo, 2)} `, bar, ` ${fmt(hi, 3)} ${units}`);
}

function outcomeTable(runs) {
  const table = el("table", { class: "outcomes", id: "outcomes" });
  table.append(el("tr", {}, el("th", {}, "outcome"), ...runs.map((r) => el("th", {}, r.label)), el("th", {}, "units")));
  for (const o of runs[0].outcomes) {
    table.append(el("tr", { title: o.description }, el("td", {}, o.name),
      ...runs.map((r) => el("td", { class: "num" }, fmt((r.outcomes.find((p) => p.name === o.name) || {}).value))), el("td", {}, o.units)));
  }
  return el("section", {}, el("h2", {}, "Outcomes"), table);
}

// ---- Sweeps: variants, pickers, overlays, outcome table, main effects ------------------------

function buildSweep(app, controls, sw) {
  const n = sw.variants.length;
  // A categorical factor's value is its level's index: show the level's name.
  const labels = sw.factor_labels || sw.factor_names.map(() => []);
  const factorText = (j, x, digits) => (labels[j] && labels[j].length && labels[j][x] !== undefined ? labels[j][x] : fmt(x, digits));
  const label = (v) => `#${v.index} ` + sw.factor_names.map((f, j) => `${f.split(".").pop()}=${factorText(j, v.factors[j])}`).join(", ");
  const selected = new Set(sw.variants.filter((v) => v.status === "completed").slice(0, 3).map((v) => v.index));
  const P = sw.channel_points;
  const axis = Array.from({ length: P }, (_, p) => (100 * p) / Math.max(1, P - 1));
  const plots = el("section", { class: "plots", id: "plots" });
  api.sweepSelected = selected;

  const rebuild = () => {
    api.figures.forEach((f) => f.destroy());
    api.figures = [];
    const names = Object.keys(sw.channels);
    for (const fig of FIGURES) {
      const present = (typeof fig.channels === "function" ? fig.channels(names) : fig.channels).filter((c) => sw.channels[c]);
      if (!present.length || !selected.size) continue;
      const series = [];
      let units = "";
      [...selected].sort((a, b) => a - b).forEach((vi, r) => present.forEach((c, k) => {
        const s = scaleFor(sw.channels[c].units, state.forceUnit, sw.body_weight_N);
        units = s.units;
        const x = state.x === "flexion_deg" && sw.channels.flexion_deg ? sw.channels.flexion_deg.values[vi] : axis;
        series.push({ label: `${label(sw.variants[vi])}${present.length > 1 ? ": " + shortName(c) : ""}`, x,
          y: sw.channels[c].values[vi].map((v) => (v === null ? NaN : v * s.k)),
          color: PALETTE[(present.length > 1 ? k : r) % PALETTE.length], dash: present.length > 1 && r ? [2 + 4 * r, 3] : undefined, run: r });
      }));
      api.figures.push(new Figure(plots, { title: fig.title, xLabel: X_AXES[state.x === "flexion_deg" ? "flexion_deg" : "activity_pct"], yLabel: units, series }));
    }
    api.figures.forEach((f) => f.setCursor((s) => (s.run === undefined ? -1 : state.sample)));
    renderTable();
  };

  // Pick a variant by its factor values.
  const pickers = sw.factor_names.map((f, j) => {
    const values = [...new Set(sw.variants.map((v) => v.factors[j]))].sort((a, b) => a - b);
    return el("select", { class: "factor", "data-factor": f }, ...values.map((v) => el("option", { value: String(v) }, `${f} = ${factorText(j, v, 6)}`)));
  });
  const pick = el("button", { id: "pick", onclick: () => {
    const want = pickers.map((p) => Number(p.value));
    const v = sw.variants.find((v) => v.factors.every((x, j) => Math.abs(x - want[j]) <= 1e-9 * Math.max(1, Math.abs(x))));
    if (v) { selected.add(v.index); rebuild(); }
  } }, "overlay this variant");
  const clear = el("button", { onclick: () => { selected.clear(); rebuild(); } }, "clear overlays");
  const xSel = el("select", { id: "x-axis" }, el("option", { value: "activity_pct" }, "against activity (%)"), el("option", { value: "flexion_deg" }, "against flexion (deg)"));
  xSel.addEventListener("change", () => { state.x = xSel.value; rebuild(); });
  controls.append(el("div", { class: "pickers" }, ...pickers, pick, clear), el("div", { class: "plot-controls" }, xSel, unitToggle(controls, rebuild)));
  if (P > 0) {
    timeControls(controls, P, (p) => api.figures.forEach((f) => f.setCursor((s) => (s.run === undefined ? -1 : p))),
      (p) => `activity ${fmt(axis[p], 3)} % (channels resampled over activity %)`);
  } else {
    controls.append(el("p", {}, "This sweep stored outcomes only (output = \"outcomes\"): no curves to plot."));
  }
  app.append(el("p", { class: "note" }, "A sweep file holds each variant's channels resampled over activity %, not its poses: the 3D view is for run files (genu view on a genu simulate result)."));
  app.append(plots);

  // The outcome table, sortable by any column.
  const cols = [{ name: "variant", get: (v) => v.index }, { name: "status", get: (v) => v.status }]
    .concat(sw.factor_names.map((f, j) => ({ name: f, get: (v) => v.factors[j], show: (x) => factorText(j, x), factor: true })))
    .concat(sw.outcome_names.map((o, k) => ({ name: `${o} (${sw.outcome_units[k]})`, get: (v) => v.outcomes[k] })));
  let sortCol = 0, sortDir = 1;
  const table = el("table", { class: "outcomes", id: "variants" });
  const renderTable = () => {
    table.textContent = "";
    table.append(el("tr", {}, el("th", {}, "overlay"), ...cols.map((c, ci) => el("th", { class: c.factor ? "factor" : "", onclick: () => {
      sortDir = sortCol === ci ? -sortDir : 1;
      sortCol = ci;
      renderTable();
    } }, c.name + (ci === sortCol ? (sortDir > 0 ? " ▲" : " ▼") : "")))));
    const key = (v) => { const x = cols[sortCol].get(v); return x === null ? Infinity : x; };
    const rows = [...sw.variants].sort((a, b) => (key(a) < key(b) ? -sortDir : key(a) > key(b) ? sortDir : a.index - b.index));
    for (const v of rows) {
      const box = el("input", { type: "checkbox" });
      box.checked = selected.has(v.index);
      box.addEventListener("change", () => { if (box.checked) selected.add(v.index); else selected.delete(v.index); rebuild(); });
      table.append(el("tr", { class: "variant", "data-variant": String(v.index), title: v.reason }, el("td", {}, box),
        ...cols.map((c) => { const x = c.get(v); return el("td", { class: typeof x === "number" ? "num" : "" }, c.show ? c.show(x) : typeof x === "number" ? fmt(x) : x); })));
    }
  };
  api.sortVariants = (ci) => { sortDir = sortCol === ci ? -sortDir : 1; sortCol = ci; renderTable(); };
  app.append(el("section", {}, el("h2", {}, `Variants (${n})`), el("div", { class: "scroll" }, table)));
  app.append(mainEffects(sw));
  rebuild();
}

// Main effects (as genu summarize computes them): the mean outcome per factor level.
function mainEffects(sw) {
  const box = el("section", { id: "main-effects" }, el("h2", {}, "Main effects"));
  const preferred = ["peak_tibiofemoral_force_BW", "peak_quadriceps_force_BW"].find((o) => sw.outcome_names.includes(o)) || sw.outcome_names[0];
  const sel = el("select", { id: "effect-outcome" }, ...sw.outcome_names.map((o) => el("option", { value: o }, o)));
  sel.value = preferred;
  const figs = el("div", { class: "plots" });
  const ranges = el("table", { class: "outcomes" });
  const figures = [];
  const draw = () => {
    figures.splice(0).forEach((f) => f.destroy());
    ranges.textContent = "";
    const effects = sw.main_effects.filter((e) => e.outcome === sel.value);
    ranges.append(el("tr", {}, el("th", {}, "factor"), el("th", {}, "range of the level means")));
    for (const e of [...effects].sort((a, b) => (b.range ?? -1) - (a.range ?? -1))) {
      ranges.append(el("tr", {}, el("td", {}, e.factor), el("td", { class: "num" }, fmt(e.range))));
      figures.push(new Figure(figs, { title: e.factor, xLabel: e.factor.split(".").pop(), yLabel: sel.value,
        series: [{ label: `mean ${sel.value}`, x: e.level, y: e.mean.map((v) => (v === null ? NaN : v)), color: PALETTE[0], points: true }] }));
    }
  };
  sel.addEventListener("change", draw);
  box.append(sel, ranges, figs);
  draw();
  return box;
}

window.addEventListener("error", (e) => api.errors.push(String(e.message)));
try {
  start();
} catch (e) {
  api.errors.push(String(e && e.stack ? e.stack : e));
  document.getElementById("app").append(el("p", { class: "error" }, `genu view failed: ${e}`));
  throw e;
}
