// The camera: an orbit around a target that follows the airframe. A drag
// turns it; a right-drag or a shift-drag pans (and stops following); the
// wheel zooms.
import * as THREE from 'three';
import { $ } from './data.js';

// `defaultDistance()` is the distance a reset starts from (the layout decides it).
export function makeOrbit(camera, el, { state, defaultDistance }) {
  const orbit = { azimuth: -1.05, elevation: 0.32, distance: 2.4, target: new THREE.Vector3() };
  function resetView() {
    orbit.azimuth = -1.05;
    orbit.elevation = 0.32;
    orbit.distance = defaultDistance();
    orbit.target.set(0, 0, 0);
  }
  function placeCamera() {
    const c = Math.cos(orbit.elevation);
    camera.position.set(orbit.target.x + orbit.distance * c * Math.cos(orbit.azimuth),
      orbit.target.y + orbit.distance * c * Math.sin(orbit.azimuth), orbit.target.z + orbit.distance * Math.sin(orbit.elevation));
    camera.lookAt(orbit.target);
  }
  {
    let drag = null;
    el.addEventListener('contextmenu', (e) => e.preventDefault());
    el.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
      el.setPointerCapture(e.pointerId);
    });
    el.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      if (drag.pan) {
        const scale = orbit.distance / el.clientHeight;
        const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
        const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
        orbit.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
        state.follow = false;
        $('follow').checked = false;
      } else {
        orbit.azimuth -= dx * 0.008;
        orbit.elevation = Math.max(-1.4, Math.min(1.5, orbit.elevation + dy * 0.008));
      }
    });
    el.addEventListener('pointerup', () => (drag = null));
    el.addEventListener('wheel', (e) => {
      e.preventDefault();
      orbit.distance = Math.max(0.4, Math.min(60, orbit.distance * Math.exp(e.deltaY * 0.001)));
    }, { passive: false });
  }
  return { orbit, resetView, placeCamera };
}
