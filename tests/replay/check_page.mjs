// Opens replay.html pages from disk in Debian's headless chromium (driven by
// playwright-core, network off) and checks what a person would see:
//   - no console error, no page error, no request that is not the file itself;
//   - the 3D canvas is not blank (pixel variance of a screenshot);
//   - at a chosen time the pose the page shows for a policy equals the row of
//     timeseries.csv (through window.recoilReplay, which reads the three.js objects);
//   - the trigger light is on during the warning only, the jet at the shot,
//     a lost airframe's trail ends where its rows end and the page says so;
//   - the bookmarks, the slider, play and the side-by-side layout;
//   - in a browser without WebGL, a message in the view, and the plots and
//     the slider still working.
//   node check_page.mjs EVAL_DIR [ROLLOUT_DIR] [--screenshot FILE.png]
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { webRequire, readCsv, trackRows, shotRows, check, near } from './timeseries.mjs';

const { chromium } = webRequire()('playwright-core');
const args = process.argv.slice(2);
const shotAt = args.indexOf('--screenshot');
const screenshotFile = shotAt >= 0 ? args.splice(shotAt, 2)[1] : null;
const [evalDir, rolloutDir] = args;
const FLOAT32 = 2e-6;  // the page keeps poses as float32: |x| < 20 m → error < 2e-6 m

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'recoil-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  offline: true,
  viewport: { width: 1400, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run'],
});
const problems = [];
await context.route('**/*', (route) => {
  const url = route.request().url();
  if (url.startsWith('file://')) return route.continue();
  problems.push(`request to ${url}`);
  return route.abort();
});

async function open(file) {
  const page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('request', (r) => {
    if (!r.url().startsWith('file://') && !r.url().startsWith('data:') && !r.url().startsWith('blob:')) problems.push(`request: ${r.url()}`);
  });
  await page.goto(`file://${path.resolve(file)}`);
  await page.waitForFunction(() => window.recoilReplay && window.recoilReplay.ready, null, { timeout: 30000 });
  return page;
}
const state = (page) => page.evaluate(() => window.recoilReplay.state());
const seek = (page, t) => page.evaluate((t) => window.recoilReplay.seek(t), t);

// Grey-level variance of a PNG, decoded by the browser in a page of its own.
async function pixelStats(png) {
  const page = await context.newPage();
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sq = 0, differ = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const g = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += g;
      sq += g * g;
      if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 30) ++differ;
    }
    const mean = sum / n;
    return { variance: sq / n - mean * mean, differ: differ / n, width: c.width, height: c.height };
  }, png.toString('base64'));
  await page.close();
  return stats;
}

function expectPose(shown, row, what) {
  const want = [row.px, row.py, row.pz];
  want.forEach((v, i) => near(shown.position_m[i], v, FLOAT32, `${what}: position[${i}]`));
  // q and −q are the same attitude.
  const q = [row.qw, row.qx, row.qy, row.qz];
  const sign = Math.sign(shown.attitude_wxyz.reduce((s, v, i) => s + v * q[i], 0)) || 1;
  q.forEach((v, i) => near(sign * shown.attitude_wxyz[i], v, FLOAT32, `${what}: attitude[${i}]`));
}

// ---- The eval page ----
const rows = readCsv(path.join(evalDir, 'timeseries.csv'));
const episodesCsv = readCsv(path.join(evalDir, 'episodes.csv'));
const policies = [...new Set(rows.map((r) => r.policy))];
const page = await open(path.join(evalDir, 'replay.html'));
let s = await state(page);
check(JSON.stringify(s.policies.map((p) => p.name)) === JSON.stringify(policies), `policies ${s.policies.map((p) => p.name)}`);

// Not blank: the 3D view has structure.
const canvasShot = await page.locator('#view canvas').screenshot();
const stats = await pixelStats(canvasShot);
check(stats.width > 300 && stats.height > 200, `canvas ${stats.width}×${stats.height}`);
check(stats.variance > 10 && stats.differ > 0.005, `the canvas looks blank: variance ${stats.variance.toFixed(2)}, ${(100 * stats.differ).toFixed(2)} % off the background`);

