// The replay page: the airframes of every policy over one episode in three.js,
// with a time slider, bookmarks and three small uPlot plots. The page's
// modules: data.js (the data block recoil writes, decoded), airframe.js (the
// objects of the scene), camera.js (the orbit), plots.js (uPlot), webgl.js
// (the renderer, or a message without WebGL); this one holds the page's state,
// the controls and the drawing of a moment. window.recoilReplay is the hook
// the browser tests read the page's state through.
/*! recoil's replay page. It bundles three.js 0.187.0 (MIT License, Copyright 2010-2026 Three.js Authors)
    and uPlot 1.6.32 (MIT License, Copyright (c) 2025 Leon Sorokin). */
import * as THREE from 'three';
import 'uplot/dist/uPlot.min.css';
import './replay.css';
import { makeAirframe, makeSetPoint } from './airframe.js';
import { makeOrbit } from './camera.js';
import { $, AUX, COLORS, auxAt, data, dt, fmt, track, tracks } from './data.js';
import { makePlots } from './plots.js';
import { makeRenderer } from './webgl.js';

// ---- Page state ----
const state = {
  time: 0,
  episode: 0,
  playing: false,
  speed: 1,
  layout: 'overlay',
  follow: true,
  followed: 0,
  visible: data.policies.map(() => true),
};

// ---- Scene: recoil's world frame, z up ----
const view = $('view');
const renderer = makeRenderer(view);  // without WebGL: a message in the view, and the rest works
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
view.prepend(renderer.domElement);
renderer.domElement.tabIndex = 0;
const scene = new THREE.Scene();
scene.background = new THREE.Color('#101317');
scene.fog = new THREE.Fog('#101317', 14, 40);
const camera = new THREE.PerspectiveCamera(45, 1, 0.02, 200);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight('#dfe8ff', '#30281e', 1.6));
const sun = new THREE.DirectionalLight('#ffffff', 1.8);
sun.position.set(-3, -5, 8);
scene.add(sun);

const grid = new THREE.GridHelper(20, 40, '#3a4250', '#262c35');
grid.rotation.x = Math.PI / 2;  // GridHelper lies in x–z; ours in x–y
grid.position.z = -1;
scene.add(grid);

// One slot per policy: its airframe, trail, set point and name tag.
const slots = data.policies.map((name, i) => {
  const color = COLORS[i % COLORS.length];
  const root = new THREE.Group();
  scene.add(root);
  const setPoint = makeSetPoint('#30d070');
  root.add(setPoint);
  const frame = makeAirframe(color, i);
  root.add(frame.group);
  const trailGeometry = new THREE.BufferGeometry();
  const trail = new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.9 }));
  trail.frustumCulled = false;
  root.add(trail);
  const lostMark = new THREE.Mesh(new THREE.OctahedronGeometry(0.06), new THREE.MeshBasicMaterial({ color: '#ff4030', wireframe: true }));
  lostMark.visible = false;
  root.add(lostMark);
  const tag = document.createElement('div');
  tag.className = 'tag';
  tag.style.borderColor = color;
  $('labels').append(tag);
  return { name, color, root, setPoint, frame, trail, trailGeometry, lostMark, tag, offset: new THREE.Vector3(), k: -1,
    shown: { step: -1, ended: false, trigger: false, shot: false } };
});

// Side-by-side: the policies a few metres apart along world y.
let sideSpacing = 1.6;
{
  let span = 0;
  for (const t of tracks) {
    if (t.lost) continue;
    for (let k = 0; k < t.n; ++k) span = Math.max(span, Math.abs(t.pose[k * 7 + 1]));
  }
  sideSpacing = Math.min(6, Math.max(1.6, 2 * span + 1));
}
function applyLayout() {
  const n = slots.length;
  slots.forEach((s, i) => {
    s.offset.set(0, state.layout === 'side' ? (i - (n - 1) / 2) * -sideSpacing : 0, 0);
    s.root.position.copy(s.offset);
    s.setPoint.visible = state.layout === 'side' || i === 0;
  });
  for (const b of $('layout').querySelectorAll('button')) b.classList.toggle('on', b.dataset.layout === state.layout);
}

