// `recoil sitl` against a bad peer and a port in use: one line on stderr,
// exit code 1, no output folder left behind.
//   node sitl_bad_input.mjs RECOIL SOURCE_DIR WORK_DIR
import fs from 'node:fs'
import net from 'node:net'
import path from 'node:path'
import assert from 'node:assert/strict'
import { spawnSync } from 'node:child_process'
import { flySitl, STANDIN_LOOP } from './sitl_run.mjs'

const [recoil, source, work] = process.argv.slice(2)
fs.rmSync(work, { recursive: true, force: true })
fs.mkdirSync(work, { recursive: true })
const scenario = path.join(source, 'tests/px4/standin_loop.toml')

const expectOneError = (r, pattern, what) => {
  assert.equal(r.code, 1, `${what}: exit code ${r.code}, stderr: ${r.stderr}`)
  const lines = r.stderr.trim().split('\n')
  assert.equal(lines.length, 1, `${what}: one line expected, got: ${r.stderr}`)
  assert.match(lines[0], /^recoil sitl: error: /)
  assert.match(lines[0], pattern, what)
  console.log(`${what}: ${lines[0]}`)
}

for (const [what, flag, pattern] of [
  ['garbage', '--garbage-at', /bytes that do not start a MAVLink 2 frame at t = 0\.400 s \(step 100\)/],
  ['disconnect', '--disconnect-at', /the peer disconnected at t = 0\.400 s \(step 100\)/],
  ['corrupt frame', '--corrupt-at', /a frame with bad CRC \(message id 93\) at t = 0\.400 s \(step 100\)/],
]) {
  const out = path.join(work, what.replace(' ', '_'))
  const r = await flySitl(recoil, source, scenario, out, [...STANDIN_LOOP, flag, '100'], { timeoutMs: 60000 })
  expectOneError(r, pattern, what)
  assert.ok(!fs.existsSync(out), `${what}: ${out} was left behind`)
}

// A port in use: a server of our own holds it.
const server = net.createServer()
await new Promise((resolve) => server.listen(0, resolve))
const port = server.address().port
const out = path.join(work, 'port_in_use')
const r = spawnSync(recoil, ['sitl', scenario, '--port', String(port), '--out', out, '--connect-timeout', '5'],
  { encoding: 'utf8', timeout: 30000 })
expectOneError({ code: r.status, stderr: r.stderr }, new RegExp(`TCP port ${port} is in use`), 'port in use')
assert.ok(!fs.existsSync(out), 'port in use: the output folder was left behind')
server.close()
fs.rmSync(work, { recursive: true, force: true })
