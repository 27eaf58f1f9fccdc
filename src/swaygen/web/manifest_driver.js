// swaygen manifest driver: draw any variant of a swaygen build in WebGL2 or WebGPU using only
// its entry in out/<effect>/manifest.json (file names, attributes and their locations, uniform
// bind names, types and defaults, the WGSL bind group layout, entry points, pipeline state).
// It knows nothing of swaygen's naming rules: copy it next to your out/ folder and adapt.
//
//   const manifest = await (await fetch("out/foliage/manifest.json")).json();
//   const base = new URL("out/foliage/manifest.json", location.href);  // files are relative to it
//   const gl = canvas.getContext("webgl2");
//   const r1 = await SwayManifestDriver.drawWebGL2(gl, manifest.variants[0], base);
//   const device = await (await navigator.gpu.requestAdapter()).requestDevice();
//   const r2 = await SwayManifestDriver.drawWebGPU(device, manifest.variants[0], base);
//
// Each returns a report: {api, variant, ok, errors: [...], warnings: [...], drawnPixels, ...};
// `ok` is true when it compiled, linked/validated, bound and drew without an error.
// Values: options.values[uniform name] if given, else the manifest default, else identity for
// a mat4 and 0.1 in every component for anything else; a uniform with a `period` (time) is
// wrapped at it.
/* eslint-env browser */
(function (root) {
  "use strict";

  const COMPONENTS = { float: 1, int: 1, vec2: 2, vec3: 3, vec4: 4, mat4: 16 };
  const SIZE = 64; // the offscreen target, in pixels (64 * 4 bytes: WebGPU's 256-byte rows)
  const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

  async function fetchText(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
    return r.text();
  }

  // ---- values --------------------------------------------------------------------------

  // All elements of one uniform, flat (count * components numbers); mat4 column-major.
  function uniformData(u, values) {
    const n = COMPONENTS[u.type];
    if (n === undefined) throw new Error(`uniform ${u.name}: unknown type ${u.type}`);
    const count = u.count || 1;
    let v;
    if (values && Object.prototype.hasOwnProperty.call(values, u.name)) v = values[u.name];
    else if (u.default !== null && u.default !== undefined) v = u.default;
    else if (u.type === "mat4") v = IDENTITY;
    else v = new Array(n).fill(0.1);
    let one = [].concat(v).flat(Infinity);
    // The time convention: a uniform with a `period` (@time) is passed modulo it, taken here in
    // double precision, so float32 keeps 0.24 ms steps after days of play. Time stamps in other
    // values (a shot's hit time) must already be on that clock: seconds since the period began.
    if (u.period) one = one.map((x) => x - Math.floor(x / u.period) * u.period);
    const out = new Float32Array(n * count);
    if (one.length === n * count) out.set(one);
    else if (one.length === n) for (let i = 0; i < count; i++) out.set(one, i * n);
    else throw new Error(`uniform ${u.name}: ${one.length} numbers for ${count} x ${u.type}`);
    return out;
  }

  // A small mesh: a grid of triangles in [-0.8, 0.8]^2 at z = 0.5 (inside both GL's and
  // WebGPU's clip volume with identity matrices). Attribute data by the manifest's semantic.
  function mesh(attributes, cells) {
    const quads = [];
    for (let y = 0; y < cells; y++)
      for (let x = 0; x < cells; x++) {
        const c = (i, j) => [(x + i) / cells, (y + j) / cells];
        quads.push(c(0, 0), c(1, 0), c(1, 1), c(0, 0), c(1, 1), c(0, 1));
      }
    const count = quads.length;
    const data = {};
    for (const a of attributes) {
      const n = COMPONENTS[a.type];
      const arr = new Float32Array(count * n);
      quads.forEach(([s, t], k) => {
        let v;
        if (a.semantic === "position") v = [s * 1.6 - 0.8, t * 1.6 - 0.8, 0.5];
        else if (a.semantic === "normal") v = [0, 0, 1];
        else if (a.semantic === "color") v = [1, 1, 1, 1];
        else if (a.semantic.startsWith("uv")) v = [s, t];
        else v = [0.5, 0.5, 0.5, 0.5];
        for (let i = 0; i < n; i++) arr[k * n + i] = i < v.length ? v[i] : i === 3 ? 1 : 0;
      });
      data[a.name] = arr;
    }
    return { count, data };
  }

  function countDrawn(pixels) {
    let drawn = 0;
    for (let i = 0; i < pixels.length; i += 4)
      if (pixels[i] || pixels[i + 1] || pixels[i + 2] || pixels[i + 3]) drawn++;
    return drawn;
  }

  function report(api, variant) {
    return {
      api,
      variant: variant.name,
      ok: false,
      errors: [],
      warnings: [],
      drawnPixels: 0,
      pixels: SIZE * SIZE,
    };
  }

  function finish(r) {
    r.ok = r.errors.length === 0;
    return r;
  }

  // ---- WebGL2 ---------------------------------------------------------------------------

  function glTypes(gl) {
    return {
      [gl.FLOAT]: "float",
      [gl.FLOAT_VEC2]: "vec2",
      [gl.FLOAT_VEC3]: "vec3",
      [gl.FLOAT_VEC4]: "vec4",
      [gl.FLOAT_MAT4]: "mat4",
      [gl.INT]: "int",
      [gl.SAMPLER_2D]: "texture2d",
    };
  }

  function glEnum(gl, name, what) {
    const e = gl[name.toUpperCase()];
    if (typeof e !== "number") throw new Error(`pipeline ${what} ${name}: no WebGL2 equivalent`);
    return e;
  }

  function compile(gl, type, source, label, r) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
      r.errors.push(`${label} did not compile: ${gl.getShaderInfoLog(s)}`);
    return s;
  }

  // Compile and link a vertex/fragment pair for one variant, binding attributes at the
  // manifest's locations, and compare, both ways, the program's active uniforms and attributes
  // with the manifest: `unexpectedUniforms` (active, not named by the manifest: an error) and
  // `inactiveUniforms` (named, but not active in the program: optimised away by the GPU
  // compiler, or misnamed; a warning), likewise attributes. Errors and warnings go into `r`.
  // Returns {prog, bound (bind name -> manifest uniform)}, or null when it did not link; the
  // program (and its shaders) is released by the function pushed on `resources`.
  function programWebGL2(gl, variant, vsrc, fsrc, labels, r, resources) {
    while (gl.getError() !== gl.NO_ERROR);
    const vs = compile(gl, gl.VERTEX_SHADER, vsrc, labels[0], r);
    const fs = compile(gl, gl.FRAGMENT_SHADER, fsrc, labels[1], r);
    const prog = gl.createProgram();
    resources.push(() => {
      gl.deleteProgram(prog);
      gl.deleteShader(vs);
      gl.deleteShader(fs);
    });
    gl.attachShader(prog, vs);
    gl.attachShader(prog, fs);
    for (const a of variant.attributes) gl.bindAttribLocation(prog, a.location, a.name);
    gl.linkProgram(prog);
    r.linked = !!gl.getProgramParameter(prog, gl.LINK_STATUS);
    if (!r.linked) {
      r.errors.push(`program did not link: ${gl.getProgramInfoLog(prog)}`);
      return null;
    }
    gl.useProgram(prog);
    const types = glTypes(gl);

    // Attributes: the manifest's, at the manifest's locations, and no others.
    const attrs = new Map(variant.attributes.map((a) => [a.name, a]));
    r.activeAttributes = [];
    for (let i = 0; i < gl.getProgramParameter(prog, gl.ACTIVE_ATTRIBUTES); i++) {
      const info = gl.getActiveAttrib(prog, i);
      if (info.name.startsWith("gl_")) continue;
      r.activeAttributes.push(info.name);
      const a = attrs.get(info.name);
      if (!a) {
        r.errors.push(`active attribute ${info.name} is not in the manifest`);
        continue;
      }
      if (types[info.type] !== a.type)
        r.errors.push(`attribute ${a.name} is a ${types[info.type]}, the manifest says ${a.type}`);
      const loc = gl.getAttribLocation(prog, a.name);
      if (loc !== a.location)
        r.errors.push(`attribute ${a.name} is at location ${loc}, the manifest says ${a.location}`);
    }
    r.inactiveAttributes = variant.attributes
      .map((a) => a.name)
      .filter((n) => !r.activeAttributes.includes(n));
    for (const n of r.inactiveAttributes)
      r.warnings.push(`manifest attribute ${n} is not active in the program`);

    // Uniforms: every one with a glsl300es bind name; null means the engine supplies it.
    const bound = new Map();
    for (const u of variant.uniforms) {
      const name = u.bind && u.bind.glsl300es;
      if (name) bound.set(name, u);
    }
    r.activeUniforms = [];
    for (let i = 0; i < gl.getProgramParameter(prog, gl.ACTIVE_UNIFORMS); i++) {
      const info = gl.getActiveUniform(prog, i);
      const name = info.name.replace(/\[0\]$/, "");
      r.activeUniforms.push(name);
      const u = bound.get(name);
      if (!u) {
        r.errors.push(`active uniform ${name} is not in the manifest (no bind.glsl300es names it)`);
        continue;
      }
      if (types[info.type] !== u.type)
        r.errors.push(`uniform ${name} is a ${types[info.type]}, the manifest says ${u.type}`);
      if (info.size > (u.count || 1))
        r.errors.push(`uniform ${name} has ${info.size} elements, the manifest says ${u.count}`);
    }
    r.inactiveUniforms = [...bound.keys()].filter((n) => !r.activeUniforms.includes(n));
    for (const n of r.inactiveUniforms)
      r.warnings.push(`manifest uniform ${n} is not active in the program`);
    return { prog, bound };
  }

  // Set every bound uniform of `prog` (in use) from `values` (see uniformData). A texture
  // uniform gets options.textures[name] if given, else a 1x1 white texture (released through
  // `resources`).
  function uniformsWebGL2(gl, prog, bound, values, resources, textures = {}) {
    let unit = 0;
    for (const [name, u] of bound) {
      const loc = gl.getUniformLocation(prog, name);
      if (loc === null) continue; // inactive: reported by programWebGL2
      if (u.type === "texture2d") {
        let tex = textures[name];
        gl.activeTexture(gl.TEXTURE0 + unit);
        if (!tex) {
          tex = gl.createTexture();
          resources.push(() => gl.deleteTexture(tex));
          gl.bindTexture(gl.TEXTURE_2D, tex);
          const white = new Uint8Array([255, 255, 255, 255]);
          gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 1, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, white);
        } else gl.bindTexture(gl.TEXTURE_2D, tex);
        gl.uniform1i(loc, unit++);
        continue;
      }
      const data = uniformData(u, values);
      if (u.type === "mat4") gl.uniformMatrix4fv(loc, false, data);
      else if (u.type === "vec4") gl.uniform4fv(loc, data);
      else if (u.type === "vec3") gl.uniform3fv(loc, data);
      else if (u.type === "vec2") gl.uniform2fv(loc, data);
      else if (u.type === "int") gl.uniform1iv(loc, Int32Array.from(data));
      else gl.uniform1fv(loc, data);
    }
  }

  // The manifest's pipeline state (blend, depth, cull) on `gl`.
  function pipelineWebGL2(gl, p = {}) {
    if (p.blend) {
      gl.enable(gl.BLEND);
      gl.blendFunc(glEnum(gl, p.blend.src, "blend"), glEnum(gl, p.blend.dst, "blend"));
      gl.blendEquation(glEnum(gl, "func_" + p.blend.op, "blend op"));
    } else gl.disable(gl.BLEND);
    if (p.depth_test) {
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(glEnum(gl, p.depth_test === "less_equal" ? "lequal" : p.depth_test, "depth"));
    } else gl.disable(gl.DEPTH_TEST);
    gl.depthMask(p.depth_write !== false);
    if (p.cull && p.cull !== "none") {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(glEnum(gl, p.cull, "cull"));
    } else gl.disable(gl.CULL_FACE);
  }

  // A vertex array of mesh `m` ({count, data: attribute name -> Float32Array}) at the
  // manifest's attribute locations; released through `resources`.
  function vertexArrayWebGL2(gl, variant, m, resources) {
    const vao = gl.createVertexArray();
    const buffers = [];
    resources.push(() => {
      gl.bindVertexArray(null);
      gl.deleteVertexArray(vao);
      buffers.forEach((b) => gl.deleteBuffer(b));
    });
    gl.bindVertexArray(vao);
    for (const a of variant.attributes) {
      const b = gl.createBuffer();
      buffers.push(b);
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, m.data[a.name], gl.STATIC_DRAW);
      gl.enableVertexAttribArray(a.location);
      gl.vertexAttribPointer(a.location, COMPONENTS[a.type], gl.FLOAT, false, 0, 0);
    }
    return vao;
  }

  // Draw one variant with its glsl300es pair, offscreen, once (see programWebGL2 for what the
  // report says about uniforms and attributes).
  async function drawWebGL2(gl, variant, manifestUrl, options = {}) {
    const r = report("webgl2", variant);
    const resources = [];
    try {
      const files = variant.files && variant.files.glsl300es;
      if (!files || !files.vertex || !files.fragment) {
        r.errors.push("the manifest gives no glsl300es vertex/fragment files");
        return finish(r);
      }
      const [vsrc, fsrc] = await Promise.all([
        fetchText(new URL(files.vertex, manifestUrl)),
        fetchText(new URL(files.fragment, manifestUrl)),
      ]);
      const labels = [files.vertex, files.fragment];
      const linked = programWebGL2(gl, variant, vsrc, fsrc, labels, r, resources);
      if (!linked) return finish(r);
      uniformsWebGL2(gl, linked.prog, linked.bound, options.values, resources, options.textures);

      // Offscreen target with depth, the manifest's pipeline state, one draw.
      const fbo = gl.createFramebuffer();
      const color = gl.createRenderbuffer();
      const depth = gl.createRenderbuffer();
      resources.push(() => {
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        gl.deleteFramebuffer(fbo);
        gl.deleteRenderbuffer(color);
        gl.deleteRenderbuffer(depth);
      });
      gl.bindRenderbuffer(gl.RENDERBUFFER, color);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.RGBA8, SIZE, SIZE);
      gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, SIZE, SIZE);
      gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.RENDERBUFFER, color);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
      if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
        throw new Error("offscreen framebuffer incomplete");
      gl.viewport(0, 0, SIZE, SIZE);
      pipelineWebGL2(gl, variant.pipeline || {});
      const m = mesh(variant.attributes, options.cells || 4);
      vertexArrayWebGL2(gl, variant, m, resources);
      gl.clearColor(0, 0, 0, 0);
      gl.clearDepth(1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.drawArrays(gl.TRIANGLES, 0, m.count);
      const pixels = new Uint8Array(SIZE * SIZE * 4);
      gl.readPixels(0, 0, SIZE, SIZE, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      r.drawnPixels = countDrawn(pixels);
      for (let e = gl.getError(); e !== gl.NO_ERROR; e = gl.getError())
        r.errors.push(`WebGL error 0x${e.toString(16)}`);
    } catch (e) {
      r.errors.push(String((e && e.stack) || e));
    } finally {
      resources.reverse().forEach((f) => f());
    }
    return finish(r);
  }

  // ---- WebGPU ---------------------------------------------------------------------------

  const dashed = (name) => name.replace(/_/g, "-");

  // Bind group layouts and bind groups from layout.wgsl alone: per group a uniform buffer of
  // `size` bytes at `binding` (each field written at its `offset`, array elements `stride`
  // apart), the `texture` and `sampler` where the group has them (textures[name] if given,
  // else 1x1 white; kinds[name]: a texture's {sample_type, sampler} where it is not a
  // filterable float, as a field's vertex_binding says). write(values) fills the buffers (see
  // uniformData); call it before drawing.
  function bindGroups(device, variant, keep, textures = {}, kinds = {}) {
    const groups = variant.layout.wgsl.groups;
    const byName = new Map(variant.uniforms.map((u) => [u.name, u]));
    const stages = GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT;
    const layouts = [];
    const bound = [];
    const writers = [];
    const highest = Math.max(...groups.map((g) => g.group));
    for (let index = 0; index <= highest; index++) {
      const g = groups.find((x) => x.group === index);
      const entries = [];
      const resources = [];
      if (g && g.struct) {
        for (const f of g.fields)
          if (!byName.get(f.name)) throw new Error(`layout field ${f.name} is not a manifest uniform`);
        const buffer = device.createBuffer({
          size: g.size,
          usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
        });
        keep.push(buffer);
        writers.push((values) => {
          const bytes = new ArrayBuffer(g.size);
          for (const f of g.fields) {
            const u = byName.get(f.name);
            const n = COMPONENTS[u.type];
            const data = uniformData(u, values);
            const count = u.count || 1;
            const stride = f.stride || n * 4;
            for (let i = 0; i < count; i++) {
              const at = f.offset + i * stride;
              if (at + n * 4 > g.size) throw new Error(`field ${f.name} lies outside ${g.struct}`);
              const view =
                u.type === "int" ? new Int32Array(bytes, at, n) : new Float32Array(bytes, at, n);
              view.set(data.subarray(i * n, (i + 1) * n));
            }
          }
          device.queue.writeBuffer(buffer, 0, bytes);
        });
        entries.push({
          binding: g.binding,
          visibility: stages,
          buffer: { type: "uniform", minBindingSize: g.size },
        });
        resources.push({ binding: g.binding, resource: { buffer } });
      }
      const white = () => {
        const texture = device.createTexture({
          size: [1, 1],
          format: "rgba8unorm",
          usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
        });
        keep.push(texture);
        device.queue.writeTexture({ texture }, new Uint8Array([255, 255, 255, 255]), {}, [1, 1]);
        return texture;
      };
      if (g && g.texture) {
        const texture = textures[g.texture.name] || white();
        entries.push({ binding: g.texture.binding, visibility: stages, texture: {} });
        resources.push({ binding: g.texture.binding, resource: texture.createView() });
      }
      if (g && g.sampler) {
        entries.push({ binding: g.sampler.binding, visibility: stages, sampler: {} });
        resources.push({ binding: g.sampler.binding, resource: device.createSampler() });
      }
      // the effect's texture parameters (textures[uniform] if given, else 1x1 white), each with
      // a sampler in its state (the manifest's textures[].sampler; here repeat and linear)
      for (const t of (g && g.textures) || []) {
        const texture = textures[t.uniform] || white();
        const kind = kinds[t.uniform];
        const filter = kind && kind.sampler === "non-filtering" ? "nearest" : "linear";
        entries.push({ binding: t.binding, visibility: stages, texture: kind ? { sampleType: kind.sample_type } : {} });
        resources.push({ binding: t.binding, resource: texture.createView() });
        entries.push({ binding: t.sampler_binding, visibility: stages, sampler: kind ? { type: kind.sampler } : {} });
        const sampler = device.createSampler({ magFilter: filter, minFilter: filter, addressModeU: "repeat", addressModeV: "repeat" });
        resources.push({ binding: t.sampler_binding, resource: sampler });
      }
      const layout = device.createBindGroupLayout({ entries });
      layouts.push(layout);
      bound.push(device.createBindGroup({ layout, entries: resources }));
    }
    return { layouts, bound, write: (values) => writers.forEach((w) => w(values)) };
  }

  // The render pipeline of one variant's WGSL module `code`: bind groups from layout.wgsl,
  // vertex buffers at the manifest's attribute locations, the manifest's pipeline state, a
  // depth24plus depth buffer and one colour target of options.format (rgba8unorm). Shader
  // messages go into `r` (as file:line:column). Returns {pipeline, groups}.
  async function pipelineWebGPU(device, variant, code, label, r, keep, options = {}) {
    const entry = variant.entry_points.wgsl;
    const module = device.createShaderModule({ code, label });
    const info = await module.getCompilationInfo();
    for (const msg of info.messages) {
      const text = `${label}:${msg.lineNum}:${msg.linePos}: ${msg.message}`;
      (msg.type === "error" ? r.errors : r.warnings).push(text);
    }
    const groups = bindGroups(device, variant, keep, options.textures, options.textureKinds);
    const vertexBuffers = variant.attributes.map((a) => ({
      arrayStride: COMPONENTS[a.type] * 4,
      attributes: [
        { shaderLocation: a.location, offset: 0, format: `float32x${COMPONENTS[a.type]}` },
      ],
    }));
    const p = variant.pipeline || {};
    const blend = p.blend
      ? {
          color: {
            srcFactor: dashed(p.blend.src),
            dstFactor: dashed(p.blend.dst),
            operation: dashed(p.blend.op),
          },
          alpha: {
            srcFactor: dashed(p.blend.src),
            dstFactor: dashed(p.blend.dst),
            operation: dashed(p.blend.op),
          },
        }
      : undefined;
    const pipeline = device.createRenderPipeline({
      layout: device.createPipelineLayout({ bindGroupLayouts: groups.layouts }),
      vertex: { module, entryPoint: entry.vertex, buffers: vertexBuffers },
      fragment: {
        module,
        entryPoint: entry.fragment,
        targets: [{ format: options.format || "rgba8unorm", blend }],
      },
      primitive: { topology: "triangle-list", cullMode: dashed(p.cull || "none") },
      depthStencil: {
        format: "depth24plus",
        depthWriteEnabled: p.depth_write !== false,
        depthCompare: dashed(p.depth_test || "always"),
      },
    });
    return { pipeline, groups };
  }

  // One vertex buffer per manifest attribute (in its order) holding mesh `m`'s data.
  function vertexBuffersWebGPU(device, variant, m, keep) {
    return variant.attributes.map((a) => {
      const buffer = device.createBuffer({
        size: m.data[a.name].byteLength,
        usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST,
      });
      keep.push(buffer);
      device.queue.writeBuffer(buffer, 0, m.data[a.name]);
      return buffer;
    });
  }

  // Record one draw of `count` vertices into colour view `view` (cleared to clear) with a
  // depth texture `depth` of the same size.
  function passWebGPU(encoder, view, depth, prepared, buffers, count, clear = [0, 0, 0, 0]) {
    const pass = encoder.beginRenderPass({
      colorAttachments: [{ view, clearValue: clear, loadOp: "clear", storeOp: "store" }],
      depthStencilAttachment: {
        view: depth.createView(),
        depthClearValue: 1,
        depthLoadOp: "clear",
        depthStoreOp: "store",
      },
    });
    pass.setPipeline(prepared.pipeline);
    prepared.groups.bound.forEach((g, i) => pass.setBindGroup(i, g));
    buffers.forEach((b, i) => pass.setVertexBuffer(i, b));
    pass.draw(count);
    pass.end();
  }

  async function drawWebGPU(device, variant, manifestUrl, options = {}) {
    const r = report("webgpu", variant);
    const keep = [];
    const scopes = ["validation", "out-of-memory", "internal"];
    let pushed = 0;
    try {
      const file = variant.files && variant.files.wgsl;
      const layout = variant.layout && variant.layout.wgsl;
      const entry = variant.entry_points && variant.entry_points.wgsl;
      if (!file || !layout || !entry) {
        r.errors.push("the manifest gives no wgsl file, layout.wgsl or entry_points.wgsl");
        return finish(r);
      }
      const code = await fetchText(new URL(file, manifestUrl));
      for (const s of scopes) {
        device.pushErrorScope(s);
        pushed++;
      }
      const prepared = await pipelineWebGPU(device, variant, code, file, r, keep, options);
      prepared.groups.write(options.values);
      const m = mesh(variant.attributes, options.cells || 4);
      const buffers = vertexBuffersWebGPU(device, variant, m, keep);
      const target = device.createTexture({
        size: [SIZE, SIZE],
        format: "rgba8unorm",
        usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
      });
      const depth = device.createTexture({
        size: [SIZE, SIZE],
        format: "depth24plus",
        usage: GPUTextureUsage.RENDER_ATTACHMENT,
      });
      const readback = device.createBuffer({
        size: SIZE * SIZE * 4,
        usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
      });
      keep.push(target, depth, readback);
      const encoder = device.createCommandEncoder();
      passWebGPU(encoder, target.createView(), depth, prepared, buffers, m.count);
      encoder.copyTextureToBuffer(
        { texture: target },
        { buffer: readback, bytesPerRow: SIZE * 4 },
        [SIZE, SIZE]
      );
      device.queue.submit([encoder.finish()]);
      while (pushed > 0) {
        const error = await device.popErrorScope();
        pushed--;
        if (error) r.errors.push(`WebGPU ${scopes[pushed]} error: ${error.message}`);
      }
      if (r.errors.length === 0) {
        await readback.mapAsync(GPUMapMode.READ);
        r.drawnPixels = countDrawn(new Uint8Array(readback.getMappedRange()));
        readback.unmap();
      }
    } catch (e) {
      r.errors.push(String((e && e.stack) || e));
    } finally {
      while (pushed > 0) {
        pushed--;
        const error = await device.popErrorScope();
        if (error) r.errors.push(`WebGPU ${scopes[pushed]} error: ${error.message}`);
      }
      keep.forEach((x) => x.destroy());
    }
    return finish(r);
  }

  // A WebGPU device, or null with the reason (`navigator.gpu` missing, no adapter).
  async function webgpuDevice() {
    if (!root.navigator || !navigator.gpu) return { device: null, reason: "no navigator.gpu" };
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) return { device: null, reason: "requestAdapter() returned null" };
    return { device: await adapter.requestDevice(), reason: null };
  }

  // Every variant of one manifest in both APIs: [report, ...].
  async function drawManifest(manifestUrl, { gl, device, options, mutate } = {}) {
    const url = new URL(manifestUrl, root.location.href);
    const manifest = JSON.parse(await fetchText(url));
    if (mutate) mutate(manifest);
    const out = [];
    for (const v of manifest.variants) {
      if (v.fields) {
        // a variant that reads fields: run their passes first (manifest_fields.js)
        const D = root.SwayManifestDriver;
        if (!D.drawWithFields) throw new Error(`${v.name} reads fields: load manifest_fields.js`);
        if (gl) out.push(await D.drawWithFields("webgl2", gl, manifest, v, url, options));
        if (device) out.push(await D.drawWithFields("webgpu", device, manifest, v, url, options));
        continue;
      }
      if (gl) out.push(await drawWebGL2(gl, v, url, options));
      if (device) out.push(await drawWebGPU(device, v, url, options));
    }
    return out;
  }

  root.SwayManifestDriver = {
    drawWebGL2,
    drawWebGPU,
    programWebGL2,
    uniformsWebGL2,
    pipelineWebGL2,
    vertexArrayWebGL2,
    pipelineWebGPU,
    vertexBuffersWebGPU,
    passWebGPU,
    report,
    finish,
    fetchText,
    drawManifest,
    webgpuDevice,
    uniformData,
    mesh,
    SIZE,
  };
})(typeof window !== "undefined" ? window : globalThis);