// ---- Camera ----
function defaultDistance() {
  return state.layout === 'side' ? Math.max(2.4, sideSpacing * slots.length * 0.9) : 2.4;
}
const { orbit, resetView, placeCamera } = makeOrbit(camera, renderer.domElement, { state, defaultDistance });

// ---- Plots ----
const { buildPlots, redrawPlots, resizePlots, showSeries } = makePlots({ state, slots, seek });

// ---- The controls ----
const duration = () => Math.max(...tracks.filter((t) => t.episode === state.episode).map((t) => t.end_s - dt), 0);
function fillControls() {
  $('title').textContent = `${data.title} · replay`;
  $('command').textContent = data.command;
  $('command').title = data.command;
  const episode = $('episode');
  data.episodes.forEach((label, i) => episode.add(new Option(label, String(i))));
  episode.addEventListener('change', () => setEpisode(Number(episode.value)));
  const list = $('policies');
  data.policies.forEach((name, p) => {
    const row = document.createElement('div');
    row.className = 'policy';
    row.innerHTML = `<input type="checkbox" checked aria-label="show"><span class="name"><i class="sw"></i></span>
      <label class="follow"><input type="radio" name="followed"> follow</label><span class="status"></span>`;
    row.querySelector('.sw').style.background = slots[p].color;
    row.querySelector('.name').append(name);
    const box = row.querySelector('input[type=checkbox]');
    box.addEventListener('change', () => setVisible(p, box.checked));
    const radio = row.querySelector('input[type=radio]');
    radio.checked = p === state.followed;
    radio.addEventListener('change', () => setFollowed(p));
    list.append(row);
    slots[p].row = row;
  });
  $('layout').addEventListener('click', (e) => {
    if (e.target.dataset.layout) setLayout(e.target.dataset.layout);
  });
  $('follow').addEventListener('change', (e) => (state.follow = e.target.checked));
  $('reset-view').addEventListener('click', () => {
    resetView();
    state.follow = true;
    $('follow').checked = true;
  });
  $('bookmarks').addEventListener('click', (e) => {
    if (e.target.dataset.bookmark) jump(e.target.dataset.bookmark);
  });
  $('play').addEventListener('click', () => (state.playing ? pause() : play()));
  $('time').addEventListener('input', (e) => seek(Number(e.target.value)));
  $('speed').addEventListener('change', (e) => (state.speed = Number(e.target.value)));
  window.addEventListener('keydown', (e) => {
    // Buttons, boxes and the slider handle their own keys (a space on the play button would toggle twice).
    if (['SELECT', 'BUTTON', 'INPUT'].includes(e.target.tagName)) return;
    if (e.key === ' ') {
      e.preventDefault();
      state.playing ? pause() : play();
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      e.preventDefault();
      pause();
      seek(state.time + (e.key === 'ArrowRight' ? dt : -dt));
    }
  });
}

function bookmarkTime(name) {
  const t = track(state.followed, state.episode);
  if (!t || t[name] < 0) return null;
  return t.t0_s + t[name] * dt;
}
function refreshPanel() {
  const lostTexts = [];
  data.policies.forEach((name, p) => {
    const t = track(p, state.episode);
    const status = slots[p].row.querySelector('.status');
    let text = '', lost = false;
    if (!t) text = 'not in this episode';
    else if (t.lost) {
      lost = true;
      const bound = t.diverged ? 'the simulation diverged' : data.max_error_m > 0 ? `left the ${fmt(data.max_error_m, 1)} m sphere` : 'left the error bound';
      text = `lost at t = ${fmt(t.end_s)} s (${bound}); its trail ends there`;
      lostTexts.push(`${name} was lost at t = ${fmt(t.end_s)} s in ${data.episodes[state.episode]} (${bound}): its trail ends there.`);
    } else {
      text = `peak ${fmt(t.peak_m, 3)} m after the shot`;
    }
    status.textContent = text;
    status.classList.toggle('lost', lost);
  });
  const banner = $('banner');
  banner.replaceChildren();
  for (const line of [data.note ? `This page ${data.note}.` : '', ...lostTexts]) {
    if (!line) continue;
    const div = document.createElement('div');
    div.textContent = line;
    banner.append(div);
  }
  banner.hidden = banner.childElementCount === 0;
  $('bookmark-of').textContent = `(${data.policies[state.followed]})`;
  for (const b of $('bookmarks').querySelectorAll('button')) {
    const t = bookmarkTime(b.dataset.bookmark);
    const label = { warning: 'Warning on', shot: 'Shot', peak: 'Peak deviation' }[b.dataset.bookmark];
    const extra = b.dataset.bookmark === 'peak' && t != null ? `, ${fmt(track(state.followed, state.episode).peak_m, 3)} m` : '';
    b.textContent = t == null ? `${label}: none` : `${label} · ${fmt(t)} s${extra}`;
    b.disabled = t == null;
  }
  const T = duration();
  $('time').max = String(T);
  $('time').step = String(dt);
}

