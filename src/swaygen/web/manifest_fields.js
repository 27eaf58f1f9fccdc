// swaygen manifest driver, fields: run a variant's field update passes in WebGL2 or WebGPU from
// manifest.json alone (its `fields` and the variant's `fields`), then draw the variant reading
// them. Load it after manifest_driver.js; it adds to window.SwayManifestDriver:
//
//   const field = await SwayManifestDriver.fieldWebGL2(gl, manifest, variant, "trample", url);
//   // (or await SwayManifestDriver.fieldWebGPU(device, manifest, variant, "trample", url))
//   // every frame, before drawing the variant:
//   field.step(values);         // values: uniform name -> value, as drawWebGL2's options.values
//   // then bind field.texture as the vertex stage's texture `field.spec.vertex_texture` and
//   // set `field.spec.origin_uniform` to field.origin
//   const state = await field.readState();  // Float32Array, size * size * 4, row 0 first
//
// What it does each frame is the manifest's `convention`: origin = floor(focus.xz * size /
// extent) - size / 2 in double precision (JS numbers), last frame's origin (origin + size on the
// first frame, so every texel takes init), the pass's uniforms (each `name` from the value of
// the effect's uniform `source`; the two origins the pass's own), one full-screen triangle into
// the texture not read this frame, swap. The focus is read from `values` where the manifest's
// `focus` names a uniform or an element of one (`player_position[0]`); otherwise pass it:
// step(values, [x, z]).
/* eslint-env browser */
(function (root) {
  "use strict";

  const D = root.SwayManifestDriver;
  if (!D) throw new Error("load manifest_driver.js before manifest_fields.js");

  function specOf(manifest, variant, name) {
    const spec = (manifest.fields || []).find((f) => f.name === name);
    const passes = variant.fields && variant.fields[name];
    if (!spec || !passes) throw new Error(`${variant.name}: the manifest describes no field ${name}`);
    return { spec, passes };
  }

  // The focus's xz from `values` (see above), or the one given.
  function focusOf(spec, variant, values, given) {
    if (given) return given;
    const m = /^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$/.exec(spec.focus);
    const u = m && variant.uniforms.find((x) => x.name === m[1]);
    if (!u) throw new Error(`field ${spec.name}: its focus \`${spec.focus}\` is an expression: pass [x, z] to step()`);
    const n = { vec2: 2, vec3: 3, vec4: 4 }[u.type];
    const data = D.uniformData(u, values); // float32: keep the caller's doubles where given
    const raw = values && Object.prototype.hasOwnProperty.call(values, u.name) ? [].concat(values[u.name]).flat(Infinity) : data;
    const at = (m[2] ? Number(m[2]) : 0) * n;
    return n === 2 ? [raw[at], raw[at + 1]] : [raw[at], raw[at + 2]];
  }

  // The pass's uniforms as the manifest lists them: {name, type, count, data} for this frame.
  function passValues(pass, variant, values, own) {
    return pass.uniforms.map((p) => {
      if (p.source === null) return { ...p, data: Float32Array.from(own[p.name]) };
      const u = variant.uniforms.find((x) => x.name === p.source);
      if (!u) throw new Error(`field pass uniform ${p.name}: no uniform ${p.source} in the variant`);
      return { ...p, data: D.uniformData({ ...u, count: p.count }, values) };
    });
  }

  function windowOrigins(spec, xz, last) {
    const [w, h] = spec.size;
    const scale = [w / spec.extent[0], h / spec.extent[1]];
    const origin = [Math.floor(xz[0] * scale[0]) - w / 2, Math.floor(xz[1] * scale[1]) - h / 2];
    return { origin, prev: last || [origin[0] + w, origin[1] + h] };
  }

  // ---- WebGL2: the .gles300 pass, RGBA32F (EXT_color_buffer_float) ---------------------

  async function fieldWebGL2(gl, manifest, variant, name, manifestUrl) {
    const { spec, passes } = specOf(manifest, variant, name);
    const pass = passes.glsl300es;
    if (!pass) throw new Error(`${variant.name}: no glsl300es pass for field ${name}`);
    if (!gl.getExtension("EXT_color_buffer_float"))
      throw new Error("WebGL2 without EXT_color_buffer_float cannot render the field's RGBA32F texture");
    const [vsrc, fsrc] = await Promise.all(
      [pass.files.vertex, pass.files.fragment].map((f) => D.fetchText(new URL(f, manifestUrl)))
    );
    const shader = (type, src, label) => {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`${label} did not compile: ${gl.getShaderInfoLog(s)}`);
      return s;
    };
    const vs = shader(gl.VERTEX_SHADER, vsrc, pass.files.vertex);
    const fs = shader(gl.FRAGMENT_SHADER, fsrc, pass.files.fragment);
    const prog = gl.createProgram();
    gl.attachShader(prog, vs);
    gl.attachShader(prog, fs);
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(`field ${name}'s pass did not link: ${gl.getProgramInfoLog(prog)}`);
    const [w, h] = spec.size;
    const wrap = { repeat: gl.REPEAT, clamp: gl.CLAMP_TO_EDGE };
    const textures = [0, 1].map(() => {
      const t = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, t);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl[spec.format.webgl2], w, h);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wrap[spec.sampler.address_u] ?? gl.REPEAT);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wrap[spec.sampler.address_v] ?? gl.REPEAT);
      return t;
    });
    const fbos = textures.map((t) => {
      const fbo = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, t, 0);
      if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
        throw new Error(`field ${name}: an ${spec.format.webgl2} framebuffer is incomplete`);
      return fbo;
    });
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    const vao = gl.createVertexArray();
    const state = gl.getUniformLocation(prog, spec.pass.state_texture);
    let read = 0;
    let last = null;
    const self = {
      api: "webgl2",
      spec,
      get texture() { return textures[read]; },
      get origin() { return last && [...last]; },
      step(values, focus = null) {
        const { origin, prev } = windowOrigins(spec, focusOf(spec, variant, values, focus), last);
        const own = { [spec.pass.origin]: origin, [spec.pass.prev_origin]: prev };
        gl.useProgram(prog);
        for (const u of passValues(pass, variant, values, own)) {
          const loc = gl.getUniformLocation(prog, u.name);
          if (loc === null) continue; // optimised away
          if (u.type === "vec4") gl.uniform4fv(loc, u.data);
          else if (u.type === "vec3") gl.uniform3fv(loc, u.data);
          else if (u.type === "vec2") gl.uniform2fv(loc, u.data);
          else gl.uniform1fv(loc, u.data);
        }
        gl.activeTexture(gl.TEXTURE0);
        gl.bindTexture(gl.TEXTURE_2D, textures[read]);
        gl.uniform1i(state, 0);
        gl.bindFramebuffer(gl.FRAMEBUFFER, fbos[1 - read]);
        gl.viewport(0, 0, w, h);
        for (const cap of [gl.BLEND, gl.DEPTH_TEST, gl.CULL_FACE, gl.SCISSOR_TEST, gl.STENCIL_TEST]) gl.disable(cap);
        gl.bindVertexArray(vao);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
        gl.bindVertexArray(null);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        read = 1 - read;
        last = origin;
      },
      // the texture the vertex stage reads now (written by the last step)
      async readState() {
        const out = new Float32Array(w * h * 4);
        gl.bindFramebuffer(gl.FRAMEBUFFER, fbos[read]);
        gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, out);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        return out;
      },
      // wait for the GPU: one texel read back (the bench's sync)
      async finish() {
        const one = new Float32Array(4);
        gl.bindFramebuffer(gl.FRAMEBUFFER, fbos[read]);
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.FLOAT, one);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        return one;
      },
      dispose() {
        fbos.forEach((f) => gl.deleteFramebuffer(f));
        textures.forEach((t) => gl.deleteTexture(t));
        gl.deleteVertexArray(vao);
        gl.deleteProgram(prog);
        gl.deleteShader(vs);
        gl.deleteShader(fs);
      },
    };
    return self;
  }

  // ---- WebGPU: the .update.wgsl module, a render pass into rgba32float --------------------

  async function fieldWebGPU(device, manifest, variant, name, manifestUrl) {
    const { spec, passes } = specOf(manifest, variant, name);
    const pass = passes.wgsl;
    if (!pass) throw new Error(`${variant.name}: no wgsl pass for field ${name}`);
    const layout = pass.layout;
    const code = await D.fetchText(new URL(pass.files.module, manifestUrl));
    const module = device.createShaderModule({ code, label: pass.files.module });
    const info = await module.getCompilationInfo();
    const bad = info.messages.filter((m) => m.type === "error");
    if (bad.length) throw new Error(bad.map((m) => `${pass.files.module}:${m.lineNum}:${m.linePos}: ${m.message}`).join("\n"));
    const [w, h] = spec.size;
    const format = spec.format.webgpu;
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_SRC;
    const textures = [0, 1].map(() => device.createTexture({ size: [w, h], format, usage }));
    const ubuf = device.createBuffer({ size: layout.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    const st = layout.state_texture;
    const bgl = device.createBindGroupLayout({
      entries: [
        { binding: layout.binding, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "uniform", minBindingSize: layout.size } },
        { binding: st.binding, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: st.sample_type } },
      ],
    });
    const groups = textures.map((t) =>
      device.createBindGroup({
        layout: bgl,
        entries: [
          { binding: layout.binding, resource: { buffer: ubuf } },
          { binding: st.binding, resource: t.createView() },
        ],
      })
    );
    const layouts = [];
    for (let g = 0; g <= layout.group; g++) layouts.push(g === layout.group ? bgl : device.createBindGroupLayout({ entries: [] }));
    const pipeline = device.createRenderPipeline({
      layout: device.createPipelineLayout({ bindGroupLayouts: layouts }),
      vertex: { module, entryPoint: pass.entry_points.vertex },
      fragment: { module, entryPoint: pass.entry_points.fragment, targets: [{ format }] },
      primitive: { topology: "triangle-list" },
    });
    const offsets = new Map(layout.members.map((m) => [m.name, m.offset]));
    let read = 0;
    let last = null;
    const pack = (us) => {
      const bytes = new ArrayBuffer(layout.size);
      for (const u of us) {
        if (!offsets.has(u.name)) throw new Error(`field pass uniform ${u.name} is not in layout ${layout.struct}`);
        new Float32Array(bytes, offsets.get(u.name), u.data.length).set(u.data); // vec4 arrays: 16-byte stride
      }
      return bytes;
    };
    const readBack = async (texture) => {
      const bytesPerRow = Math.ceil((w * 16) / 256) * 256; // WebGPU's 256-byte rows
      const buffer = device.createBuffer({ size: bytesPerRow * h, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
      const enc = device.createCommandEncoder();
      enc.copyTextureToBuffer({ texture }, { buffer, bytesPerRow }, [w, h]);
      device.queue.submit([enc.finish()]);
      await buffer.mapAsync(GPUMapMode.READ);
      const raw = new Float32Array(buffer.getMappedRange().slice(0));
      buffer.destroy();
      const out = new Float32Array(w * h * 4);
      for (let j = 0; j < h; j++) out.set(raw.subarray((j * bytesPerRow) / 4, (j * bytesPerRow) / 4 + w * 4), j * w * 4);
      return out;
    };
    return {
      api: "webgpu",
      spec,
      get texture() { return textures[read]; },
      get origin() { return last && [...last]; },
      step(values, focus = null) {
        const { origin, prev } = windowOrigins(spec, focusOf(spec, variant, values, focus), last);
        const own = { [spec.pass.origin]: origin, [spec.pass.prev_origin]: prev };
        device.queue.writeBuffer(ubuf, 0, pack(passValues(pass, variant, values, own)));
        const enc = device.createCommandEncoder();
        const rp = enc.beginRenderPass({
          colorAttachments: [{ view: textures[1 - read].createView(), loadOp: "clear", clearValue: [0, 0, 0, 0], storeOp: "store" }],
        });
        rp.setPipeline(pipeline);
        rp.setBindGroup(layout.group, groups[read]);
        rp.draw(3);
        rp.end();
        device.queue.submit([enc.finish()]);
        read = 1 - read;
        last = origin;
      },
      readState() { return readBack(textures[read]); },
      // wait for the GPU (the bench's sync): the queue's submitted work done
      async finish() { await device.queue.onSubmittedWorkDone(); },
      dispose() {
        textures.forEach((t) => t.destroy());
        ubuf.destroy();
      },
    };
  }

  // ---- drawing a variant that reads fields -----------------------------------------------

  // Run every field of `variant` for options.fieldFrames frames (default 2) with
  // options.values, then draw the variant reading them (drawWebGL2 / drawWebGPU with the
  // fields' textures, their origins and, in WebGPU, the manifest's vertex_binding: an
  // unfilterable-float texture with a non-filtering sampler). A report, as theirs.
  async function drawWithFields(api, ctx, manifest, variant, url, options = {}) {
    const runners = [];
    const values = { ...(options.values || {}) };
    const textures = { ...(options.textures || {}) };
    const textureKinds = {};
    let r;
    const scopes = api === "webgpu" ? ["validation", "out-of-memory", "internal"] : [];
    scopes.forEach((s) => ctx.pushErrorScope(s));
    const fieldErrors = [];
    try {
      for (const name of Object.keys(variant.fields)) {
        const make = api === "webgl2" ? fieldWebGL2 : fieldWebGPU;
        const f = await make(ctx, manifest, variant, name, url);
        runners.push(f);
        for (let k = 0; k < (options.fieldFrames ?? 2); k++) f.step(values, options.focus);
        values[f.spec.origin_uniform] = f.origin;
        textures[f.spec.vertex_texture] = f.texture;
        const kind = (f.spec.vertex_binding || {}).webgpu;
        if (kind) textureKinds[f.spec.vertex_texture] = kind;
      }
      if (api === "webgl2")
        for (let e = ctx.getError(); e !== ctx.NO_ERROR; e = ctx.getError()) fieldErrors.push(`WebGL error 0x${e.toString(16)} in a field pass`);
    } catch (e) {
      fieldErrors.push(String((e && e.stack) || e));
    } finally {
      for (const s of [...scopes].reverse()) {
        const error = await ctx.popErrorScope();
        if (error) fieldErrors.push(`WebGPU ${s} error in a field pass: ${error.message}`);
      }
    }
    const drawOptions = { ...options, values, textures, textureKinds };
    if (fieldErrors.length) {
      r = D.report(api, variant);
      r.errors.push(...fieldErrors);
      r = D.finish(r);
    } else
      r = api === "webgl2" ? await D.drawWebGL2(ctx, variant, url, drawOptions) : await D.drawWebGPU(ctx, variant, url, drawOptions);
    r.fields = runners.map((f) => ({ name: f.spec.name, origin: f.origin }));
    runners.forEach((f) => f.dispose());
    return r;
  }

  Object.assign(D, { fieldWebGL2, fieldWebGPU, drawWithFields });
})(typeof window !== "undefined" ? window : globalThis);
