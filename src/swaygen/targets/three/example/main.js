// A lit, shadowed field of grass moved by one effect of this package, with every per-frame
// input wired: the wind, a player walking a circle through the field and, for an effect with
// shot slots, a hit every two seconds. ?effect=NAME picks the effect (default: foliage if
// the package has it, else the first one).
import * as THREE from "three";
import * as effects from "swaygen-three";

const names = effects.EFFECTS;
const wanted = new URLSearchParams(location.search).get("effect");
const name = names.includes(wanted) ? wanted : names.includes("foliage") ? "foliage" : names[0];
const effect = effects[name];

// Blades standing along +y, root at 0, tip at `height`; the painted data (the effect's
// CHANNELS) in the vertex colour: a phase (or a variation) per blade, and for every other
// channel (loose, flutter, bend_stiffness, ...) how far up the blade the vertex is.
function rand(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296);
}

function paint(channel, up, blade) {
  return /phase|variation/.test(channel.name) ? blade : up;
}

function field(count, size, height) {
  const r = rand(11);
  const positions = [], normals = [], uvs = [], colors = [], index = [];
  const segments = 4;
  for (let b = 0; b < count; b++) {
    const x = (r() - 0.5) * size, z = (r() - 0.5) * size, turn = r() * Math.PI;
    const h = height * (0.7 + 0.6 * r()), w = 0.05, phase = r();
    const c = Math.cos(turn), s = Math.sin(turn);
    const first = positions.length / 3;
    for (let i = 0; i <= segments; i++) {
      const up = i / segments;
      for (const across of [-1, 1]) {
        const half = across * w * (1 - 0.85 * up) * 0.5;
        positions.push(x + c * half, up * h, z + s * half);
        normals.push(-s, 0, c);
        uvs.push((across + 1) / 2, up);
        const rgba = [up, up, up, 1];
        for (const ch of effect.CHANNELS) {
          if (ch.attribute !== "color") continue;
          for (const k of ch.components) rgba["xyzw".indexOf(k)] = paint(ch, up, phase);
        }
        colors.push(...rgba);
      }
      if (i < segments) {
        const a = first + 2 * i;
        index.push(a, a + 1, a + 2, a + 1, a + 3, a + 2);
      }
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
  g.setAttribute("normal", new THREE.Float32BufferAttribute(normals, 3));
  g.setAttribute("uv", new THREE.Float32BufferAttribute(uvs, 2));
  g.setAttribute("color", new THREE.Float32BufferAttribute(colors, 4));
  g.setIndex(index);
  return g;
}

const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(Math.min(devicePixelRatio, 2));
renderer.setSize(innerWidth, innerHeight);
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = THREE.PCFShadowMap;
document.body.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x9bc4e2);
const camera = new THREE.PerspectiveCamera(50, innerWidth / innerHeight, 0.1, 100);
camera.position.set(0, 2.2, 5.5);
camera.lookAt(0, 0.3, 0);

const sun = new THREE.DirectionalLight(0xfff4e0, 2.5);
sun.position.set(3, 6, 2);
sun.castShadow = true;
sun.shadow.mapSize.set(1024, 1024);
sun.shadow.bias = -0.0005;
sun.shadow.normalBias = 0.02;
Object.assign(sun.shadow.camera, { left: -5, right: 5, top: 5, bottom: -5, near: 0.5, far: 20 });
scene.add(sun, new THREE.HemisphereLight(0xcfe8ff, 0x4a3b20, 0.8));

const ground = new THREE.Mesh(new THREE.PlaneGeometry(12, 12), new THREE.MeshStandardMaterial({ color: 0x6b5a3a, roughness: 1 }));
ground.rotation.x = -Math.PI / 2;
ground.receiveShadow = true;
scene.add(ground);

// The effect's material: its smallest compiled sizes that hold one player and two shots.
const sway = effect.swayMaterial(new THREE.MeshStandardMaterial({ color: 0x5f9e3a, roughness: 0.8, side: THREE.DoubleSide }), { players: 1, shots: 2 });
const grass = sway.apply(new THREE.Mesh(field(2500, 8, 0.5)));
grass.castShadow = true;
grass.receiveShadow = true;
scene.add(grass);

const walker = new THREE.Mesh(new THREE.SphereGeometry(0.15, 16, 8), new THREE.MeshStandardMaterial({ color: 0xd04030 }));
walker.castShadow = true;
scene.add(walker);

// The per-frame inputs: wind once (xyz = direction * strength, w = speed / gust frequency),
// the player and the clock every frame, a shot now and then (at the last update's time).
const driver = effect.createSwayDriver([sway], { renderer });  // the renderer runs an effect's fields
driver.setWind([0.35, 0, 0.15, 1.6]);
let lastShot = -Infinity;

function frameAt(t) {
  const angle = 0.4 * t;
  const position = [2 * Math.cos(angle), 0, 2 * Math.sin(angle)];
  const movement = [-0.8 * Math.sin(angle), 0, 0.8 * Math.cos(angle)];
  walker.position.set(position[0], 0.15, position[2]);
  driver.setPlayers([{ position, movement }]);
  driver.update(t);
  if (t - lastShot >= 2) {
    lastShot = t;
    driver.addShot([Math.sin(t) * 2, 0.3, Math.cos(t) * 2], [0, 0, -1], 1.5);
  }
}

const hud = document.getElementById("hud");
hud.textContent = `swaygen-three: ${name} (${sway.variants.join(", ")}); effects: ${names.join(", ")}`;
addEventListener("resize", () => {
  camera.aspect = innerWidth / innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(innerWidth, innerHeight);
});

const timer = new THREE.Timer();
timer.connect(document);  // no jump after the tab was hidden
let frames = 0;
renderer.setAnimationLoop((now) => {
  timer.update(now);
  frameAt(timer.getElapsed());
  renderer.render(scene, camera);
  frames++;
});

// For tests and tinkering: the scene, and frameAt(t) to pose it at time t.
window.swayExample = { THREE, renderer, scene, camera, sun, grass, sway, driver, effect: name, frameAt, frames: () => frames };