function rebuildTrails() {
  slots.forEach((s, p) => {
    const t = track(p, state.episode);
    // A diverged episode's rows turn non-finite: its trail stops at the last finite one.
    let n = t ? t.n : 0;
    for (let k = 0; k < n; ++k)
      if (!t.pose.subarray(k * 7, k * 7 + 7).every(Number.isFinite)) {
        n = k;
        break;
      }
    s.finite = n;
    const positions = new Float32Array(Math.max(n, 1) * 3);
    for (let k = 0; k < n; ++k) positions.set(t.pose.subarray(k * 7, k * 7 + 3), k * 3);
    s.trailGeometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    s.trailGeometry.setDrawRange(0, 0);
    s.trailGeometry.computeBoundingSphere();
  });
}

// ---- Showing a moment ----
const q0 = new THREE.Quaternion(), q1 = new THREE.Quaternion();
const SHOT_HOLD_S = 0.3;  // the jet and the arrow stay this long after the shot, to be seen
let lastFrameTime = performance.now();
// Puts every object where the time shown says; draw() renders them.
function update(now) {
  const wall = (now - lastFrameTime) / 1000;
  lastFrameTime = now;
  slots.forEach((s, p) => {
    const t = track(p, state.episode);
    const f = s.frame;
    const visible = state.visible[p] && !!t;
    s.root.visible = visible;
    s.tag.style.display = visible ? '' : 'none';
    if (!t) return;
    let x = (state.time - t.t0_s) / dt;
    if (Math.abs(x - Math.round(x)) < 1e-6) x = Math.round(x);
    const ended = x > t.n - 1;
    const k = Math.max(0, Math.min(t.n - 1, Math.floor(x)));
    const a = ended || k + 1 >= t.n ? 0 : Math.max(0, x - k);
    const o = k * 7, o1 = Math.min(k + 1, t.n - 1) * 7, P = t.pose;
    f.group.position.set(P[o] + a * (P[o1] - P[o]), P[o + 1] + a * (P[o1 + 1] - P[o + 1]), P[o + 2] + a * (P[o1 + 2] - P[o + 2]));
    q0.set(P[o + 4], P[o + 5], P[o + 6], P[o + 3]);
    q1.set(P[o1 + 4], P[o1 + 5], P[o1 + 6], P[o1 + 3]);
    f.group.quaternion.slerpQuaternions(q0, q1, a);
    // A lost airframe is gone after its last step: the trail ends and a mark stays.
    const gone = t.lost && state.time >= t.end_s - 1e-9 && x > t.n - 1 + 1e-6;
    f.group.visible = !gone && k < s.finite;
    s.lostMark.visible = gone;
    const last = Math.max(0, s.finite - 1) * 7;
    if (gone) s.lostMark.position.set(P[last], P[last + 1], P[last + 2]);
    s.trailGeometry.setDrawRange(0, Math.min(s.finite, k + 1));
    // Trigger light, rotors, jet and recoil arrow from the step shown.
    const trigger = auxAt(t, k, 'trigger');
    const on = trigger > 0 && !ended;
    f.lamp.material = on ? f.lampOn : f.lampOff;
    f.halo.visible = on;
    f.glow.intensity = on ? 2.5 * Math.min(1, trigger) : 0;
    for (let r = 0; r < f.rotors.length; ++r) {
      const rotor = f.rotors[r];
      const speed = `rotor_${r + 1}` in AUX ? auxAt(t, k, `rotor_${r + 1}`) : 0;
      rotor.userData.blades.rotation.z -= rotor.userData.spin * speed * 0.04 * Math.min(wall, 0.1) * (state.playing ? state.speed : 0.15);
    }
    let shotStep = -1;
    for (let j = k; j >= 0 && (k - j) * dt <= SHOT_HOLD_S; --j) {
      const fx = auxAt(t, j, 'fd_x'), fy = auxAt(t, j, 'fd_y'), fz = auxAt(t, j, 'fd_z');
      if (Math.hypot(fx, fy, fz) > 1) {
        shotStep = j;
        break;
      }
    }
    const shotNow = shotStep === k && !ended;
    if (shotStep >= 0 && !gone) {
      const fx = auxAt(t, shotStep, 'fd_x'), fy = auxAt(t, shotStep, 'fd_y'), fz = auxAt(t, shotStep, 'fd_z');
      const fn = Math.hypot(fx, fy, fz);
      const fade = 1 - Math.min(1, (x - shotStep) * dt / SHOT_HOLD_S);
      f.jet.visible = true;
      f.jet.material.opacity = 0.25 + 0.6 * fade;
      f.recoil.visible = true;
      f.recoil.setDirection(new THREE.Vector3(fx / fn, fy / fn, fz / fn));  // body frame: the arrow is in the airframe group
      f.recoil.setLength(Math.max(0.2, fn / 1000), 0.18, 0.09);
    } else {
      f.jet.visible = false;
      f.recoil.visible = false;
    }
    s.shown = { step: k, ended, trigger: on, shot: shotNow, shot_visible: f.jet.visible, gone };
  });
  // Camera target: the followed airframe.
  const followedSlot = slots[state.followed];
  if (state.follow && followedSlot && followedSlot.root.visible) {
    const p = new THREE.Vector3();
    (followedSlot.frame.group.visible ? followedSlot.frame.group : followedSlot.lostMark).getWorldPosition(p);
    orbit.target.lerp(p, state.playing ? 0.12 : 1);
  }
}
function draw() {
  placeCamera();
  renderer.render(scene, camera);
  // Name tags over the airframes.
  const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
  slots.forEach((s, p) => {
    if (s.tag.style.display === 'none') return;
    const v = new THREE.Vector3();
    (s.frame.group.visible ? s.frame.group : s.lostMark).getWorldPosition(v);
    v.z += 0.12;
    v.project(camera);
    const behind = v.z > 1;
    s.tag.style.visibility = behind ? 'hidden' : 'visible';
    s.tag.style.left = `${((v.x + 1) / 2) * w}px`;
    // Overlaid airframes share a place: their tags stack.
    const stack = state.layout === 'overlay' ? slots.slice(0, p).filter((o, j) => state.visible[j] && o.tag.style.display !== 'none').length : 0;
    s.tag.style.top = `${((1 - v.y) / 2) * h - stack * 20}px`;
    const t = track(p, state.episode);
    const text = s.shown.gone ? `${s.name}: lost at ${fmt(t.end_s)} s` : s.name;
    if (s.tag.textContent !== text) s.tag.textContent = text;
    s.tag.classList.toggle('lost', !!s.shown.gone);
  });
  $('hud-time').textContent = `t = ${fmt(state.time)} s`;
  $('hud-trigger').classList.toggle('on', slots.some((s, p) => state.visible[p] && s.shown.trigger));
  $('hud-shot').classList.toggle('on', slots.some((s, p) => state.visible[p] && s.shown.shot_visible));
  $('time-text').textContent = `${fmt(state.time)} / ${fmt(duration())} s`;
}

