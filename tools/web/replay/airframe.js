// The objects of the scene: a policy's set point and its airframe (hub, arms,
// rotors where airframe.rotors puts them, body axes, cannon, trigger light,
// the jet and the recoil arrow).
import * as THREE from 'three';
import { data } from './data.js';

export function makeSetPoint(color) {
  const g = new THREE.Group();
  const ring = new THREE.Mesh(new THREE.TorusGeometry(0.09, 0.006, 8, 40), new THREE.MeshBasicMaterial({ color }));
  g.add(ring);
  const pts = [[-0.14, 0, 0], [0.14, 0, 0], [0, -0.14, 0], [0, 0.14, 0], [0, 0, -1], [0, 0, 0]].map((p) => new THREE.Vector3(...p));
  const cross = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts),
    new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.6 }));
  g.add(cross);
  return g;
}

// The rotors of a policy's airframe, [x, y, z, spin] each in the body frame
// (data.airframes, from airframe.rotors); a page without them: the X quadrotor.
function rotorLayout(policy) {
  const listed = data.airframes && data.airframes[policy] && data.airframes[policy].rotors;
  if (listed && listed.length) return listed;
  const d45 = data.arm_length_m * Math.SQRT1_2;
  return [[d45, d45, 0, 1], [-d45, d45, 0, -1], [-d45, -d45, 0, 1], [d45, -d45, 0, -1]];  // mixer.hpp's numbering
}

// The airframe: hub, an arm to each rotor, the rotors where airframe.rotors puts them
// (front ones orange), body axes, cannon and its axis, trigger light, the jet and the recoil arrow.
export function makeAirframe(color, policy) {
  const g = new THREE.Group();
  const bodyMat = new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.2 });
  const dark = new THREE.MeshStandardMaterial({ color: '#2a2e35', roughness: 0.7 });
  g.add(new THREE.Mesh(new THREE.BoxGeometry(0.16, 0.16, 0.06), bodyMat));
  const rotors = [];
  rotorLayout(policy).forEach(([x, y, z, spin]) => {
    const a = new THREE.Mesh(new THREE.BoxGeometry(Math.hypot(x, y), 0.022, 0.018), dark);
    a.position.set(x / 2, y / 2, 0);
    a.rotation.z = Math.atan2(y, x);
    g.add(a);
    const front = x > 1e-9;
    const r = new THREE.Group();
    r.position.set(x, y, z + 0.03);
    const disc = new THREE.Mesh(new THREE.CylinderGeometry(0.11, 0.11, 0.004, 32),
      new THREE.MeshStandardMaterial({ color: front ? '#ff9a3c' : '#9aa4b0', transparent: true, opacity: 0.28, depthWrite: false }));
    disc.rotation.x = Math.PI / 2;  // a cylinder's axis is its y
    r.add(disc);
    const blades = new THREE.Mesh(new THREE.BoxGeometry(0.2, 0.018, 0.004),
      new THREE.MeshStandardMaterial({ color: front ? '#ff8a1c' : '#c8d0da' }));
    r.add(blades);
    r.add(new THREE.Mesh(new THREE.CylinderGeometry(0.015, 0.015, 0.03, 12).rotateX(Math.PI / 2), dark));
    // Spin s: the yaw reaction torque on the body is s c_q f, so the rotor turns about −s z.
    r.userData = { blades, spin };
    g.add(r);
    rotors.push(r);
  });
  const axes = new THREE.AxesHelper(0.32);
  axes.setColors(new THREE.Color('#ff5050'), new THREE.Color('#50e050'), new THREE.Color('#5090ff'));
  axes.material.depthTest = false;
  axes.renderOrder = 2;
  g.add(axes);
  const barrel = new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.024, 0.2, 16),
    new THREE.MeshStandardMaterial({ color: '#2a5cc8', roughness: 0.4, metalness: 0.5 }));
  barrel.rotation.z = -Math.PI / 2;  // its y axis onto body +x
  barrel.position.set(0.14, 0, -0.03);
  g.add(barrel);
  const axisLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0.24, 0, -0.03), new THREE.Vector3(1.6, 0, -0.03)]),
    new THREE.LineDashedMaterial({ color: '#ffd84a', dashSize: 0.05, gapSize: 0.035, transparent: true, opacity: 0.85 }));
  axisLine.computeLineDistances();
  g.add(axisLine);
  const lampOff = new THREE.MeshStandardMaterial({ color: '#402a28', emissive: '#000000' });
  const lampOn = new THREE.MeshStandardMaterial({ color: '#ff2a1a', emissive: '#ff2a1a', emissiveIntensity: 2.5 });
  const lamp = new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 12), lampOff);
  lamp.position.set(0, 0, 0.06);
  g.add(lamp);
  const halo = new THREE.Mesh(new THREE.SphereGeometry(0.09, 16, 12),
    new THREE.MeshBasicMaterial({ color: '#ff3020', transparent: true, opacity: 0.35, depthWrite: false, blending: THREE.AdditiveBlending }));
  halo.position.copy(lamp.position);
  halo.visible = false;
  g.add(halo);
  const glow = new THREE.PointLight('#ff3020', 0, 1.2, 1.5);
  glow.position.set(0, 0, 0.1);
  g.add(glow);
  // The jet: a beam from the nozzle along the cannon axis.
  const jet = new THREE.Mesh(new THREE.CylinderGeometry(0.012, 0.035, 4, 16, 1, true).translate(0, 2, 0).rotateZ(-Math.PI / 2),
    new THREE.MeshBasicMaterial({ color: '#58b8ff', transparent: true, opacity: 0.7, depthWrite: false, side: THREE.DoubleSide }));
  jet.position.set(0.24, 0, -0.03);
  jet.visible = false;
  g.add(jet);
  const recoil = new THREE.ArrowHelper(new THREE.Vector3(-1, 0, 0), new THREE.Vector3(0, 0, 0), 1, '#ff4030', 0.18, 0.09);
  recoil.visible = false;
  recoil.line.material.linewidth = 2;
  g.add(recoil);
  return { group: g, rotors, lamp, lampOn, lampOff, halo, glow, jet, recoil };
}
