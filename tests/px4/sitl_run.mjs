// Runs `recoil sitl` on a free port with the stand-in for PX4 as its peer,
// every process bounded in time (the PX4 checks in tests/px4).
import fs from 'node:fs'
import path from 'node:path'
import { spawn } from 'node:child_process'

// The stand-in's loop: the same numbers as [controller.config] of standin_loop.toml.
export const STANDIN_LOOP = ['--hover', '0.645', '--gain', '0.05', '--yaw-gain', '0.4']

function collect(child) {
  const out = { stdout: '', stderr: '' }
  child.stdout.on('data', (d) => { out.stdout += d })
  child.stderr.on('data', (d) => { out.stderr += d })
  out.exit = new Promise((resolve) => child.on('close', (code, signal) => resolve(code ?? signal)))
  return out
}

// Starts `recoil sitl` and, once it listens, the stand-in with `standinArgs`
// (or `peer(port)` instead, a function that plays the peer itself).
// Resolves to { code, stdout, stderr, standin } (standin: its JSON summary).
export async function flySitl(recoil, source, scenario, outDir, standinArgs, { peer, sitlArgs = [], timeoutMs = 120000 } = {}) {
  const args = ['sitl', scenario, '--port', '0', '--connect-timeout', '30', '--reply-timeout', '10', ...sitlArgs]
  if (outDir) args.push('--out', outDir)
  const sitl = spawn(recoil, args, { stdio: ['ignore', 'pipe', 'pipe'] })
  const s = collect(sitl)
  const children = [sitl]
  const timer = setTimeout(() => {
    for (const c of children) c.kill('SIGKILL')
    console.error(`timed out after ${timeoutMs} ms: ${s.stderr}`)
    process.exit(1)
  }, timeoutMs)
  const port = await new Promise((resolve, reject) => {
    const look = () => {
      const m = /listening on TCP port (\d+)/.exec(s.stdout)
      if (m) resolve(Number(m[1]))
    }
    sitl.stdout.on('data', look)
    s.exit.then((code) => reject(new Error(`recoil sitl ended (${code}) before listening: ${s.stderr}`)))
  })
  let standin = null
  if (peer) {
    await peer(port)
  } else {
    const node = spawn(process.execPath, [path.join(source, 'tools/px4/standin.mjs'), '--port', String(port), ...standinArgs],
      { stdio: ['ignore', 'pipe', 'pipe'] })
    children.push(node)
    const n = collect(node)
    await n.exit
    const last = n.stdout.trim().split('\n').pop()
    if (n.stderr) process.stderr.write(n.stderr)
    standin = last ? JSON.parse(last) : null
  }
  const code = await s.exit
  clearTimeout(timer)
  return { code, stdout: s.stdout, stderr: s.stderr, standin, port }
}

// timeseries.csv as objects of numbers keyed by column.
export function readCsv(file) {
  const [header, ...lines] = fs.readFileSync(file, 'utf8').trim().split('\n')
  const names = header.split(',')
  return lines.map((line) => Object.fromEntries(line.split(',').map((v, i) => [names[i], Number(v)])))
}
