// Decoding of the page's data (window.GENU_VIEW, written by genu view: results/view_export.h,
// sweep/sweep_view.h): base64 typed arrays, channel lookups, units.

export function decode(base64, Type) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  return new Type(bytes.buffer, 0, bytes.byteLength / Type.BYTES_PER_ELEMENT);
}

// A run with its typed arrays decoded once.
export function prepareRun(run) {
  run.pose = {};
  for (const [body, b64] of Object.entries(run.poses_f32)) run.pose[body] = decode(b64, Float32Array);
  run.ligaments.ends = decode(run.ligaments.ends_f32, Float32Array);
  run.fibres.lines = decode(run.fibres.lines_f32, Float32Array);
  run.fibres.tangents = decode(run.fibres.tangents_f32, Float32Array);
  for (const m of run.meshes) m.triangles = decode(m.triangles_f32, Float32Array);
  for (const p of run.patches) {
    p.cloud = decode(p.cloud_f32, Float32Array);
    p.offsets = decode(p.offsets_u32, Uint32Array);
    p.index = decode(p.index_u32, Uint32Array);
    p.kPa = decode(p.kPa_u16, Uint16Array);
  }
  return run;
}

export function channel(run, name) {
  const c = run.channels[name];
  return c ? c.values : null;
}

// The sample of `run` nearest activity % `pct` (runs of different lengths share one slider).
export function sampleAtActivity(run, pct) {
  const a = channel(run, "activity_pct");
  if (!a) return 0;
  let best = 0;
  for (let i = 1; i < a.length; i++) if (Math.abs(a[i] - pct) < Math.abs(a[best] - pct)) best = i;
  return best;
}

// Forces in N or in body weights.
export function scaleFor(units, forceUnit, bodyWeightN) {
  if (units === "N" && forceUnit === "BW" && bodyWeightN > 0) return { k: 1 / bodyWeightN, units: "BW" };
  return { k: 1, units };
}

export function shortName(channelName) {
  return channelName.replace(/^ligament_/, "").replace(/_force_N$/, "").replace(/_N$/, "");
}
