// The data block recoil writes into the page (core/src/output/replay.cpp),
// decoded: per policy and episode a track with its pose (float32: px py pz qw
// qx qy qz, world frame, z up, quaternion body → world) and the rest as int16
// × a per-channel scale, and the few readers the rest of the page uses.
export const data = JSON.parse(document.getElementById('recoil-data').textContent);
export const dt = data.dt_s;
export const AUX = Object.fromEntries(data.aux_channels.map((name, i) => [name, i]));
export const AUXN = data.aux_channels.length;
// Policy colours keep clear of the jet's blue, the trigger's red, the set point's green and the cannon axis's yellow.
export const COLORS = ['#ff8c42', '#b388ff', '#2ed3c6', '#ff6fa8', '#d9e36a', '#9ad0ff', '#c8a27a', '#e0e0e0'];
export const $ = (id) => document.getElementById(id);

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

// ---- The tracks: policy × episode ----
export const tracks = data.tracks.map((t) => ({
  ...t,
  pose: decode(t.pose, Float32Array),
  aux: decode(t.aux, Int16Array),
  end_s: t.t0_s + t.n * dt,  // a lost airframe is gone from here on
}));
const trackOf = new Map(tracks.map((t) => [`${t.policy}/${t.episode}`, t]));
export const track = (policy, episode) => trackOf.get(`${policy}/${episode}`);
export const auxAt = (t, k, name) => t.aux[k * AUXN + AUX[name]] * data.aux_scale[AUX[name]];
export function pitchDeg(t, k) {
  const o = k * 7 + 3, w = t.pose[o], x = t.pose[o + 1], y = t.pose[o + 2], z = t.pose[o + 3];
  const r20 = 2 * (x * z - w * y);  // the ZYX pitch, as the evaluation computes it
  return (Math.asin(Math.max(-1, Math.min(1, -r20))) * 180) / Math.PI;
}
export const fmt = (v, d = 2) => (Number.isFinite(v) ? v.toFixed(d) : '–');
