// `recoil sitl` flown by the stand-in for PX4 (tools/px4/standin.mjs), 10 s
// of simulated time through a shot, on a free port:
//   - lockstep holds: no HIL_SENSOR before the answer to the previous one
//     (the stand-in holds some answers back to give a wrong server the chance),
//     one answer per sensor message, the clock steps by exactly one IMU period;
//   - node-mavlink decodes every frame, and each field equals recoil's state
//     in timeseries.csv to float precision;
//   - two runs give the same bytes;
//   - the trajectory equals `recoil rollout` of the same loop (the fixture
//     controller px4_standin) to 1e-6 m;
//   - with --ulog, the flight log that @foxglove/ulog reads equals timeseries.csv;
//   - the lockstep speed over real time is printed.
//   node sitl_standin.mjs RECOIL SOURCE_DIR WORK_DIR
import fs from 'node:fs'
import path from 'node:path'
import assert from 'node:assert/strict'
import { execFileSync } from 'node:child_process'
import dgram from 'node:dgram'
import { flySitl, readCsv, STANDIN_LOOP } from './sitl_run.mjs'
import { decodeAll } from '../../tools/px4/mavlink_common.mjs'

const [recoil, source, work] = process.argv.slice(2)
fs.rmSync(work, { recursive: true, force: true })
fs.mkdirSync(work, { recursive: true })
const scenario = path.join(source, 'tests/px4/standin_loop.toml')
const dt_s = 0.004, steps = 2500
const gravity = 9.81

// ---- lockstep, with every 250th answer held back 20 ms; the warning also by UDP ----
const udp = dgram.createSocket({ type: 'udp4', recvBufferSize: 1 << 22 })
const datagrams = []
udp.on('message', (d) => datagrams.push(d))
await new Promise((resolve) => udp.bind(0, '127.0.0.1', resolve))
const first = await flySitl(recoil, source, scenario, path.join(work, 'run1'),
  [...STANDIN_LOOP, '--trace', path.join(work, 'trace1.jsonl'), '--hold-every', '250', '--hold-ms', '20'],
  { sitlArgs: ['--warning-udp', String(udp.address().port)] })
await new Promise((resolve) => setTimeout(resolve, 200))
udp.close()
assert.equal(first.code, 0, `recoil sitl failed: ${first.stderr}`)
const s = first.standin
assert.deepEqual(s.violations, [], 'lockstep broken')
assert.equal(s.sensors, steps)
assert.equal(s.replies, steps)
assert.deepEqual(s.time_steps_us, [dt_s * 1e6], 'the clock moves by one IMU period per answer')
assert.equal(s.invalid, 0, 'node-mavlink found a CRC failure')
assert.equal(s.unknown, 0)
assert.deepEqual(s.by_name, { HEARTBEAT: 1, HIL_SENSOR: steps, HIL_GPS: steps / 25, HIL_STATE_QUATERNION: steps, NAMED_VALUE_FLOAT: steps })
console.log(`lockstep: ${s.sensors} HIL_SENSOR, ${s.replies} answers, no sensor message before its answer (10 answers held 20 ms)`)

