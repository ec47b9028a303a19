// The 3D view needs WebGL. Without it (a browser with WebGL turned off, a
// machine without a graphics path, headless chromium with --disable-3d-apis)
// the view says so, and the plots, the slider, the bookmarks and the tables
// work as before: the scene is kept up to date, only nothing draws it.
import * as THREE from 'three';

function webglAvailable() {
  try {
    const canvas = document.createElement('canvas');
    const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
    if (!gl) return false;
    const lose = gl.getExtension('WEBGL_lose_context');
    if (lose) lose.loseContext();  // a probe: give the context back
    return true;
  } catch (e) {
    return false;
  }
}

// A three.js renderer, or a stand-in with the same few methods that draws
// nothing, after putting the message into `view`. `webgl` says which.
export function makeRenderer(view) {
  if (webglAvailable()) {
    try {
      const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
      renderer.webgl = true;
      return renderer;
    } catch (e) {
      // a context the probe got but three.js could not: as without WebGL
    }
  }
  const note = document.createElement('div');
  note.id = 'webgl-missing';
  note.textContent = 'No 3D view: this browser gives the page no WebGL (it is turned off, or there is no graphics driver). ' +
    'The plots, the time slider and the bookmarks below work without it.';
  view.append(note);
  const canvas = document.createElement('canvas');
  return {
    webgl: false,
    domElement: canvas,
    setPixelRatio() {},
    setSize() {},
    render() {},
  };
}
