// The companion-computer route: `recoil sitl --offboard-udp` flies the
// scenario's policy (position_hold, 50 Hz) through the stand-in for PX4 as
// the rate loop (250 Hz). The stand-in receives one SET_ATTITUDE_TARGET per
// policy step, each equal to the policy's action in timeseries.csv to float
// precision, answers in lockstep, and the flight through the shot stays near
// the set point. Then the shipped field policy (100 Hz, five frames of
// history) through the stand-in at 400 Hz: it holds the shot about as well as
// in recoil's own loop (`recoil rollout`, rate_pid) from the same start.
//   node sitl_offboard.mjs RECOIL SOURCE_DIR WORK_DIR
import fs from 'node:fs'
import dgram from 'node:dgram'
import path from 'node:path'
import assert from 'node:assert/strict'
import { spawnSync } from 'node:child_process'
import { flySitl, readCsv } from './sitl_run.mjs'

const [recoil, source, work] = process.argv.slice(2)
fs.rmSync(work, { recursive: true, force: true })
fs.mkdirSync(work, { recursive: true })
const scenario = path.join(source, 'tests/px4/standin_loop.toml')
const policyEvery = 5, steps = 2500
const mass = 3.1, gravity = 9.81, maxThrust = 4 * 2.5e-5 * 800 * 800
// A free UDP port for the stand-in's offboard link.
const probe = dgram.createSocket('udp4')
await new Promise((resolve) => probe.bind(0, '127.0.0.1', resolve))
const udpPort = probe.address().port
probe.close()
// The stand-in as the rate loop of the offboard route, the policy acting every `every` of its steps.
const offboardStandin = (every) => ['--gain', '0.05', '--yaw-gain', '0.4', '--offboard-port', String(udpPort),
  '--policy-every', String(every), '--motor-idle', '100', '--motor-max', '800']

// Without a history and with two frames of it: the route keeps the frames one
// policy step apart (tests/physics: VecEnvEpisode.HistoryFramesEverySoMany...).
for (const history of [0, 2]) {
  const r = await flySitl(recoil, source, scenario, path.join(work, `run_h${history}`),
    offboardStandin(policyEvery),
    { sitlArgs: ['--offboard-udp', String(udpPort), '--set', 'timing.policy_dt_s=0.02', '--set', 'timing.physics_substeps=5',
                 '--set', 'timing.episode_steps=500', '--set', 'policy.plugin=position_hold',
                 '--set', `observation.history_steps=${history}`] })
  assert.equal(r.code, 0, r.stderr)
  const s = r.standin
  assert.deepEqual(s.violations, [])
  assert.equal(s.sensors, steps)
  assert.equal(s.replies, steps)
  assert.equal(s.setpoints, steps / policyEvery, 'one SET_ATTITUDE_TARGET per policy step')
  const rows = readCsv(path.join(work, `run_h${history}/timeseries.csv`))
  const f32 = Math.fround
  s.setpoint_values.forEach((sp, j) => {
    const row = rows[j * policyEvery]
    assert.equal(sp.type_mask, 128, 'attitude ignored: body rates and thrust')
    assert.equal(sp.body_roll_rate + 0, f32(row.u_wx) + 0, `roll rate of setpoint ${j}`)
    assert.equal(sp.body_pitch_rate + 0, f32(-row.u_wy) + 0, `pitch rate of setpoint ${j}`)
    assert.ok(Math.abs(sp.thrust - f32((row.u_thrust + mass * gravity) / maxThrust)) <= 1e-7, `thrust of setpoint ${j}`)
    for (let k = 1; k < policyEvery; k++) assert.equal(rows[j * policyEvery + k].u_wx, row.u_wx, 'held between policy steps')
  })
  let worst = 0, shot = false
  for (const row of rows) {
    worst = Math.max(worst, Math.hypot(row.px, row.py, row.pz))
    shot ||= row.fd_x !== 0
  }
  assert.ok(shot, 'a shot landed')
  assert.ok(worst < 3, `position_hold through PX4's route lost the set point: ${worst} m`)
  console.log(`offboard, history ${history}: ${s.setpoints} setpoints at 50 Hz, ${s.replies} lockstep answers at 250 Hz; largest distance from the set point ${worst.toFixed(3)} m through the shot`)
  console.log(r.stdout.trim().split('\n').pop())
}

// field.pt as trained: 100 Hz, five frames 10 ms apart, its own action scaling
// (±6 rad/s, ±1 weight), through the stand-in's rate loop at 400 Hz; and the
// same scenario flown by `recoil rollout` with rate_pid, from the same start.
{
  const every = 4
  const fieldSets = ['--set', 'timing.policy_dt_s=0.01', '--set', `timing.physics_substeps=${every}`,
    '--set', 'timing.episode_steps=1000', '--set', 'policy.plugin=mlp',
    '--set', `policy.config.file=${path.join(source, 'scenarios/policies/field.pt')}`,
    '--set', 'observation.history_steps=5', '--set', 'action.max_body_rate_rad_s=6',
    '--set', `action.max_collective_thrust_n=${mass * gravity}`]
  const r = await flySitl(recoil, source, scenario, path.join(work, 'run_field'),
    offboardStandin(every),
    { sitlArgs: ['--offboard-udp', String(udpPort), ...fieldSets] })
  assert.equal(r.code, 0, r.stderr)
  assert.deepEqual(r.standin.violations, [])
  assert.equal(r.standin.setpoints, 1000, 'one SET_ATTITUDE_TARGET per 10 ms policy step')
  const rollout = spawnSync(recoil, ['rollout', scenario, '--out', path.join(work, 'rollout_field'),
    '--set', 'controller.plugin=rate_pid', ...fieldSets], { encoding: 'utf8' })
  assert.equal(rollout.status, 0, rollout.stderr)
  const rms = (rows, f) => Math.sqrt(rows.reduce((a, row) => a + f(row) ** 2, 0) / rows.length)
  const flights = {}
  for (const [name, dir] of [['PX4 route', 'run_field'], ['rollout', 'rollout_field']]) {
    const rows = readCsv(path.join(work, dir, 'timeseries.csv'))
    assert.ok(rows.some((row) => row.fd_x !== 0), `${name}: a shot landed`)
    flights[name] = { p_x: rms(rows, (row) => row.px), worst: Math.max(...rows.map((row) => Math.hypot(row.px, row.py, row.pz))) }
  }
  const px4 = flights['PX4 route'], own = flights.rollout
  console.log(`field.pt, PX4 route at 400 Hz: p_x ${px4.p_x.toFixed(3)} m, largest distance ${px4.worst.toFixed(3)} m; ` +
              `recoil's own loop: p_x ${own.p_x.toFixed(3)} m, largest ${own.worst.toFixed(3)} m`)
  assert.ok(px4.p_x < 1.5 * own.p_x, 'field.pt through the PX4 route holds x far worse than in recoil\'s loop')
  assert.ok(px4.worst < 1.5 * own.worst, 'field.pt through the PX4 route strays far further than in recoil\'s loop')
}
fs.rmSync(work, { recursive: true, force: true })
