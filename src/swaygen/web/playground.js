// swaygen playground (`swaygen serve`): edit a .sway source, rebuild it on the server after each
// pause in typing, and draw the chosen variant's emitted GLSL ES 3.00 vertex stage in WebGL2 on
// a procedural scene, through SwayManifestDriver (manifest_driver.js). The fragment stage is the
// page's own (as an engine brings its material): it reads the varyings the manifest lists and
// lights the scene (Lambert on `sway_normal` where the effect computes normals, else a root-to-
// tip gradient). The WGSL of the same variant is drawn once per build in WebGPU, where the
// browser has it, through the driver's drawWebGPU, and its result shown.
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
    return text.split(/\r\n|\r|\n/).length; // the compiler's line ends (README, "Text")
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
      answer = await post("/api/build", { source: state.index, text: $("source").value });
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
    await drawProgram(variant);
    state.generation = generation;
    await checkWebGPU(variant);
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

  function sceneKind(variant) {
    const chosen = $("scene").value;
    if (chosen !== "auto") return chosen;
    return variant.uniforms.some((u) => u.semantic === "shot_position") ? "cloth" : "grass";
  }

  // The page's fragment stage (GLSL ES 3.00): the emitted one's inputs (albedo * tint, the
  // alpha cutoff) and the manifest's varyings, lit by a sun and ambient light.
  function fragmentSource(variant) {
    const has = (name) => variant.varyings.some((v) => v.name === name);
    const decl = variant.varyings.map((v) => `in ${v.type} ${v.name};`).join("\n");
    const light = has("sway_normal")
      ? "0.35 + 0.65 * abs(dot(normalize(sway_normal), normalize(vec3(0.4, 0.8, 0.45))))"
      : "0.6 + 0.4 * sway_uv.y";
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
    vec3 base = mix(vec3(0.36, 0.42, 0.2), vec3(0.5, 0.8, 0.3), sway_uv.y);
    sway_frag_color = vec4(base * c.rgb * (${light}), c.a);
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
        const kind = sceneKind(variant);
        const m = kind === "cloth" ? cloth(state.manifest, variant) : grass(state.manifest, variant);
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

  async function checkWebGPU(variant) {
    if (!state.device) {
      state.webgpu = null;
      return;
    }
    state.webgpu = await D.drawWebGPU(state.device, variant, state.manifestUrl, {
      values: frameValues(variant, 1.0),
    });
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
      line(g.ok ? "ok" : "error",
        `WebGPU (WGSL): ${g.ok ? `ok, ${g.drawnPixels} of ${g.pixels} pixels drawn` : g.errors.join("\n")}`);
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

  function viewProjection(aspect, kind) {
    const f = 1 / Math.tan((40 * Math.PI) / 360);
    const [near, far] = [0.1, 50];
    const proj = [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1,
      0, 0, (2 * far * near) / (near - far), 0];
    const eye = kind === "cloth" ? [1.2, 1.4, 5.2] : [0, 1.5, 3.8];
    const target = kind === "cloth" ? [0, 0.9, 0] : [0, 0.15, 0];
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
  function frameValues(variant, t, kind = "grass") {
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
    for (let i = 0; i < players; i++) {
      const phase = t * 0.5 + (i * 2 * Math.PI) / players;
      pos.push([Math.cos(phase) * 0.9, 0, Math.sin(phase) * 0.9, 0]);
      move.push([-Math.sin(phase) * 0.45, 0, Math.cos(phase) * 0.45, 0]);
    }
    if (players) set("player_position", pos.flat());
    if (players) set("player_movement", move.flat());
    const shots = (byName.get("shot_position") || {}).count || 0;
    const sp = [];
    const sv = [];
    for (let i = 0; i < shots; i++) {
      const hit = Math.floor(t / 3) * 3 - i * 3;
      sp.push([0.3 - i * 0.3, 1.0, 0, hit]);
      sv.push([0, 0, -1, 0.4]);
    }
    if (shots) set("shot_position", sp.flat());
    if (shots) set("shot_vector", sv.flat());
    set("model", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    const canvas = state.gl.canvas;
    set("view_projection", viewProjection(canvas.width / canvas.height, kind));
    return values;
  }

  let whiteTexture = null;
  function render(t) {
    const gl = state.gl;
    const d = state.drawn;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, gl.canvas.width, gl.canvas.height);
    gl.clearColor(0.61, 0.77, 0.89, 1);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!d) return;
    gl.useProgram(d.prog);
    if (!whiteTexture) {
      whiteTexture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, whiteTexture);
      const white = new Uint8Array([255, 255, 255, 255]);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, white);
    }
    D.uniformsWebGL2(gl, d.prog, d.bound, frameValues(state.variant, t, d.kind), [], {
      albedo: whiteTexture,
    });
    D.pipelineWebGL2(gl, state.variant.pipeline || {});
    gl.bindVertexArray(d.vao);
    gl.drawArrays(gl.TRIANGLES, 0, d.count);
  }

  function loop() {
    if (!state.paused) render((performance.now() - state.clock0) / 1000);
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

  // Where the frames at t0 and t1 differ: the count, and the count per band of rows (top first).
  function motion(t0, t1, bands = 8) {
    const a = frameAt(t0);
    const b = frameAt(t1);
    const { width, height } = state.gl.canvas;
    const perBand = new Array(bands).fill(0);
    let changed = 0;
    for (let y = 0; y < height; y++)
      for (let x = 0; x < width; x++) {
        const i = (y * width + x) * 4;
        if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 6) {
          changed++;
          perBand[Math.floor(((height - 1 - y) * bands) / height)]++;
        }
      }
    return { changed, perBand, pixels: width * height };
  }

  async function save() {
    $("state").textContent = "saving...";
    try {
      const answer = await post("/api/save", { source: state.index, text: $("source").value });
      await useBuild(answer);
      $("state").innerHTML = answer.saved
        ? `<span class="ok">saved ${state.sources[state.index].path}</span>`
        : '<span class="error">not saved: fix the errors first</span>';
    } catch (e) {
      $("state").innerHTML = `<span class="error">save failed: ${e.message}</span>`;
    }
  }

  async function start() {
    const canvas = $("view");
    state.gl = canvas.getContext("webgl2", { antialias: false });
    if (!state.gl) throw new Error("this browser has no WebGL2");
    const gpu = await D.webgpuDevice().catch((e) => ({ device: null, reason: String(e) }));
    state.device = gpu.device;
    state.webgpuReason = gpu.reason;
    state.sources = await (await fetch("/api/sources")).json();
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
    frameAt,
    motion,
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
