// The three.js field test page: a module's swayMaterial() with a field, its driver given the
// renderer, a grass patch drawn each frame (the vertex stage reads the field), the field's state
// read back frame by frame (base64 float32, row 0 first). Every console error is collected.
import * as THREE from "three";

const errors = [];
const warnings = [];
const original = { error: console.error, warn: console.warn };
console.error = (...args) => { errors.push(args.map(String).join(" ")); original.error(...args); };
console.warn = (...args) => { warnings.push(args.map(String).join(" ")); original.warn(...args); };
window.addEventListener("error", (e) => errors.push(`uncaught: ${e.message}`));
window.addEventListener("unhandledrejection", (e) => errors.push(`unhandled: ${e.reason}`));

let renderer = null;
let run = null;

window.swayReady = (async () => {
  try {
    renderer = new THREE.WebGLRenderer({ canvas: document.getElementById("c"), antialias: false });
    renderer.debug.onShaderError = (gl, program, vs, fs) => {
      errors.push(`${gl.getProgramInfoLog(program)} | ${gl.getShaderInfoLog(vs)} | ${gl.getShaderInfoLog(fs)}`);
    };
    return { ok: true, revision: THREE.REVISION };
  } catch (e) {
    return { ok: false, reason: String(e) };
  }
})();

function base64(floats) {
  const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

// A patch of grass: a plane of 8 x 8 quads per metre, 2 m wide, coloured as the Crysis layout
// reads it (blue: how far up the blade, green: its phase).
function patch() {
  const g = new THREE.PlaneGeometry(2, 0.5, 16, 4);
  g.translate(0, 0.25, 0);
  const uv = g.attributes.uv;
  const colors = [];
  for (let i = 0; i < uv.count; i++) colors.push(0.5, (i % 7) / 7, uv.getY(i), 1);
  g.setAttribute("color", new THREE.Float32BufferAttribute(colors, 4));
  return g;
}

window.startField = async (modulePath, options, fieldName) => {
  const mod = await import(modulePath);
  const sway = mod.swayMaterial(new THREE.MeshStandardMaterial({ color: 0x66aa44, side: THREE.DoubleSide }), options);
  const scene = new THREE.Scene();
  const mesh = sway.apply(new THREE.Mesh(patch()));
  scene.add(mesh, new THREE.AmbientLight(0xffffff, 1));
  const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 100);
  camera.position.set(0, 2, 4);
  camera.lookAt(0, 0, 0);
  const driver = mod.createSwayDriver([sway], { renderer });
  run = { mod, sway, driver, scene, camera, field: sway.fields[fieldName] };
  return { fields: mod.FIELDS, size: run.field.size, sizes: sway.sizes, errors, warnings };
};

// frames: [{t, dt, players: [{position: [x, y, z, w], movement: [...]}]}]; read: return states
window.stepField = (frames, read) => {
  const f = run.field;
  const buf = new Float32Array(f.size * f.size * 4);
  const states = [];
  const origins = [];
  let reads = true;
  for (const frame of frames) {
    run.driver.setPlayers(frame.players);
    run.driver.update(frame.t, frame.dt);
    renderer.render(run.scene, run.camera);
    origins.push(f.origin);
    const u = run.sway.uniforms;
    const spec = run.mod.FIELDS.find((x) => x.name === f.name);
    reads = reads && u[spec.texture].value === f.renderTarget.texture &&
      u[spec.origin].value.x === f.origin[0] && u[spec.origin].value.y === f.origin[1];
    if (read) {
      renderer.readRenderTargetPixels(f.renderTarget, 0, 0, f.size, f.size, buf);
      states.push(base64(buf));
    }
  }
  const gl = renderer.getContext();
  return { states, origins, reads, errors: [...errors], warnings: [...warnings], glError: gl.getError() };
};