// The pose at a chosen time, for every policy, in episode 1 (through the episode picker).
const episode = 1;
await page.selectOption('#episode', String(episode));
const flying = policies.filter((p) => !episodesCsv.find((e) => e.policy === p && e.episode === episode).lost);
const ref = trackRows(rows, flying[0], episode);
const shot = shotRows(ref)[0];
check(shot, 'a shot in episode 1');
for (const k of [shot.step - 20, shot.step + 7, ref.length - 1]) {
  const t = ref[k].t;
  await page.fill('#time', String(t));  // the slider, as a person moves it
  s = await state(page);
  check(s.episode === episode, `episode ${s.episode}`);
  near(s.time_s, t, 1e-9, 'time shown');
  for (const name of flying) {
    const p = s.policies.find((x) => x.name === name);
    const row = trackRows(rows, name, episode)[k];
    check(p.step === k, `${name}: step ${p.step} shown at t = ${t}, expected ${k}`);
    expectPose(p, row, `${name} at t = ${t}`);
  }
}

// Side by side: the same poses, each airframe moved by its slot's offset.
await page.click('#layout button[data-layout="side"]');
await seek(page, shot.t);
s = await state(page);
check(s.layout === 'side', 'side-by-side layout');
const offsets = s.policies.map((p) => p.slot_offset_m[1]);
check(new Set(offsets).size === policies.length, `side-by-side offsets ${offsets}`);
for (const name of flying) {
  const p = s.policies.find((x) => x.name === name);
  expectPose(p, trackRows(rows, name, episode)[shot.step], `${name} side by side`);
  near(p.world_position_m[1] - p.slot_offset_m[1], p.position_m[1], 1e-12, `${name}: offset`);
}

// Trigger light and jet of the policy followed.
const name = flying[0];
const warning = ref.find((r) => r.trigger > 0);
check(warning, 'a warning in episode 1');
const lit = async (t) => (await seek(page, t), (await state(page)).policies.find((x) => x.name === name));
check(!(await lit(warning.t - 0.05)).trigger_light, 'the trigger light is off before the warning');
check((await lit(warning.t)).trigger_light, 'the trigger light comes on with the warning');
check((await lit(shot.t)).shot_visible, 'the jet and the recoil arrow at the shot');
check(!(await lit(shot.t - 0.05)).shot_visible, 'no jet before the shot');
await page.evaluate((n) => window.recoilReplay.setFollowed(n), policies.indexOf(name));
const marks = await page.evaluate(() => window.recoilReplay.bookmarks());
near(marks.warning, warning.t, 1e-9, 'bookmark: warning on');
near(marks.shot, shot.t, 1e-9, 'bookmark: shot');
await page.click('#bookmarks button[data-bookmark="peak"]');
s = await state(page);
const peakRow = ref.slice(shot.step).reduce((a, b) => (Math.hypot(b.px, b.py, b.pz) > Math.hypot(a.px, a.py, a.pz) ? b : a));
near(s.time_s, peakRow.t, 1e-9, 'bookmark: peak deviation');

// A lost policy: its trail ends with its rows, the airframe is gone after, the page says so.
const lost = episodesCsv.find((e) => e.lost === 1);
if (lost) {
  await page.selectOption('#episode', String(lost.episode));
  const lostRows = trackRows(rows, lost.policy, lost.episode);
  const end = lostRows[lostRows.length - 1].t;
  await seek(page, end + 0.5);
  s = await state(page);
  const p = s.policies.find((x) => x.name === lost.policy);
  check(p.lost && p.gone && !p.airframe_visible, `${lost.policy}: lost, gone, hidden after its end`);
  check(p.trail_points === lostRows.length, `${lost.policy}: trail of ${p.trail_points} points, ${lostRows.length} rows`);
  const at = (end + 0.01).toFixed(2);
  check(s.banner.includes(`${lost.policy} was lost at t = ${at} s`) && s.banner.includes('trail ends'), `banner: ${s.banner}`);
  check(p.status.includes(`lost at t = ${at} s`), `status: ${p.status}`);
}

// Play at 4×: the time moves on.
await page.evaluate(() => window.recoilReplay.seek(0));
await page.selectOption('#speed', '4');
await page.click('#play');
await page.waitForTimeout(600);
s = await state(page);
check(s.playing && s.speed === 4 && s.time_s > 0.5, `playing at 4×: t = ${s.time_s} after 0.6 s`);
await page.click('#play');

