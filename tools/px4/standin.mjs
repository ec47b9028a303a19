// A scripted stand-in for PX4 SITL, on node-mavlink: connects to
// `recoil sitl`, answers every HIL_SENSOR with HIL_ACTUATOR_CONTROLS from a
// simple body-rate loop (tests/fixtures/plugins/controller_px4_standin.cpp is
// the same loop for `recoil rollout`), and checks the lockstep from PX4's side.
//   node standin.mjs --port N [--hover U] [--gain K] [--yaw-gain K] [--trace FILE]
//                    [--hold-every N --hold-ms MS]
//                    [--garbage-at STEP | --disconnect-at STEP | --corrupt-at STEP]
// --hold-every: every Nth answer waits MS ms; a sensor message arriving in
// that wait breaks the lockstep.
// --offboard-port P --policy-every N --motor-idle W0 --motor-max W1: the
// companion-computer route. SET_ATTITUDE_TARGET datagrams on UDP port P set
// the body-rate references and the thrust fraction T; the sensor message of
// step k is answered with the setpoint of policy step floor(k / N), and the
// collective output is the one whose rotor speed gives T of the largest thrust. On exit it prints one JSON line: the counts,
// the lockstep violations, the time steps seen, node-mavlink's CRC failures.
import net from 'node:net'
import dgram from 'node:dgram'
import { PassThrough } from 'node:stream'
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

const offboardPort = args['offboard-port'] !== undefined ? Number(args['offboard-port']) : 0
const policyEvery = Number(args['policy-every'] ?? 1)
const motorIdle = Number(args['motor-idle'] ?? 0)
const motorMax = Number(args['motor-max'] ?? 1)
const setpoints = []  // SET_ATTITUDE_TARGET fields, in arrival order
let pending = null    // a sensor message waiting for its setpoint

// PX4's quadrotor x mixer: motors 1..4 = front right, rear left, front left, rear right (FRD).
const ROLL = [-1, 1, 1, -1], PITCH = [1, -1, 1, -1], YAW = [1, 1, -1, -1]

const protocol = new MavLinkProtocolV2(1, 1)
const splitter = new MavLinkPacketSplitter()
const socket = new net.Socket()  // connected once the offboard port listens
const trace = []
const summary = { sensors: 0, replies: 0, violations: [], time_steps_us: [], unknown: 0, invalid: 0, by_name: {} }
let awaiting = false
let lastTime = null
let sequence = 0
let stopped = false

function answer(sensor, setpoint) {
  const g = [sensor.fields.xgyro, sensor.fields.ygyro, sensor.fields.zgyro]
  let torque = [-gain * g[0], -gain * g[1], -yawGain * g[2]]
  let collective = hover
  if (setpoint) {
    const sp = [setpoint.body_roll_rate, setpoint.body_pitch_rate, setpoint.body_yaw_rate]
    torque = [gain * (sp[0] - g[0]), gain * (sp[1] - g[1]), yawGain * (sp[2] - g[2])]
    collective = (motorMax * Math.sqrt(setpoint.thrust) - motorIdle) / (motorMax - motorIdle)
  }
  const m = new common.HilActuatorControls()
  m.timeUsec = sensor.fields.time_usec
  m.controls = new Array(16).fill(0)
  for (let i = 0; i < 4; i++) {
    const u = collective + ROLL[i] * torque[0] + PITCH[i] * torque[1] + YAW[i] * torque[2]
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
  if (offboardPort) {
    pending = { record, step }
    serveOffboard()
    return
  }
  reply(record, step, null)
})

// Answers the waiting sensor message once its policy step's setpoint is in.
function serveOffboard() {
  if (!pending || setpoints.length <= Math.floor(pending.step / policyEvery)) return
  const { record, step } = pending
  pending = null
  reply(record, step, setpoints[Math.floor(step / policyEvery)])
}

function reply(record, step, setpoint) {
  const frame = answer(record, setpoint)
  if (step === corruptAt) frame[12] ^= 0x01  // a payload byte: the CRC no longer matches
  const send = () => { awaiting = false; summary.replies++; socket.write(frame) }
  if (holdEvery > 0 && step % holdEvery === holdEvery - 1) setTimeout(send, holdMs)
  else send()
}

let udp = null
if (offboardPort) {
  const datagrams = new PassThrough()
  datagrams.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', (packet) => {
    const r = toRecord(packet)
    if (r.name !== 'SET_ATTITUDE_TARGET') return
    setpoints.push(r.fields)
    summary.setpoints = setpoints.length
    serveOffboard()
  })
  udp = dgram.createSocket({ type: 'udp4', recvBufferSize: 1 << 22 })
  udp.on('message', (d) => datagrams.write(d))
  udp.bind(offboardPort, '127.0.0.1', connect)
} else {
  connect()
}

function connect() {
  socket.connect({ host: '127.0.0.1', port }, () => socket.setNoDelay(true))
}

let finished = false
function finish() {
  if (finished) return
  finished = true
  summary.invalid = splitter.invalidPackages
  if (udp) { udp.close(); summary.setpoint_values = setpoints }
  if (args.trace) {
    fs.writeFileSync(args.trace, trace.map((r) => JSON.stringify(r, (k, v) => typeof v === 'bigint' ? Number(v) : v)).join('\n') + '\n')
  }
  console.log(JSON.stringify(summary))
}
socket.on('close', finish)
socket.on('error', (e) => { summary.socket_error = e.code ?? String(e); finish() })
