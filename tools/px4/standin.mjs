// A scripted stand-in for PX4 SITL, on node-mavlink: connects to
// `recoil sitl`, answers every HIL_SENSOR with HIL_ACTUATOR_CONTROLS from a
// simple body-rate loop (tests/fixtures/plugins/controller_px4_standin.cpp is
// the same loop for `recoil rollout`), and checks the lockstep from PX4's side.
//   node standin.mjs --port N [--hover U] [--gain K] [--yaw-gain K] [--trace FILE]
//                    [--hold-every N --hold-ms MS]
//                    [--garbage-at STEP | --disconnect-at STEP | --corrupt-at STEP]
// --hold-every: every Nth answer waits MS ms; a sensor message arriving in
// that wait breaks the lockstep. On exit it prints one JSON line: the counts,
// the lockstep violations, the time steps seen, node-mavlink's CRC failures.
import net from 'node:net'
import fs from 'node:fs'
import { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, common } from 'node-mavlink'
import { toRecord } from './mavlink_common.mjs'

const args = {}
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1]
const port = Number(args.port)
const hover = Number(args.hover ?? 0.5)
const gain = Number(args.gain ?? 0.05)
const yawGain = Number(args['yaw-gain'] ?? 0.4)
const holdEvery = Number(args['hold-every'] ?? 0)
const holdMs = Number(args['hold-ms'] ?? 0)
const garbageAt = args['garbage-at'] !== undefined ? Number(args['garbage-at']) : -1
const disconnectAt = args['disconnect-at'] !== undefined ? Number(args['disconnect-at']) : -1
const corruptAt = args['corrupt-at'] !== undefined ? Number(args['corrupt-at']) : -1

// PX4's quadrotor x mixer: motors 1..4 = front right, rear left, front left, rear right (FRD).
const ROLL = [-1, 1, 1, -1], PITCH = [1, -1, 1, -1], YAW = [1, 1, -1, -1]

const protocol = new MavLinkProtocolV2(1, 1)
const splitter = new MavLinkPacketSplitter()
const socket = net.connect({ host: '127.0.0.1', port })
socket.setNoDelay(true)
const trace = []
const summary = { sensors: 0, replies: 0, violations: [], time_steps_us: [], unknown: 0, invalid: 0, by_name: {} }
let awaiting = false
let lastTime = null
let sequence = 0
let stopped = false

function answer(sensor) {
  const g = [sensor.fields.xgyro, sensor.fields.ygyro, sensor.fields.zgyro]
  const torque = [-gain * g[0], -gain * g[1], -yawGain * g[2]]
  const m = new common.HilActuatorControls()
  m.timeUsec = sensor.fields.time_usec
  m.controls = new Array(16).fill(0)
  for (let i = 0; i < 4; i++) {
    const u = hover + ROLL[i] * torque[0] + PITCH[i] * torque[1] + YAW[i] * torque[2]
    m.controls[i] = Math.min(Math.max(u, 0), 1)
  }
  m.mode = 128  // MAV_MODE_FLAG_SAFETY_ARMED
  m.flags = BigInt(0)
  return protocol.serialize(m, sequence++ & 0xff)
}

socket.pipe(splitter).pipe(new MavLinkPacketParser()).on('data', (packet) => {
  if (stopped) return
  const record = toRecord(packet)
  if (record.unknown) { summary.unknown++; return }
  trace.push(record)
  summary.by_name[record.name] = (summary.by_name[record.name] ?? 0) + 1
  if (record.name !== 'HIL_SENSOR') return
  if (awaiting) summary.violations.push(`HIL_SENSOR ${summary.sensors} came before the answer to the one before`)
  const step = summary.sensors++
  const t = Number(record.fields.time_usec)
  if (lastTime !== null && !summary.time_steps_us.includes(t - lastTime)) summary.time_steps_us.push(t - lastTime)
  lastTime = t
  if (step === garbageAt) {
    stopped = true
    socket.write(Buffer.from('this is not MAVLink, just text from a broken peer\n'))
    return
  }
  if (step === disconnectAt) {
    stopped = true
    socket.destroy()
    finish()
    return
  }
  awaiting = true
  const frame = answer(record)
  if (step === corruptAt) frame[12] ^= 0x01  // a payload byte: the CRC no longer matches
  const send = () => { awaiting = false; summary.replies++; socket.write(frame) }
  if (holdEvery > 0 && step % holdEvery === holdEvery - 1) setTimeout(send, holdMs)
  else send()
})

let finished = false
function finish() {
  if (finished) return
  finished = true
  summary.invalid = splitter.invalidPackages
  if (args.trace) {
    fs.writeFileSync(args.trace, trace.map((r) => JSON.stringify(r, (k, v) => typeof v === 'bigint' ? Number(v) : v)).join('\n') + '\n')
  }
  console.log(JSON.stringify(summary))
}
socket.on('close', finish)
socket.on('error', (e) => { summary.socket_error = e.code ?? String(e); finish() })