function seek(t) {
  state.time = Math.max(0, Math.min(duration(), Number.isFinite(t) ? t : 0));
  $('time').value = String(state.time);
  redrawPlots();
}
function play() {
  if (state.time >= duration() - 1e-9) seek(0);
  state.playing = true;
  $('play').textContent = '❚❚';
}
function pause() {
  state.playing = false;
  $('play').textContent = '▶';
}
function setEpisode(e) {
  state.episode = Math.max(0, Math.min(data.episodes.length - 1, e));
  $('episode').value = String(state.episode);
  rebuildTrails();
  buildPlots();
  refreshPanel();
  seek(Math.min(state.time, duration()));
}
function setVisible(p, on) {
  state.visible[p] = on;
  slots[p].row.querySelector('input[type=checkbox]').checked = on;
  showSeries(p, on);
}
function setFollowed(p) {
  state.followed = p;
  slots[p].row.querySelector('input[type=radio]').checked = true;
  refreshPanel();
  redrawPlots();
}
function setLayout(layout) {
  state.layout = layout === 'side' ? 'side' : 'overlay';
  applyLayout();
  orbit.distance = defaultDistance();
}
function jump(name) {
  const t = bookmarkTime(name);
  if (t == null) return;
  pause();
  seek(t);
}

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  resizePlots();
}

