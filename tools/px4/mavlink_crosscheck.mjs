// recoil's MAVLink codec against node-mavlink, both ways (a CTest: tests/px4).
//   node tools/px4/mavlink_crosscheck.mjs path/to/px4_mavlink_tool
// 1. node-mavlink decodes a frame of every message recoil knows, with every
//    field equal to what recoil encoded; one corrupted byte is a CRC failure.
// 2. recoil decodes what node-mavlink encodes (PX4's side: actuator outputs,
//    heartbeat, attitude target), signed frames too; a corrupted byte is "bad CRC".
import { execFileSync } from 'node:child_process'
import assert from 'node:assert/strict'
import { MavLinkProtocolV2, MavLinkPacketSignature, minimal, common } from 'node-mavlink'
import { REGISTRY, decodeAll, asNumbers } from './mavlink_common.mjs'

const tool = process.argv[2]
const run = (...args) => execFileSync(tool, args, { encoding: 'utf8', maxBuffer: 1 << 24 })
const lines = (text) => text.trim().split('\n').filter(Boolean).map((l) => JSON.parse(l))

// ---- 1. recoil encodes, node-mavlink decodes ----
const samples = lines(run('samples'))
assert.ok(samples.length >= 7, 'recoil knows at least the seven messages of the bridge')
for (const sample of samples) {
  const bytes = Buffer.from(sample.hex, 'hex')
  const { records, invalid } = await decodeAll(bytes)
  assert.equal(invalid, 0, `${sample.name}: node-mavlink rejected recoil's frame`)
  assert.equal(records.length, 1, `${sample.name}: one frame`)
  const got = records[0]
  assert.equal(got.name, sample.name)
  for (const [field, expected] of Object.entries(sample.fields)) {
    const value = got.fields[field]
    if (typeof expected === 'string') assert.equal(String(value).replace(/\0+$/, ''), expected, `${sample.name}.${field}`)
    else assert.deepEqual(asNumbers(value), expected, `${sample.name}.${field}`)
  }
  // One byte flipped anywhere after the start byte: node-mavlink must not accept the message.
  for (let at = 1; at < bytes.length; at++) {
    const bad = Buffer.from(bytes)
    bad[at] ^= 0x04
    const out = await decodeAll(bad)
    const accepted = out.records.some((r) => r.name === sample.name)
    assert.ok(!accepted, `${sample.name}: byte ${at} corrupted, node-mavlink accepted it`)
  }
}
console.log(`node-mavlink decoded ${samples.length} messages encoded by recoil, every field equal; corrupted frames rejected`)

// ---- 2. node-mavlink encodes, recoil decodes ----
const protocol = new MavLinkProtocolV2(1, 1)
// node-mavlink signs a frame serialized with the "signed" incompatibility flag already set.
const signing = new MavLinkProtocolV2(1, 1, MavLinkProtocolV2.IFLAG_SIGNED)
const messages = []
{
  const m = new common.HilActuatorControls()
  m.timeUsec = BigInt(1234567890123)
  m.controls = Array.from({ length: 16 }, (_, i) => Math.fround(i < 4 ? 0.1 + 0.2 * i : i === 15 ? -1 : 0))
  m.mode = 128 | 1
  m.flags = BigInt(1)
  messages.push(m)
}
{
  const m = new minimal.Heartbeat()
  m.type = 2
  m.autopilot = 12
  m.baseMode = 81
  m.customMode = 65536
  m.systemStatus = 4
  m.mavlinkVersion = 3
  messages.push(m)
}
{
  const m = new common.SetAttitudeTarget()
  m.timeBootMs = 4242
  m.targetSystem = 1
  m.targetComponent = 1
  m.typeMask = 128
  m.q = [1, 0, 0, 0]
  m.bodyRollRate = Math.fround(0.25)
  m.bodyPitchRate = Math.fround(-0.5)
  m.bodyYawRate = Math.fround(0.125)
  m.thrust = Math.fround(0.62)
  m.thrustBody = [0, 0, 0]
  messages.push(m)
}
{
  const m = new common.HilActuatorControls()  // all zero: the payload is cut to one byte
  m.timeUsec = BigInt(0)
  m.controls = new Array(16).fill(0)
  m.mode = 0
  m.flags = BigInt(0)
  messages.push(m)
}
let sequence = 0
for (const m of messages) {
  const clazz = m.constructor
  const frame = protocol.serialize(m, sequence++)
  const expect = (decoded, what) => {
    assert.equal(decoded.kind, 'message', `${what}: recoil did not accept node-mavlink's frame`)
    assert.equal(decoded.name, clazz.MSG_NAME)
    for (const f of clazz.FIELDS) assert.deepEqual(decoded.fields[f.source], asNumbers(m[f.name]), `${what}.${f.source}`)
  }
  const plain = lines(run('decode', frame.toString('hex')))
  assert.equal(plain.length, 1)
  expect(plain[0], clazz.MSG_NAME)
  // Signed by node-mavlink: recoil accepts it and ignores the signature.
  const signed = signing.sign(signing.serialize(m, sequence - 1), 1, MavLinkPacketSignature.key('recoil'), 1700000000000)
  const s = lines(run('decode', signed.toString('hex')))
  assert.equal(s.length, 1)
  assert.equal(s[0].signed, true)
  expect(s[0], clazz.MSG_NAME + ' (signed)')
  // A corrupted byte in the payload or the CRC: recoil reports a bad CRC and never the message.
  for (let at = 10; at < frame.length; at++) {
    const bad = Buffer.from(frame)
    bad[at] ^= 0x10
    const out = lines(run('decode', bad.toString('hex')))
    assert.ok(out.some((r) => r.kind === 'bad CRC'), `${clazz.MSG_NAME}: byte ${at} corrupted, no bad CRC`)
    assert.ok(!out.some((r) => r.kind === 'message' && r.id === clazz.MSG_ID), `${clazz.MSG_NAME}: byte ${at} accepted`)
  }
}
assert.ok(REGISTRY[93] && REGISTRY[107])
console.log(`recoil decoded ${messages.length} messages encoded by node-mavlink (and signed), every field equal; corrupted frames rejected`)