if (screenshotFile) {
  // The picture for the README: side by side, just after the last flying policy's shot in episode 0.
  await page.evaluate(() => window.recoilReplay.setEpisode(0));
  const last = [...policies].reverse().find((p) => !episodesCsv.find((e) => e.policy === p && e.episode === 0).lost);
  await page.evaluate((p) => window.recoilReplay.setFollowed(p), policies.indexOf(last));
  const marks0 = await page.evaluate(() => window.recoilReplay.bookmarks());
  check(marks0.shot != null, `${last}: a shot in episode 0`);
  await page.selectOption('#speed', '1');
  await seek(page, marks0.shot + 0.03);
  await page.waitForTimeout(300);
  await page.screenshot({ path: screenshotFile });
}

// ---- A rollout page: one policy, an episode per environment ----
if (rolloutDir) {
  const rrows = readCsv(path.join(rolloutDir, 'timeseries.csv'));
  const rpage = await open(path.join(rolloutDir, 'replay.html'));
  const env = 3;
  await rpage.selectOption('#episode', String(env));
  const r = trackRows(rrows, undefined, env)[250];
  await seek(rpage, r.t);
  const rs = await state(rpage);
  check(rs.episode_label === `env ${env}`, `rollout episode label ${rs.episode_label}`);
  expectPose(rs.policies[0], r, `rollout env ${env}`);
}

check(s.webgl === true, 'the 3D view has WebGL in the first browser');
await context.close();
fs.rmSync(userDataDir, { recursive: true, force: true });

// ---- Without WebGL: the view says so, the plots and the slider still work ----
const bareDir = fs.mkdtempSync(path.join(os.tmpdir(), 'recoil-chromium-'));
const bare = await chromium.launchPersistentContext(bareDir, {
  executablePath: '/usr/bin/chromium', headless: true, offline: true, viewport: { width: 1400, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-3d-apis', '--disable-webgl', '--no-first-run'],
});
{
  const p = await bare.newPage();
  p.on('pageerror', (e) => problems.push(`no WebGL: page error: ${e.message}`));
  p.on('console', (m) => {
    if (m.type() === 'error') problems.push(`no WebGL: console error: ${m.text()}`);
  });
  await p.goto(`file://${path.resolve(path.join(evalDir, 'replay.html'))}`);
  await p.waitForFunction(() => window.recoilReplay && window.recoilReplay.ready, null, { timeout: 30000 });
  const webgl = await p.evaluate(() => !!document.createElement('canvas').getContext('webgl'));
  check(!webgl, 'the second browser has no WebGL (--disable-3d-apis)');
  const note = p.locator('#webgl-missing');
  check(await note.isVisible(), 'without WebGL the view shows a message');
  check((await note.textContent()).includes('WebGL'), 'the message names WebGL');
  const t = ref[shot.step].t;
  await p.fill('#time', String(t));
  const bs = await p.evaluate(() => window.recoilReplay.state());
  check(bs.webgl === false, 'state says webgl false');
  near(bs.time_s, t, 1e-9, 'no WebGL: the slider moves the time');
  expectPose(bs.policies.find((x) => x.name === flying[0]), ref[shot.step], 'no WebGL: the scene still follows the rows');
  const plotCanvases = p.locator('.uplot canvas');
  check((await plotCanvases.count()) >= 3, `no WebGL: ${await plotCanvases.count()} plots`);
  const plotStats = await (async () => {
    const png = await plotCanvases.first().screenshot();
    const q = await bare.newPage();
    const r = await q.evaluate(async (b64) => {
      const img = new Image();
      img.src = `data:image/png;base64,${b64}`;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      let differ = 0;
      for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 30) ++differ;
      return differ / (d.length / 4);
    }, png.toString('base64'));
    await q.close();
    return r;
  })();
  check(plotStats > 0.005, `no WebGL: the first plot looks blank (${(100 * plotStats).toFixed(2)} % drawn)`);
}
await bare.close();
fs.rmSync(bareDir, { recursive: true, force: true });
if (problems.length) {
  console.error(problems.join('\n'));
  process.exit(1);
}
console.log(`check_page: ${policies.length} policies, canvas variance ${stats.variance.toFixed(1)}, poses match timeseries.csv: ok`);