// ---- every field against the state ----
const rows = readCsv(path.join(work, 'run1/timeseries.csv'))
assert.equal(rows.length, steps)
const trace = fs.readFileSync(path.join(work, 'trace1.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l))
const f32 = Math.fround
// Equal numbers, +0 and −0 alike (−y of a zero is −0 here, the wire's rounding may give +0).
const same = (got, want, what) => assert.deepEqual(got.map((x) => x + 0), want.map((x) => x + 0), what)
// Float precision (1e-6 relative) plus `tol`; `rel` 0 for the integer fields, to their rounding alone.
const close = (got, want, what, tol = 0, rel = 1e-6) => {
  assert.ok(Math.abs(got - want) <= tol + rel * Math.abs(want), `${what}: ${got} vs ${want}`)
}
// Body to world (recoil's frames) applied to the world vector's inverse: R^T v.
const toBody = (q, v) => {
  const [w, x, y, z] = q
  const R = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
             [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
             [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
  return [0, 1, 2].map((j) => R[0][j] * v[0] + R[1][j] * v[1] + R[2][j] * v[2])
}
const lat0 = 47.397742, lon0 = 8.545594, alt0 = 488.0, earth = 6378137.0
let step = -1, checked = 0
for (const m of trace) {
  if (m.name === 'HIL_SENSOR') step++
  if (step < 0) continue
  const r = rows[step]
  const f = m.fields
  const t_us = 1e6 + Math.round(r.t * 1e6)
  const q = [r.qw, r.qx, r.qy, r.qz]
  if (m.name === 'HIL_SENSOR' || m.name === 'HIL_STATE_QUATERNION' || m.name === 'HIL_GPS') assert.equal(f.time_usec, t_us)
  if (m.name === 'HIL_SENSOR') {
    same([f.xgyro, f.ygyro, f.zgyro], [f32(r.wx), f32(-r.wy), f32(-r.wz)], `gyro at step ${step}`)
    const prev = step > 0 ? rows[step - 1] : r
    const a = [(r.vx - prev.vx) / dt_s, (r.vy - prev.vy) / dt_s, (r.vz - prev.vz) / dt_s + gravity]
    const sf = toBody(q, a)
    close(f.xacc, sf[0], `xacc ${step}`, 1e-6); close(f.yacc, -sf[1], `yacc ${step}`, 1e-6); close(f.zacc, -sf[2], `zacc ${step}`, 1e-6)
    const mag = toBody(q, [0.21523, -0.00771, -0.42741])
    close(f.xmag, mag[0], 'xmag', 1e-6); close(f.ymag, -mag[1], 'ymag', 1e-6); close(f.zmag, -mag[2], 'zmag', 1e-6)
    const h = alt0 + r.pz
    close(f.pressure_alt, h, 'pressure_alt')
    close(f.abs_pressure, 1013.25 * Math.pow(1 - 2.25577e-5 * h, 5.25588), 'abs_pressure')
    checked++
  } else if (m.name === 'HIL_STATE_QUATERNION') {
    same(f.attitude_quaternion, [f32(r.qw), f32(r.qx), f32(-r.qy), f32(-r.qz)], `attitude at step ${step}`)
    same([f.rollspeed, f.pitchspeed, f.yawspeed], [f32(r.wx), f32(-r.wy), f32(-r.wz)], `rates at step ${step}`)
    same([f.vx, f.vy, f.vz], [Math.round(100 * r.vx), Math.round(-100 * r.vy), Math.round(-100 * r.vz)], `velocity at step ${step}`)
    close(f.lat, (lat0 + r.px / earth * 180 / Math.PI) * 1e7, 'lat', 0.5, 0)
    close(f.lon, (lon0 - r.py / (earth * Math.cos(lat0 * Math.PI / 180)) * 180 / Math.PI) * 1e7, 'lon', 0.5, 0)
    close(f.alt, (alt0 + r.pz) * 1000, 'alt', 0.5, 0)
    checked++
  } else if (m.name === 'HIL_GPS') {
    close(f.lat, (lat0 + r.px / earth * 180 / Math.PI) * 1e7, 'gps lat', 0.5, 0)
    assert.equal(f.fix_type, 3)
    same([f.vn, f.ve, f.vd], [Math.round(100 * r.vx), Math.round(-100 * r.vy), Math.round(-100 * r.vz)], `gps velocity at step ${step}`)
    checked++
  } else if (m.name === 'NAMED_VALUE_FLOAT') {
    assert.equal(f.name.replace(/\0+$/, ''), 'RCL_WARN')
    assert.equal(f.value, f32(r.trigger), `warning at step ${step}`)
    checked++
  }
}
assert.ok(rows.some((r) => r.trigger !== 0), 'the warning was raised')
const warnings = (await decodeAll(Buffer.concat(datagrams))).records
assert.equal(warnings.length, steps, 'one warning datagram per step')
warnings.forEach((w, k) => assert.equal(w.fields.value, f32(rows[k].trigger), `UDP warning at step ${k}`))
console.log(`fields: ${checked} messages decoded by node-mavlink equal recoil's state in timeseries.csv`)

// ---- determinism: a second run, answers not held ----
const second = await flySitl(recoil, source, scenario, path.join(work, 'run2'),
  [...STANDIN_LOOP, '--trace', path.join(work, 'trace2.jsonl')], { sitlArgs: ['--ulog'] })
assert.equal(second.code, 0, second.stderr)
assert.ok(fs.readFileSync(path.join(work, 'run1/timeseries.csv')).equals(fs.readFileSync(path.join(work, 'run2/timeseries.csv'))),
  'two runs differ')
assert.ok(fs.readFileSync(path.join(work, 'trace1.jsonl')).equals(fs.readFileSync(path.join(work, 'trace2.jsonl'))),
  'two runs sent different messages')
console.log('deterministic: two runs wrote the same timeseries.csv and sent the same messages')

// ---- the second run's PX4 flight log (--ulog), read by @foxglove/ulog, equals its timeseries.csv ----
assert.deepEqual(fs.readdirSync(path.join(work, 'run2/ulog')), ['sitl_env0_episode0.ulg'])
execFileSync(process.execPath, [path.join(source, 'tests/ulog/ulog_values.mjs'), path.join(work, 'run2')], { stdio: 'inherit' })

// ---- the same loop in `recoil rollout` ----
execFileSync(recoil, ['rollout', scenario, '--out', path.join(work, 'rollout')], { stdio: ['ignore', 'ignore', 'inherit'] })
const rolled = readCsv(path.join(work, 'rollout/timeseries.csv'))
assert.equal(rolled.length, rows.length)
let worst = 0, farthest = 0, shot = false
for (let k = 0; k < rows.length; k++) {
  for (const c of ['px', 'py', 'pz']) worst = Math.max(worst, Math.abs(rows[k][c] - rolled[k][c]))
  farthest = Math.max(farthest, Math.hypot(rows[k].px, rows[k].py, rows[k].pz))
  shot ||= rows[k].fd_x !== 0
}
assert.ok(shot, 'a shot landed in the 10 s')
assert.ok(farthest > 1, `the flight went somewhere (${farthest} m)`)
assert.ok(worst <= 1e-6, `sitl and rollout differ by ${worst} m`)
console.log(`rollout: the same loop, largest position difference ${worst} m over ${rows.length} steps (flight reached ${farthest.toFixed(2)} m)`)

// ---- speed ----
const speed = /\(([\d.]+)x real time\)/.exec(second.stdout)
assert.ok(speed, second.stdout)
console.log(`speed: ${second.stdout.trim()}`)
fs.rmSync(work, { recursive: true, force: true })
