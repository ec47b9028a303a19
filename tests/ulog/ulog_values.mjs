// Reads every DIR/ulog/*.ulg of a `recoil rollout --ulog` or `recoil eval
// --ulog` folder with @foxglove/ulog and checks its values against DIR/timeseries.csv:
// each topic has one message per row (sensor_combined one fewer), at t·10⁶ µs,
// holding the row's values in PX4's frames (NED world, FRD body: y and z
// negated) to float precision.
//   node tests/ulog/ulog_values.mjs DIR
import fs from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../../tools/ulog/package.json"));
const { ULog } = require("@foxglove/ulog");
const { FileReader } = require("@foxglove/ulog/node");

const dir = process.argv[2];
const fail = (what) => {
  console.error(`ulog_values: ${what}`);
  process.exit(1);
};
const lines = fs.readFileSync(path.join(dir, "timeseries.csv"), "utf8").trim().split("\n");
const header = lines[0].split(",");
const col = Object.fromEntries(header.map((h, i) => [h, i]));
const rows = lines.slice(1).map((l) => l.split(","));
const evalRun = header[0] === "policy";
const f32 = Math.fround;
let checked = 0;

const files = fs.readdirSync(path.join(dir, "ulog")).filter((f) => f.endsWith(".ulg"));
if (files.length === 0) fail(`no .ulg files in ${dir}/ulog`);
for (const file of files) {
  const ulog = new ULog(new FileReader(path.join(dir, "ulog", file)));
  await ulog.open();
  const info = ulog.header.information;
  const policy = info.get("recoil_policy"), episode = info.get("recoil_episode");
  const m = evalRun ? /^episode(\d+)$/.exec(episode) : /^env(\d+)_episode(\d+)$/.exec(episode);
  if (!m) fail(`${file}: unexpected recoil_episode '${episode}'`);
  const mine = rows.filter((r) => (evalRun ? r[0] === policy && r[col.env] === m[1] : r[col.env] === m[1] && r[col.episode] === m[2]));
  if (mine.length === 0) fail(`${file}: no rows in timeseries.csv`);
  const scenarioFile = path.join(dir, evalRun ? `scenario.${policy}.toml` : "scenario.toml");
  const maxRotor = Number(/max_rotor_speed_rad_s = ([0-9.e+-]+)/.exec(fs.readFileSync(scenarioFile, "utf8"))[1]);
  const byTopic = {};
  for await (const msg of ulog.readMessages({ includeLogs: false })) {
    if (msg.type !== 68) continue;  // 'D'
    const name = ulog.subscriptions.get(msg.msgId).name;
    (byTopic[name] ??= []).push(msg.value);
  }
  for (const topic of ["vehicle_local_position", "vehicle_attitude", "vehicle_angular_velocity", "vehicle_rates_setpoint", "actuator_motors", "recoil_shot"])
    if ((byTopic[topic] ?? []).length !== mine.length) fail(`${file}: ${topic} has ${(byTopic[topic] ?? []).length} messages, timeseries.csv ${mine.length} rows`);
  if (byTopic.sensor_combined.length !== mine.length - 1) fail(`${file}: sensor_combined has ${byTopic.sensor_combined.length} messages`);
  const v = (r, name) => Number(r[col[name]]);
  const same = (got, want, what) => {
    if (got !== f32(want)) fail(`${file}: ${what}: ulog ${got}, timeseries.csv ${want} (float ${f32(want)})`);
    ++checked;
  };
  mine.forEach((r, k) => {
    const at = `row ${k}`;
    const stamp = BigInt(Math.round(v(r, "t") * 1e6));
    const p = byTopic.vehicle_local_position[k];
    if (p.timestamp !== stamp) fail(`${file}: vehicle_local_position ${at}: timestamp ${p.timestamp}, t = ${v(r, "t")}`);
    same(p.x, v(r, "px"), `${at} x`), same(p.y, -v(r, "py"), `${at} y`), same(p.z, -v(r, "pz"), `${at} z`);
    same(p.vx, v(r, "vx"), `${at} vx`), same(p.vy, -v(r, "vy"), `${at} vy`), same(p.vz, -v(r, "vz"), `${at} vz`);
    const q = byTopic.vehicle_attitude[k].q;
    same(q[0], v(r, "qw"), `${at} q[0]`), same(q[1], v(r, "qx"), `${at} q[1]`);
    same(q[2], -v(r, "qy"), `${at} q[2]`), same(q[3], -v(r, "qz"), `${at} q[3]`);
    const w = byTopic.vehicle_angular_velocity[k].xyz;
    same(w[0], v(r, "wx"), `${at} xyz[0]`), same(w[1], -v(r, "wy"), `${at} xyz[1]`), same(w[2], -v(r, "wz"), `${at} xyz[2]`);
    const sp = byTopic.vehicle_rates_setpoint[k];
    same(sp.roll, v(r, "u_wx"), `${at} roll`), same(sp.pitch, -v(r, "u_wy"), `${at} pitch`);
    const motors = byTopic.actuator_motors[k];
    if (motors.timestamp <= stamp) fail(`${file}: actuator_motors ${at} is not stamped after the step's start`);
    for (let i = 0; i < 4; ++i) {
      const want = (v(r, `rotor_${i + 1}`) / maxRotor) ** 2;
      if (Math.abs(motors.control[i] - want) > 1e-6 * Math.max(want, 1e-3)) fail(`${file}: actuator_motors ${at} control[${i}] ${motors.control[i]}, want ${want}`);
      ++checked;
    }
    const shot = byTopic.recoil_shot[k];
    same(shot.force_n[0], v(r, "fd_x"), `${at} force_n[0]`), same(shot.force_n[1], -v(r, "fd_y"), `${at} force_n[1]`);
    same(shot.force_n[2], -v(r, "fd_z"), `${at} force_n[2]`), same(shot.trigger, v(r, "trigger"), `${at} trigger`);
  });
}
console.log(`ulog_values: ${files.length} files, ${checked} values equal to timeseries.csv`);
