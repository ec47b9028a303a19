// timeseries.csv and episodes.csv read back independently of recoil's own reader.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

// The packages of tools/web (playwright-core, @mcap/core), wherever the test runs from.
export function webRequire() {
  const modules = process.env.RECOIL_WEB_MODULES;
  if (!modules || !fs.existsSync(modules)) throw new Error(`RECOIL_WEB_MODULES=${modules}: not a node_modules folder`);
  return createRequire(path.join(modules, 'noop.js'));
}

export function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.length > 0);
  const header = lines[0].split(',');
  return lines.slice(1).map((line) => {
    const cells = line.split(',');
    const row = {};
    header.forEach((name, i) => {
      const v = cells[i];
      row[name] = /^-?[0-9.]/.test(v) || v === 'inf' || v === '-inf' || v === 'nan' ? Number(v.replace('inf', 'Infinity')) : v;
    });
    return row;
  });
}

// Rows of one policy and episode (eval: episode e is environment e), in step order.
export function trackRows(rows, policy, episode) {
  return rows.filter((r) => (r.policy === undefined || r.policy === policy) && r.env === episode).sort((a, b) => a.step - b.step);
}

export const shotRows = (rows) => rows.filter((r) => Math.hypot(r.fd_x, r.fd_y, r.fd_z) > 1);

export function check(condition, message) {
  if (!condition) throw new Error(message);
}

export function near(a, b, tolerance, what) {
  check(Math.abs(a - b) <= tolerance, `${what}: ${a} vs ${b} (tolerance ${tolerance})`);
}