function frame(now) {
  if (state.playing) {
    const wall = Math.min(0.1, (now - lastFrameTime) / 1000);
    const T = duration();
    state.time = Math.min(T, state.time + wall * state.speed);
    $('time').value = String(state.time);
    redrawPlots();
    if (state.time >= T) pause();
  }
  update(now);
  draw();
  requestAnimationFrame(frame);
}

// ---- The hook the tests read ----
window.recoilReplay = {
  seek,
  play,
  pause,
  setEpisode,
  setLayout,
  setFollowed,
  setVisible,
  jump,
  setSpeed: (s) => {
    state.speed = s;
    $('speed').value = String(s);
  },
  bookmarks: () => ({ warning: bookmarkTime('warning'), shot: bookmarkTime('shot'), peak: bookmarkTime('peak') }),
  // What the page shows now; a pose is read back from the three.js objects,
  // in recoil's world frame (the side-by-side offset taken off).
  state() {
    update(performance.now());
    return {
      time_s: state.time,
      duration_s: duration(),
      episode: state.episode,
      episode_label: data.episodes[state.episode],
      layout: state.layout,
      playing: state.playing,
      speed: state.speed,
      followed: state.followed,
      banner: $('banner').hidden ? '' : $('banner').textContent,
      webgl: renderer.webgl,
      policies: slots.map((s, p) => {
        const g = s.frame.group;
        return {
          name: s.name,
          visible: state.visible[p] && s.root.visible,
          airframe_visible: g.visible && s.root.visible,
          step: s.shown.step,
          ended: s.shown.ended,
          lost: !!(track(p, state.episode) || {}).lost,
          gone: !!s.shown.gone,
          position_m: [g.position.x, g.position.y, g.position.z],
          world_position_m: [g.position.x + s.offset.x, g.position.y + s.offset.y, g.position.z + s.offset.z],
          attitude_wxyz: [g.quaternion.w, g.quaternion.x, g.quaternion.y, g.quaternion.z],
          slot_offset_m: [s.offset.x, s.offset.y, s.offset.z],
          trail_points: s.trailGeometry.drawRange.count,
          trigger_light: s.shown.trigger,
          shot_visible: !!s.shown.shot_visible,
          status: s.row.querySelector('.status').textContent,
          // The rotors drawn, read back from the three.js objects: body-frame position and spin.
          rotors: s.frame.rotors.map((r) => ({ position_m: [r.position.x, r.position.y, r.position.z - 0.03],
            spin: r.userData.spin, blade_angle_rad: r.userData.blades.rotation.z })),
        };
      }),
    };
  },
};

state.followed = Math.max(0, data.policies.findIndex((_, p) => track(p, 0) && !track(p, 0).lost));
fillControls();
resetView();
applyLayout();
setEpisode(0);
new ResizeObserver(resize).observe(view);
resize();
update(performance.now());
draw();
window.recoilReplay.ready = true;
document.body.dataset.ready = 'true';
requestAnimationFrame(frame);
