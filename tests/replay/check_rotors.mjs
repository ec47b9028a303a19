// The replay page draws the rotors of the airframe flown, where its layout
// puts them, read back from the three.js objects in headless chromium:
//   - a hex_x rollout: timeseries.csv has rotor_1..rotor_6 and the page six
//     rotors at 30° + 60° (k − 1), 0.28 m out, spins +1, −1, … (docs/model.md),
//     each turning the way its spin says (about −spin z) while the page plays;
//   - a quadrotor's rollout: rotor_1..rotor_4 and quad_x's four rotors.
//   node check_rotors.mjs HEX_ROLLOUT_DIR QUAD_ROLLOUT_DIR
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { webRequire, check, near } from './timeseries.mjs';

const { chromium } = webRequire()('playwright-core');
const [hexDir, quadDir] = process.argv.slice(2);
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'recoil-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  offline: true,
  viewport: { width: 1200, height: 800 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run'],
});
const problems = [];
async function open(file) {
  const page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await page.goto(`file://${path.resolve(file)}`);
  await page.waitForFunction(() => window.recoilReplay && window.recoilReplay.ready, null, { timeout: 30000 });
  return page;
}
const state = (page) => page.evaluate(() => window.recoilReplay.state());
const lines = (file) => fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.length > 0);

function expectHex(rotors, what) {
  check(rotors.length === 6, `${what}: ${rotors.length} rotors drawn, expected 6`);
  rotors.forEach((r, k) => {
    const angle = Math.PI / 6 + (k * Math.PI) / 3;
    near(r.position_m[0], 0.28 * Math.cos(angle), 1e-6, `${what}: rotor ${k + 1} x`);
    near(r.position_m[1], 0.28 * Math.sin(angle), 1e-6, `${what}: rotor ${k + 1} y`);
    check(r.spin === (k % 2 === 0 ? 1 : -1), `${what}: rotor ${k + 1} spin ${r.spin}`);
  });
}

// ---- The hexacopter's rollout ----
const header = lines(path.join(hexDir, 'timeseries.csv'))[0].split(',');
const rotorColumns = header.filter((c) => /^rotor_[0-9]+$/.test(c));
check(rotorColumns.join(',') === 'rotor_1,rotor_2,rotor_3,rotor_4,rotor_5,rotor_6', `hex columns: ${rotorColumns}`);
const page = await open(path.join(hexDir, 'replay.html'));
const before = (await state(page)).policies[0].rotors;
expectHex(before, 'hex rollout');
await page.evaluate(() => window.recoilReplay.play());
await page.waitForTimeout(400);
await page.evaluate(() => window.recoilReplay.pause());
const after = (await state(page)).policies[0].rotors;
after.forEach((r, k) => {
  const turned = r.blade_angle_rad - before[k].blade_angle_rad;
  check(turned !== 0 && Math.sign(turned) === -r.spin, `rotor ${k + 1} (spin ${r.spin}) turned by ${turned} rad`);
});

// ---- A quadrotor's rollout: quad_x's four rotors, as before ----
const qheader = lines(path.join(quadDir, 'timeseries.csv'))[0];
check(qheader.endsWith(',fd_z,rotor_1,rotor_2,rotor_3,rotor_4'), `quad header: ${qheader}`);
const quad = (await state(await open(path.join(quadDir, 'replay.html')))).policies[0];
check(quad.rotors.length === 4, `the quadrotor drawn with ${quad.rotors.length} rotors`);
const d45 = 0.28 * Math.SQRT1_2;
[[d45, d45, 1], [-d45, d45, -1], [-d45, -d45, 1], [d45, -d45, -1]].forEach(([x, y, spin], k) => {
  near(quad.rotors[k].position_m[0], x, 1e-6, `quad rotor ${k + 1} x`);
  near(quad.rotors[k].position_m[1], y, 1e-6, `quad rotor ${k + 1} y`);
  check(quad.rotors[k].spin === spin, `quad rotor ${k + 1} spin`);
});

await context.close();
fs.rmSync(userDataDir, { recursive: true, force: true });
if (problems.length) {
  console.error(problems.join('\n'));
  process.exit(1);
}
console.log('check_rotors: a hex_x rollout draws six rotors, a quad_x one four: ok');
