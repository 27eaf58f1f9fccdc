// swaygen playground (`swaygen serve`): edit a .sway source, rebuild it on the server after each
// pause in typing, and draw the chosen variant's emitted GLSL ES 3.00 vertex stage in WebGL2 on
// a procedural scene, through SwayManifestDriver (manifest_driver.js). The fragment stage is the
// page's own (as an engine brings its material): it reads the varyings the manifest lists and
// lights the scene (Lambert on `sway_normal` where the effect computes normals). Where the
// browser has WebGPU the same variant's emitted WGSL module (vs_main and fs_main as they are)
// is drawn beside it through the driver's WebGPU pipeline and bind groups. Both sample a
// root-to-tip gradient as the albedo.
/* eslint-env browser */
/* global SwayManifestDriver */
(function () {
  "use strict";
  const D = SwayManifestDriver;
  const $ = (id) => document.getElementById(id);
  const DEBOUNCE_MS = 300;

  const state = {
    sources: [],
    index: 0,
    generation: 0, // of the build drawn
    requested: 0, // builds asked for
    done: 0, // the last of them whose answer is drawn
    build: null, // the server's last answer
    manifest: null,
    manifestUrl: null,
    variant: null,
    values: {}, // uniform name -> value (sliders and scenario)
    defaults: {}, // uniform name -> the manifest default the slider started from
    gl: null,
    drawn: null, // {prog, bound, count, vao, release()}
    webgl2: null, // the driver's report for the drawn program
    webgpu: null, // the driver's report for the WGSL of the same variant
    device: null,
    webgpuReason: null,
    paused: false,
    clock0: performance.now(),
    wind: { strength: 0.3, direction: 20, speed: 1.5 },
  };

  // ---- editor: a textarea with a line-number gutter -------------------------------------

  function lines(text) {
    return text.split(/\r\n|\r|\n/).length; // the compiler's line ends (docs/language.md, "Text")
  }

  function paintGutter() {
    const text = $("source").value;
    const marks = new Map();
    for (const d of (state.build && state.build.diagnostics) || []) {
      if (d.line === null || d.path !== state.sources[state.index].path) continue;
      const was = marks.get(d.line);
      if (was !== "error") marks.set(d.line, d.severity === "error" ? "error" : "warning");
    }
    const gutter = $("gutter");
    gutter.textContent = "";
    for (let i = 1; i <= lines(text); i++) {
      const span = document.createElement("span");
      span.textContent = String(i);
      span.dataset.line = String(i);
      if (marks.has(i)) {
        span.className = marks.get(i);
        span.title = state.build.diagnostics
          .filter((d) => d.line === i)
          .map((d) => d.message)
          .join("\n");
      }
      gutter.appendChild(span);
      gutter.appendChild(document.createTextNode("\n"));
    }
    const area = $("source");
    area.style.height = "auto";
    area.style.height = `${area.scrollHeight}px`;
  }

  function showDiagnostics() {
    const box = $("diagnostics");
    box.textContent = "";
    const list = (state.build && state.build.diagnostics) || [];
    for (const d of list) {
      const div = document.createElement("div");
      div.className = `diagnostic ${d.severity}`;
      div.dataset.line = d.line === null ? "" : String(d.line);
      const where = d.path ? `${d.path}:${d.line}:${d.column}: ` : "";
      div.textContent = `${where}${d.severity}: ${d.message}${d.hint ? `\n  hint: ${d.hint}` : ""}`;
      if (d.line !== null && d.path === state.sources[state.index].path)
        div.onclick = () => goToLine(d.line, d.column);
      box.appendChild(div);
    }
    if (state.build && state.build.ok && list.length === 0)
      box.innerHTML = '<div class="ok">no diagnostics</div>';
  }

  function goToLine(line, column) {
    const area = $("source");
    const all = area.value.split("\n");
    let at = 0;
    for (let i = 0; i < line - 1 && i < all.length; i++) at += all[i].length + 1;
    area.focus();
    area.setSelectionRange(at + column - 1, at + column - 1);
  }

  // ---- builds ------------------------------------------------------------------------------

  async function post(url, body) {
    const r = await fetch(url, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body),
    });
    const answer = await r.json();
    if (!r.ok) throw new Error(answer.error || `HTTP ${r.status}`);
    return answer;
  }

  let timer = null;
  function scheduleBuild() {
    clearTimeout(timer);
    $("state").textContent = "editing...";
    timer = setTimeout(rebuild, DEBOUNCE_MS);
  }

  async function rebuild() {
    clearTimeout(timer);
    timer = null;
    const asked = ++state.requested;
    $("state").textContent = "building...";
    let answer;
    try {
      answer = await post("api/build", { source: state.index, text: $("source").value });
    } catch (e) {
      $("state").textContent = `build request failed: ${e}`;
      state.done = asked;
      return;
    }
    if (asked !== state.requested) return; // a newer edit is on its way
    await useBuild(answer);
    state.done = asked;
  }

  async function useBuild(answer) {
    state.build = answer;
    paintGutter();
    showDiagnostics();
    if (!answer.ok) {
      const errors = answer.diagnostics.filter((d) => d.severity === "error").length;
      $("state").innerHTML = `<span class="error">build ${answer.generation}: ${errors} error(s); the preview shows the last good build</span>`;
      return;
    }
    const effects = answer.effects;
    const select = $("effect");
    const keep = select.value;
    select.textContent = "";
    for (const e of effects) select.add(new Option(e.name, e.name));
    if (effects.some((e) => e.name === keep)) select.value = keep;
    await loadEffect();
    $("state").innerHTML = `<span class="ok">build ${answer.generation}</span>`;
  }

  async function loadEffect() {
    const entry = state.build.effects.find((e) => e.name === $("effect").value);
    if (!entry) return;
    const url = new URL(entry.manifest, location.href);
    const manifest = JSON.parse(await D.fetchText(url));
    state.manifest = manifest;
    state.manifestUrl = url;
    const select = $("variant");
    const keep = select.value;
    select.textContent = "";
    for (const v of manifest.variants) select.add(new Option(v.name, v.name));
    if (manifest.variants.some((v) => v.name === keep)) select.value = keep;
    await loadVariant();
  }

  async function loadVariant() {
    const variant = state.manifest.variants.find((v) => v.name === $("variant").value);
    state.variant = variant;
    makeSliders(variant);
    const generation = state.build.generation;
    const kind = sceneKind(variant);
    const build = { cloth, grass, mesh: meshScene }[kind];
    state.scene = { kind, m: build(state.manifest, variant) };
    await drawProgram(variant);
    await drawModule(variant);
    state.generation = generation;
    showStatus();
  }

  // ---- parameters: one slider per component of every numeric param ---------------------

  function range(u) {
    if (u.range) return u.range;
    const d = Math.max(...[].concat(u.default ?? 1).map(Math.abs), 1);
    return u.name === "tint" ? [0, 1] : [-2 * d, 2 * d];
  }

  function makeSliders(variant) {
    const box = $("params");
    box.textContent = "";
    for (const u of variant.uniforms) {
      if (u.kind !== "param" || !["float", "int", "vec2", "vec3", "vec4"].includes(u.type)) continue;
      const def = [].concat(u.default ?? 0);
      // A changed default in the source resets the slider; otherwise the user's value stays.
      if (JSON.stringify(state.defaults[u.name]) !== JSON.stringify(def)) {
        state.values[u.name] = def.length === 1 ? def[0] : def.slice();
        state.defaults[u.name] = def;
      }
      const [lo, hi] = range(u);
      const now = [].concat(state.values[u.name]);
      now.forEach((x, i) => {
        const label = document.createElement("label");
        const name = def.length === 1 ? u.name : `${u.name}.${"xyzw"[i]}`;
        const input = document.createElement("input");
        // step before value: "any" keeps the default exact (a step would snap it to the grid)
        Object.assign(input, { type: "range", min: lo, max: hi, step: u.type === "int" ? 1 : "any" });
        input.value = x;
        input.dataset.uniform = u.name;
        input.dataset.component = String(i);
        const shown = document.createElement("span");
        shown.textContent = (+x).toPrecision(3);
        input.oninput = () => {
          const v = +input.value;
          if (def.length === 1) state.values[u.name] = v;
          else state.values[u.name][i] = v;
          shown.textContent = v.toPrecision(3);
        };
        label.title = u.doc || "";
        label.append(name, input, shown);
        box.appendChild(label);
      });
    }
  }

  function makeScenario() {
    const box = $("scenario");
    const rows = [
      ["wind strength", "strength", 0, 3],
      ["wind direction (deg)", "direction", -180, 180],
      ["gust speed (rad/s)", "speed", 0, 6],
    ];
    for (const [text, key, lo, hi] of rows) {
      const label = document.createElement("label");
      const input = document.createElement("input");
      Object.assign(input, { type: "range", min: lo, max: hi, step: (hi - lo) / 300 });
      input.value = state.wind[key];
      input.oninput = () => (state.wind[key] = +input.value);
      label.append(text, input);
      box.appendChild(label);
    }
  }

  // ---- the scene ---------------------------------------------------------------------------

  // A deterministic pseudo-random number per integer (the scene is the same on every load).
  function hash(i) {
    const x = Math.sin(i * 127.1 + 311.7) * 43758.5453;
    return x - Math.floor(x);
  }

  // What a vertex-colour channel holds, from its name (the std layouts' meanings): a phase or
  // variation is one random value per blade; a flutter or edge mask grows towards loose tips
  // and edges; anything else (loose, bend_stiffness, ...) is 0 at the root and 1 at the tip.
  function channelValue(name, h, edge, random) {
    if (/phase|variation|random|offset/.test(name)) return random;
    if (/flutter|edge/.test(name)) return Math.min(1, h * h * (0.5 + edge));
    return h;
  }

  function paint(manifest, h, edge, random) {
    const color = [0, 0, 0, 1];
    for (const c of manifest.channels) {
      if (c.attribute !== "color") continue; // uv/normal channels keep their geometric meaning
      for (const k of c.components) color["xyzw".indexOf(k)] = channelValue(c.name, h, edge, random);
    }
    return color;
  }

  // Vertices of triangles: {position, normal, color, uv0}, flattened per attribute name.
  function toMesh(variant, verts) {
    const data = {};
    for (const a of variant.attributes) {
      const n = { float: 1, vec2: 2, vec3: 3, vec4: 4 }[a.type];
      const arr = new Float32Array(verts.length * n);
      verts.forEach((v, k) => {
        const value = v[a.semantic] || [0.5, 0.5, 0.5, 0.5];
        for (let i = 0; i < n; i++) arr[k * n + i] = i < value.length ? value[i] : i === 3 ? 1 : 0;
      });
      data[a.name] = arr;
    }
    return { count: verts.length, data };
  }

  function ground(manifest, verts, size) {
    const c = paint(manifest, 0, 0, 0);
    const p = [[-size, 0, -size], [size, 0, -size], [size, 0, size], [-size, 0, size]];
    for (const i of [0, 1, 2, 0, 2, 3])
      verts.push({ position: p[i], normal: [0, 1, 0], color: c, uv0: [0.5, 0] });
  }

  // A grass patch: 14 x 14 blades of `blade_length` (the param, if the effect has one) on
  // [-1.5, 1.5]^2, each a tapered strip of 4 segments facing a random way, on a ground quad.
  function grass(manifest, variant) {
    const lengthParam = variant.uniforms.find((u) => u.name === "blade_length");
    const height = lengthParam ? [].concat(lengthParam.default)[0] : 0.5;
    const verts = [];
    ground(manifest, verts, 2.5);
    const n = 14;
    const segments = 4;
    for (let b = 0; b < n * n; b++) {
      const x = ((b % n) + hash(b) * 0.8 + 0.1) / n * 3 - 1.5;
      const z = (Math.floor(b / n) + hash(b + 999) * 0.8 + 0.1) / n * 3 - 1.5;
      const turn = hash(b + 77) * Math.PI;
      const [dx, dz] = [Math.cos(turn), Math.sin(turn)];
      const width = 0.035;
      const random = hash(b + 4242);
      const at = (s, side) => {
        const h = s / segments;
        const w = width * (1 - h) * side;
        const edge = Math.abs(side);
        return {
          position: [x + dx * w, h * height, z + dz * w],
          normal: [-dz, 0, dx],
          color: paint(manifest, h, edge, random),
          uv0: [side < 0 ? 0 : 1, h],
        };
      };
      for (let s = 0; s < segments; s++) {
        const [a, b2, c, d] = [at(s, -1), at(s, 1), at(s + 1, 1), at(s + 1, -1)];
        verts.push(a, b2, c, a, c, d);
      }
    }
    return toMesh(variant, verts);
  }

  // A hanging cloth: 2 m x 1.4 m in the x-y plane, held along its left edge (x = -1, a pole):
  // looseness grows with the distance from the pole, the flutter mask on the free edge.
  function cloth(manifest, variant) {
    const verts = [];
    ground(manifest, verts, 2.5);
    const [nx, ny] = [24, 16];
    const at = (i, j) => {
      const u = i / nx;
      const v = j / ny;
      return {
        position: [u * 2 - 1, 0.3 + v * 1.4, 0],
        normal: [0, 0, 1],
        color: paint(manifest, u, u, hash(i + j * 31)),
        uv0: [u, v],
      };
    };
    for (let j = 0; j < ny; j++)
      for (let i = 0; i < nx; i++) {
        const [a, b, c, d] = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
        verts.push(a, b, c, a, c, d);
      }
    return toMesh(variant, verts);
  }

  // `swaygen serve --mesh FILE`: the server's mesh (api/mesh), three vertices per triangle,
  // each attribute base64 of float32s; its frame (centre, size) places the camera, the walkers
  // and the shots as the grass patch and the cloth place theirs.
  function decodeMesh(json) {
    const floats = (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      return new Float32Array(bytes.buffer);
    };
    const mesh = { name: json.name, count: json.vertices };
    for (const a of ["position", "normal", "color", "uv0", "uv1"]) mesh[a] = floats(json[a]);
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let k = 0; k < mesh.count; k++)
      for (let i = 0; i < 3; i++) {
        lo[i] = Math.min(lo[i], mesh.position[3 * k + i]);
        hi[i] = Math.max(hi[i], mesh.position[3 * k + i]);
      }
    const centre = lo.map((x, i) => 0.5 * (x + hi[i]));
    mesh.frame = { lo, hi, centre, size: Math.max(Math.hypot(...hi.map((x, i) => x - lo[i])), 1e-3) };
    return mesh;
  }

  // The mesh as painted (its colours are the channels: nothing is painted here) on a ground
  // under its footprint.
  function meshScene(manifest, variant) {
    const m = state.mesh;
    const verts = [];
    const { lo, hi, centre, size } = m.frame;
    const half = Math.max(hi[0] - lo[0], hi[2] - lo[2]) * 0.5 + 0.25 * size;
    const c = paint(manifest, 0, 0, 0);
    const p = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([x, z]) => [centre[0] + x * half, lo[1], centre[2] + z * half]);
    for (const i of [0, 1, 2, 0, 2, 3])
      verts.push({ position: p[i], normal: [0, 1, 0], color: c, uv0: [0.5, 0], uv1: [0, 0] });
    const at = (a, k, n) => Array.from(m[a].subarray(k * n, k * n + n));
    for (let k = 0; k < m.count; k++)
      verts.push({
        position: at("position", k, 3),
        normal: at("normal", k, 3),
        color: at("color", k, 4),
        uv0: at("uv0", k, 2),
        uv1: at("uv1", k, 2),
      });
    return toMesh(variant, verts);
  }

  function sceneKind(variant) {
    const chosen = $("scene").value;
    if (chosen !== "auto") return chosen;
    if (state.mesh) return "mesh";
    return variant.uniforms.some((u) => u.semantic === "shot_position") ? "cloth" : "grass";
  }

  // The page's fragment stage (GLSL ES 3.00): the emitted one's inputs (albedo * tint, the
  // alpha cutoff) and the manifest's varyings, lit by a sun and ambient light.
  function fragmentSource(variant) {
    const has = (name) => variant.varyings.some((v) => v.name === name);
    const decl = variant.varyings.map((v) => `in ${v.type} ${v.name};`).join("\n");
    const light = has("sway_normal")
      ? "0.35 + 0.65 * abs(dot(normalize(sway_normal), normalize(vec3(0.4, 0.8, 0.45))))"
      : "1.0"; // the albedo's root-to-tip gradient is the shading, as in the emitted WGSL
    return `#version 300 es
precision mediump float;
uniform sampler2D albedo;
uniform mediump vec4 tint;
uniform mediump float alpha_cutoff;
${decl}
layout(location = 0) out vec4 sway_frag_color;
void main() {
    vec4 c = texture(albedo, sway_uv) * tint;
    if (c.a < alpha_cutoff) discard;
    sway_frag_color = vec4(c.rgb * (${light}), c.a);
}
`;
  }

  // ---- WebGL2: the drawn program (through the driver) and the frame loop -----------------

  async function drawProgram(variant) {
    const gl = state.gl;
    const files = variant.files.glsl300es;
    const r = D.report("webgl2", variant);
    const resources = [];
    try {
      const vsrc = await D.fetchText(new URL(files.vertex, state.manifestUrl));
      const labels = [files.vertex, "playground fragment stage"];
      const linked = D.programWebGL2(gl, variant, vsrc, fragmentSource(variant), labels, r, resources);
      if (linked) {
        const { kind, m } = state.scene;
        const vao = D.vertexArrayWebGL2(gl, variant, m, resources);
        const next = { ...linked, vao, count: m.count, kind, resources, vertex: vsrc };
        if (state.drawn) state.drawn.resources.reverse().forEach((f) => f());
        state.drawn = next;
      } else resources.reverse().forEach((f) => f());
    } catch (e) {
      r.errors.push(String((e && e.stack) || e));
      resources.reverse().forEach((f) => f());
    }
    state.webgl2 = D.finish(r);
  }

  // WebGPU: the variant's emitted WGSL module as it is (vs_main and fs_main), drawn live on the
  // second canvas through the driver's pipeline, bind groups and vertex buffers.
  async function drawModule(variant) {
    const device = state.device;
    if (!device) {
      state.webgpu = null;
      return;
    }
    const r = D.report("webgpu", variant);
    const keep = [];
    const scopes = ["validation", "out-of-memory", "internal"];
    scopes.forEach((x) => device.pushErrorScope(x));
    let next = null;
    try {
      const file = variant.files.wgsl;
      const code = await D.fetchText(new URL(file, state.manifestUrl));
      const textures = { albedo: gpuAlbedo() };
      const opts = { format: state.gpuFormat, textures };
      const prepared = await D.pipelineWebGPU(device, variant, code, file, r, keep, opts);
      const { m, kind } = state.scene;
      const buffers = D.vertexBuffersWebGPU(device, variant, m, keep);
      const size = [state.gpuCanvas.width, state.gpuCanvas.height];
      const depth = device.createTexture({
        size,
        format: "depth24plus",
        usage: GPUTextureUsage.RENDER_ATTACHMENT,
      });
      keep.push(depth);
      next = { prepared, buffers, count: m.count, depth, kind, keep };
    } catch (e) {
      r.errors.push(String((e && e.stack) || e));
    }
    for (let i = scopes.length - 1; i >= 0; i--) {
      const error = await device.popErrorScope();
      if (error) r.errors.push(`WebGPU ${scopes[i]} error: ${error.message}`);
    }
    state.webgpu = D.finish(r);
    if (next && r.ok) {
      if (state.gpuDrawn) state.gpuDrawn.keep.forEach((x) => x.destroy());
      state.gpuDrawn = next;
    } else keep.forEach((x) => x.destroy());
  }

  // The albedo both APIs sample: a root-to-tip gradient along v (the scenes' uv.y).
  const GRADIENT = (() => {
    const rows = 64;
    const px = new Uint8Array(rows * 4);
    for (let i = 0; i < rows; i++) {
      const v = i / (rows - 1);
      const c = [0.3 + 0.2 * v, 0.38 + 0.44 * v, 0.16 + 0.14 * v];
      px.set([...c.map((x) => Math.round(x * 255)), 255], i * 4);
    }
    return { rows, px };
  })();

  let gpuTexture = null;
  function gpuAlbedo() {
    if (!gpuTexture) {
      gpuTexture = state.device.createTexture({
        size: [1, GRADIENT.rows],
        format: "rgba8unorm",
        usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
      });
      state.device.queue.writeTexture({ texture: gpuTexture }, GRADIENT.px, { bytesPerRow: 4 },
        [1, GRADIENT.rows]);
    }
    return gpuTexture;
  }

  // Draw the WebGPU frame at time t into `view`.
  function renderWebGPU(t, view) {
    const d = state.gpuDrawn;
    if (!d) return false;
    const device = state.device;
    d.prepared.groups.write(frameValues(state.variant, t, d.kind, "wgsl"));
    const encoder = device.createCommandEncoder();
    D.passWebGPU(encoder, view, d.depth, d.prepared, d.buffers, d.count, SKY);
    device.queue.submit([encoder.finish()]);
    return true;
  }

  let gpuBusy = false;
  function showWebGPU(t) {
    if (gpuBusy || !state.gpuDrawn) return; // one frame in flight at a time
    gpuBusy = true;
    const { width, height } = state.gpuCanvas;
    frameAtWebGPU(t)
      .then((px) => px && state.gpu2d.putImageData(new ImageData(new Uint8ClampedArray(px.buffer), width, height), 0, 0))
      .catch(() => {}) // shown by the next build's status
      .finally(() => (gpuBusy = false));
  }

  // Pixels of the WebGPU frame at time t, drawn offscreen (RGBA, top row first).
  async function frameAtWebGPU(t) {
    const device = state.device;
    const { width, height } = state.gpuCanvas;
    const row = Math.ceil((width * 4) / 256) * 256; // copies need 256-byte rows
    const target = device.createTexture({
      size: [width, height],
      format: state.gpuFormat,
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    const readback = device.createBuffer({
      size: row * height,
      usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
    });
    try {
      if (!renderWebGPU(t, target.createView())) return null;
      const encoder = device.createCommandEncoder();
      encoder.copyTextureToBuffer({ texture: target }, { buffer: readback, bytesPerRow: row }, [
        width,
        height,
      ]);
      device.queue.submit([encoder.finish()]);
      await readback.mapAsync(GPUMapMode.READ);
      const raw = new Uint8Array(readback.getMappedRange());
      const px = new Uint8Array(width * height * 4);
      for (let y = 0; y < height; y++)
        px.set(raw.subarray(y * row, y * row + width * 4), y * width * 4);
      readback.unmap();
      return px;
    } finally {
      target.destroy();
      readback.destroy();
    }
  }

  function showStatus() {
    const box = $("status");
    box.textContent = "";
    const line = (cls, text) => {
      const div = document.createElement("div");
      div.className = cls;
      div.textContent = text;
      box.appendChild(div);
    };
    const r = state.webgl2;
    if (r) line(r.ok ? "ok" : "error", `WebGL2 (GLSL ES 3.00): ${r.ok ? "ok" : r.errors.join("\n")}`);
    if (state.webgpu) {
      const g = state.webgpu;
      line(g.ok ? "ok" : "error", `WebGPU (WGSL): ${g.ok ? "ok" : g.errors.join("\n")}`);
    } else line("warning", `WebGPU: not available here (${state.webgpuReason})`);
  }

  // Column-major 4x4 matrices.
  function multiply(a, b) {
    const out = new Array(16).fill(0);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++)
        for (let k = 0; k < 4; k++) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
    return out;
  }

  // A perspective camera for clip depth [z0, 1] (the manifest's clip_space: GL -1, WebGPU 0).
  function viewProjection(aspect, kind, z0) {
    const f = 1 / Math.tan((40 * Math.PI) / 360);
    const [n, far] = [0.1, 50];
    // z_clip = a z + b, w = -z, with z = -n -> z0 and z = -far -> 1
    const a = z0 === 0 ? far / (n - far) : (far + n) / (n - far);
    const b = z0 === 0 ? (far * n) / (n - far) : (2 * far * n) / (n - far);
    const proj = [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, a, -1, 0, 0, b, 0];
    let eye = kind === "cloth" ? [1.2, 1.4, 5.2] : [0, 1.5, 3.8];
    let target = kind === "cloth" ? [0, 0.9, 0] : [0, 0.15, 0];
    if (kind === "mesh") {
      const { centre, size } = state.mesh.frame;
      target = centre;
      eye = [centre[0] + 0.3 * size, centre[1] + 0.5 * size, centre[2] + 1.6 * size + 0.3];
    }
    const sub = (a, b) => a.map((x, i) => x - b[i]);
    const norm = (a) => a.map((x) => x / Math.hypot(...a));
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const zAxis = norm(sub(eye, target));
    const xAxis = norm(cross([0, 1, 0], zAxis));
    const yAxis = cross(zAxis, xAxis);
    const view = [xAxis[0], yAxis[0], zAxis[0], 0, xAxis[1], yAxis[1], zAxis[1], 0,
      xAxis[2], yAxis[2], zAxis[2], 0, -dot(xAxis, eye), -dot(yAxis, eye), -dot(zAxis, eye), 1];
    return multiply(proj, view);
  }

  // The per-frame inputs at time t: the wind, players walking a circle through the patch
  // (position xyz, movement = velocity), a shot every 3 s at the cloth's middle (w = hit time).
  function frameValues(variant, t, kind, target = "glsl300es") {
    const values = { ...state.values, time: t };
    const byName = new Map(variant.uniforms.map((u) => [u.semantic, u]));
    const w = state.wind;
    const a = (w.direction * Math.PI) / 180;
    const set = (semantic, v) => {
      const u = byName.get(semantic);
      if (u) values[u.name] = v;
    };
    set("time", t);
    set("wind", [Math.cos(a) * w.strength, 0, Math.sin(a) * w.strength, w.speed]);
    const players = (byName.get("player_position") || {}).count || 0;
    const pos = [];
    const move = [];
    // on a mesh: a circle through its footprint, on its ground, at the same speed
    const f = kind === "mesh" ? state.mesh.frame : null;
    const [cx, cy, cz] = f ? [f.centre[0], f.lo[1], f.centre[2]] : [0, 0, 0];
    const radius = f ? 0.3 * Math.max(f.hi[0] - f.lo[0], f.hi[2] - f.lo[2], 0.2) : 0.9;
    for (let i = 0; i < players; i++) {
      const phase = (t * 0.45) / radius + (i * 2 * Math.PI) / players;
      pos.push([cx + Math.cos(phase) * radius, cy, cz + Math.sin(phase) * radius, 0]);
      move.push([-Math.sin(phase) * 0.45, 0, Math.cos(phase) * 0.45, 0]);
    }
    if (players) set("player_position", pos.flat());
    if (players) set("player_movement", move.flat());
    const shots = (byName.get("shot_position") || {}).count || 0;
    const sp = [];
    const sv = [];
    for (let i = 0; i < shots; i++) {
      const hit = Math.floor(t / 3) * 3 - i * 3;
      sp.push(f ? [f.centre[0] - i * 0.1 * f.size, f.centre[1], f.centre[2], hit] : [0.3 - i * 0.3, 1.0, 0, hit]);
      sv.push([0, 0, -1, 0.4]);
    }
    if (shots) set("shot_position", sp.flat());
    if (shots) set("shot_vector", sv.flat());
    set("model", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    const canvas = state.gl.canvas;
    const z0 = state.manifest.clip_space[target].depth[0];
    set("view_projection", viewProjection(canvas.width / canvas.height, kind, z0));
    return values;
  }

  const SKY = [0.61, 0.77, 0.89, 1];
  let glTexture = null;
  function render(t) {
    const gl = state.gl;
    const d = state.drawn;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, gl.canvas.width, gl.canvas.height);
    gl.clearColor(...SKY);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!d) return;
    gl.useProgram(d.prog);
    if (!glTexture) {
      glTexture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, glTexture);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, GRADIENT.rows, 0, gl.RGBA, gl.UNSIGNED_BYTE,
        GRADIENT.px);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    }
    D.uniformsWebGL2(gl, d.prog, d.bound, frameValues(state.variant, t, d.kind), [], {
      albedo: glTexture,
    });
    D.pipelineWebGL2(gl, state.variant.pipeline || {});
    gl.bindVertexArray(d.vao);
    gl.drawArrays(gl.TRIANGLES, 0, d.count);
  }

  function loop() {
    if (!state.paused) {
      const t = (performance.now() - state.clock0) / 1000;
      render(t);
      showWebGPU(t);
    }
    requestAnimationFrame(loop);
  }

  // Pixels of the frame at time t (RGBA, bottom row first), read right after drawing it.
  function frameAt(t) {
    render(t);
    const gl = state.gl;
    const px = new Uint8Array(gl.canvas.width * gl.canvas.height * 4);
    gl.readPixels(0, 0, gl.canvas.width, gl.canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return px;
  }

  // A frame at time t from either API, RGBA, top row first.
  async function frame(api, t) {
    if (api === "webgpu") return frameAtWebGPU(t);
    const px = frameAt(t);
    const { width, height } = state.gl.canvas;
    const flipped = new Uint8Array(px.length);
    for (let y = 0; y < height; y++)
      flipped.set(px.subarray(y * width * 4, (y + 1) * width * 4), (height - 1 - y) * width * 4);
    return flipped;
  }

  // Where two pictures differ (by more than 6 in R+G+B): the count, and per band of rows
  // (top first).
  function difference(a, b, width, height, bands) {
    const perBand = new Array(bands).fill(0);
    let changed = 0;
    for (let y = 0; y < height; y++)
      for (let x = 0; x < width; x++) {
        const i = (y * width + x) * 4;
        if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 6) {
          changed++;
          perBand[Math.floor((y * bands) / height)]++;
        }
      }
    return { changed, perBand, pixels: width * height };
  }

  // Where the frames at t0 and t1 of one API ("webgl2" or "webgpu") differ.
  async function motion(t0, t1, api = "webgl2", bands = 8) {
    const { width, height } = state.gl.canvas;
    return difference(await frame(api, t0), await frame(api, t1), width, height, bands);
  }

  // Where the WebGL2 and WebGPU frames at time t differ.
  async function apis(t, bands = 8) {
    const { width, height } = state.gl.canvas;
    return difference(await frame("webgl2", t), await frame("webgpu", t), width, height, bands);
  }

  // A status line; file names and server messages go in as text, never as markup.
  function status(cls, text) {
    const span = document.createElement("span");
    span.className = cls;
    span.textContent = text;
    $("state").replaceChildren(span);
  }

  async function save() {
    $("state").textContent = "saving...";
    const source = state.sources[state.index];
    try {
      const text = $("source").value;
      const answer = await post("api/save", { source: state.index, text, base: source.sha256 });
      await useBuild(answer);
      if (answer.saved) {
        source.sha256 = answer.sha256;
        source.text = text;
        status("ok", `saved ${source.path}`);
      } else status("error", "not saved: fix the errors first");
    } catch (e) {
      status("error", `save failed: ${e.message}`);
    }
  }

  async function start() {
    const canvas = $("view");
    state.gl = canvas.getContext("webgl2", { antialias: false });
    if (!state.gl) throw new Error("this browser has no WebGL2");
    const gpu = await D.webgpuDevice().catch((e) => ({ device: null, reason: String(e) }));
    state.device = gpu.device;
    state.webgpuReason = gpu.reason;
    // The WebGPU frames are drawn offscreen and shown on a 2D canvas: presenting a "webgpu"
    // canvas loses the GPU process in headless Chromium on SwiftShader (both canvases go
    // blank), and this way the test reads back exactly what is shown.
    state.gpuCanvas = $("gpuview");
    state.gpuFormat = "rgba8unorm";
    state.gpu2d = state.gpuCanvas.getContext("2d");
    if (!state.device) state.gpuCanvas.hidden = true;
    state.sources = await (await fetch("api/sources")).json();
    const meshAnswer = await fetch("api/mesh"); // 404 without `serve --mesh`
    if (meshAnswer.ok) {
      state.mesh = decodeMesh(await meshAnswer.json());
      $("scene").add(new Option(`mesh: ${state.mesh.name}`, "mesh"));
    }
    const file = $("file");
    state.sources.forEach((s) => file.add(new Option(s.path, String(s.index))));
    file.onchange = async () => {
      state.index = +file.value;
      $("source").value = state.sources[state.index].text;
      await rebuild();
    };
    $("source").value = state.sources[0].text;
    $("source").addEventListener("input", () => {
      paintGutter();
      scheduleBuild();
    });
    $("source").addEventListener("keydown", (e) => {
      if (e.key === "Tab") {
        e.preventDefault();
        document.execCommand("insertText", false, "  ");
      }
    });
    $("save").onclick = save;
    $("effect").onchange = loadEffect;
    $("variant").onchange = loadVariant;
    $("scene").onchange = loadVariant;
    makeScenario();
    paintGutter();
    await rebuild();
    requestAnimationFrame(loop);
    return true;
  }

  window.playground = {
    state,
    ready: start(),
    rebuild,
    frame,
    motion,
    apis,
    pause: (on = true) => (state.paused = on),
    // Resolves once the build asked for last is drawn (or failed): for scripts driving the page.
    settled: async () => {
      for (;;) {
        if (!timer && state.requested > 0 && state.done === state.requested) return state.build;
        await new Promise((r) => setTimeout(r, 50));
      }
    },
  };
})();
