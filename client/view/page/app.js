// hvss-view's page (docs/VIEW.md): the session live, from hvss-view's WebSocket (/ws). Messages
// (client/view/session_model.h):
//   hello  JSON: topology (surface triangles, rest positions), tool radius, generation
//   mesh   binary: changed vertices as absolute float32 positions; acknowledged with {"ack": step}
//   state  JSON: session panel, seats (pose, forces, driver), new force samples; answered with
//          {"seen": n} once handled (the viewer sends the next one only then)
// window.hvss.stats says what the page shows (frames drawn, last server step shown, vertices per
// object, per-seat force) and the median of its own work per mesh message (apply, buffers,
// colours, normals), for tests and users.
'use strict';

(function () {
  const SEAT_COLOURS = [0xff9f1c, 0x2ec4b6, 0xe71d73, 0x9b5de5, 0xf15bb5, 0x00bbf9];
  const PLOT_WINDOW_S = 10;        // seconds of force history per plot
  const ARROW_M_PER_N = 0.01;      // force arrow: 1 N -> 10 mm
  const WORK_SAMPLES = 512;        // mesh-work timings kept for the median
  const RECORD_LIMIT = 20000;      // force samples kept per seat and series for window.hvss

  const workMs = [];
  const stats = {
    framesDrawn: 0,
    lastStepShown: 0,
    vertices: {},
    force: {},          // seat -> server response force [x, y, z], N
    clientForce: {},    // seat -> {response, mapped, device} of the client's servo loop, N
    meshUpdates: 0,
    meshErrors: 0,
    messages: 0,
    generation: 0,
    connected: false,
    sessionState: 'waiting',
    get meshWorkMedianMs() { return median(workMs); },
    get meshWorkSamples() { return workMs.length; },
  };

  const hvss = {
    stats,
    samples: { raw: {}, client: {} },  // seat -> [[step, t, fx, fy, fz]], [[seq, t, r3, m3, d3]]
    toolPath: {},                      // seat -> [[t, x, y, z]] (poses received)
    positions(name) {
      const o = objects.find((x) => x.name === name);
      return o ? Array.from(o.positions) : null;
    },
    objectSteps() {
      const out = {};
      for (const o of objects) out[o.name] = o.step;
      return out;
    },
    toolScreen(seat) {
      const t = tools[seat];
      if (!t || !t.mesh.visible) return null;
      return project(t.mesh.position, toolRadius);
    },
    // The 3-D view as a PNG data URL: rendered now, or the frozen frame while paused.
    screenshot() {
      if (!paused) render();
      return renderer.domElement.toDataURL('image/png');
    },
    // Freezes what is shown (view, panel, plots) while data keeps arriving; false resumes.
    pause(on) {
      setPaused(on);
      return paused;
    },
    banner() {
      return { visible: !bannerEl.classList.contains('hidden'), text: bannerEl.textContent };
    },
  };
  window.hvss = hvss;
  // Script errors, for tests and users (the console may not be at hand).
  hvss.errors = [];
  window.addEventListener('error', (e) => hvss.errors.push(String(e.message)));

  function median(values) {
    if (values.length === 0) return null;
    const s = values.slice().sort((a, b) => a - b);
    const m = s.length >> 1;
    return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
  }

  // ---- 3-D scene -------------------------------------------------------------------------------
  const canvas = document.getElementById('scene');
  const bannerEl = document.getElementById('banner');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2127);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.001, 10);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 0.65));
  const headLight = new THREE.DirectionalLight(0xffffff, 0.6);
  camera.add(headLight);
  headLight.position.set(0.3, 0.5, 1);
  scene.add(camera);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.enableDamping = false;
  controls.addEventListener('change', () => { dirty = true; });

  let objects = [];      // from hello: {name, mesh, geometry, positions, colours, rest, step}
  const tools = {};      // seat -> {mesh, arrow}
  let toolRadius = 0.005;
  let colourMax = 0.005;
  let dirty = true;
  let framed = false;
  let generation = 0;
  let shownStep = 0;
  let paused = false;

  // The scene is centred in the part of the window the panel leaves free (a view offset).
  function resize() {
    const w = window.innerWidth, h = window.innerHeight;
    const panel = Math.min(document.getElementById('panel').offsetWidth, w / 2);
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.setViewOffset(w + panel, h, panel, 0, w, h);
    camera.updateProjectionMatrix();
    dirty = true;
  }
  window.addEventListener('resize', resize);
  resize();

  // Displacement 0 .. colourMax -> blue, grey, red (a diverging scale read as "how far moved").
  function colour(d, out, j) {
    const s = Math.min(1, d / colourMax);
    let r, g, b;
    if (s < 0.5) {
      const u = s * 2;
      r = 0.23 + u * (0.86 - 0.23); g = 0.30 + u * (0.86 - 0.30); b = 0.75 + u * (0.86 - 0.75);
    } else {
      const u = (s - 0.5) * 2;
      r = 0.86 + u * (0.71 - 0.86); g = 0.86 + u * (0.02 - 0.86); b = 0.86 + u * (0.15 - 0.86);
    }
    out[j] = r; out[j + 1] = g; out[j + 2] = b;
  }

  function drawColourScale() {
    const c = document.getElementById('colour-scale');
    const g = c.getContext('2d');
    const rgb = [0, 0, 0];
    for (let x = 0; x < c.width; ++x) {
      colour((x / (c.width - 1)) * colourMax, rgb, 0);
      g.fillStyle = `rgb(${rgb.map((v) => Math.round(v * 255)).join(',')})`;
      g.fillRect(x, 0, 1, c.height);
    }
    document.getElementById('colour-max').textContent = `${(colourMax * 1e3).toFixed(1)} mm`;
  }

  function buildObjects(hello) {
    for (const o of objects) {
      scene.remove(o.mesh);
      o.geometry.dispose();
    }
    objects = [];
    stats.vertices = {};
    const box = new THREE.Box3();
    for (const spec of hello.objects) {
      const rest = new Float32Array(spec.rest);
      const positions = new Float32Array(rest);
      const colours = new Float32Array(rest.length);
      for (let j = 0; j < colours.length; j += 3) colour(0, colours, j);
      const geometry = new THREE.BufferGeometry();
      const posAttr = new THREE.BufferAttribute(positions, 3);
      const colAttr = new THREE.BufferAttribute(colours, 3);
      posAttr.setUsage ? posAttr.setUsage(THREE.DynamicDrawUsage) : (posAttr.dynamic = true);
      colAttr.setUsage ? colAttr.setUsage(THREE.DynamicDrawUsage) : (colAttr.dynamic = true);
      geometry.setAttribute('position', posAttr);
      geometry.setAttribute('color', colAttr);
      geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(spec.triangles), 1));
      geometry.computeVertexNormals();
      geometry.computeBoundingSphere();
      const material = new THREE.MeshPhongMaterial({
        vertexColors: THREE.VertexColors, side: THREE.DoubleSide, shininess: 25,
      });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.frustumCulled = false;  // vertices move: the bounding sphere of the rest shape is stale
      scene.add(mesh);
      objects.push({ name: spec.name, mesh, geometry, posAttr, colAttr, positions, colours, rest,
        step: 0 });
      stats.vertices[spec.name] = rest.length / 3;
      geometry.computeBoundingBox();
      box.union(geometry.boundingBox);
    }
    if (!framed && !box.isEmpty()) {
      const centre = box.getCenter(new THREE.Vector3());
      const size = box.getSize(new THREE.Vector3()).length();
      camera.position.copy(centre).add(new THREE.Vector3(0.3, -0.75, 0.6).multiplyScalar(size));
      camera.near = size * 0.01;
      camera.far = size * 20;
      camera.updateProjectionMatrix();
      controls.target.copy(centre);
      controls.update();
      framed = true;
    }
    dirty = true;
  }

  function tool(seat) {
    if (tools[seat]) return tools[seat];
    const c = SEAT_COLOURS[seat % SEAT_COLOURS.length];
    // Translucent: the dent it makes in the tissue stays visible under it.
    const mesh = new THREE.Mesh(new THREE.SphereBufferGeometry(toolRadius, 32, 16),
      new THREE.MeshPhongMaterial({ color: c, shininess: 60, transparent: true, opacity: 0.55,
        depthWrite: false }));
    mesh.renderOrder = 1;
    mesh.visible = false;
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.01, c);
    arrow.visible = false;
    scene.add(mesh);
    scene.add(arrow);
    tools[seat] = { mesh, arrow, colour: c };
    return tools[seat];
  }

  function project(p, radius) {
    const rect = canvas.getBoundingClientRect();
    const v = p.clone().project(camera);
    const edge = p.clone().add(camera.up.clone().multiplyScalar(radius)).project(camera);
    const x = (v.x + 1) / 2 * rect.width, y = (1 - v.y) / 2 * rect.height;
    const ey = (1 - edge.y) / 2 * rect.height;
    return { x, y, r: Math.abs(y - ey) };
  }

  // ---- messages ---------------------------------------------------------------------------------
  // One mesh message: apply positions, displacement colours, normals; then acknowledge.
  function applyMesh(buffer) {
    const t0 = performance.now();
    const dv = new DataView(buffer);
    if (buffer.byteLength < 16 || dv.getUint32(0, true) !== 1) { stats.meshErrors++; return; }
    const blocks = dv.getUint32(4, true);
    const step = dv.getFloat64(8, true);
    let at = 16;
    for (let b = 0; b < blocks; ++b) {
      if (at + 16 > buffer.byteLength) { stats.meshErrors++; return; }
      const index = dv.getUint32(at, true), count = dv.getUint32(at + 4, true);
      const objectStep = dv.getFloat64(at + 8, true);
      at += 16;
      const o = objects[index];
      if (!o || at + 16 * count > buffer.byteLength) { stats.meshErrors++; return; }
      const ids = new Uint32Array(buffer, at, count);
      at += 4 * count;
      const xyz = new Float32Array(buffer, at, 3 * count);
      at += 12 * count;
      const pos = o.positions, col = o.colours, rest = o.rest, n = pos.length;
      for (let k = 0; k < count; ++k) {
        const j = 3 * ids[k];
        if (j >= n) { stats.meshErrors++; continue; }
        const x = xyz[3 * k], y = xyz[3 * k + 1], z = xyz[3 * k + 2];
        pos[j] = x; pos[j + 1] = y; pos[j + 2] = z;
        const dx = x - rest[j], dy = y - rest[j + 1], dz = z - rest[j + 2];
        colour(Math.sqrt(dx * dx + dy * dy + dz * dz), col, j);
      }
      o.posAttr.needsUpdate = true;
      o.colAttr.needsUpdate = true;
      o.geometry.computeVertexNormals();
      o.step = objectStep;
    }
    workMs.push(performance.now() - t0);
    if (workMs.length > WORK_SAMPLES) workMs.shift();
    stats.meshUpdates++;
    shownStep = step;
    dirty = true;
    send({ ack: step });
  }

  function record(list, items) {
    for (const s of items) list.push(s);
    if (list.length > RECORD_LIMIT) list.splice(0, list.length - RECORD_LIMIT);
  }

  const plots = {};  // seat -> {canvas, caption, raw: [[t, |f|]], mapped, device}
  let latestState = null;

  function applyState(m) {
    latestState = m;
    stats.sessionState = m.session.state;
    for (const s of m.seats) {
      const t = tool(s.seat);
      const present = s.present && s.pose;
      t.mesh.visible = !!present;
      if (s.pose) {
        t.mesh.position.set(s.pose[0], s.pose[1], s.pose[2]);
        (hvss.toolPath[s.seat] = hvss.toolPath[s.seat] || []).push([m.t, ...s.pose]);
        if (hvss.toolPath[s.seat].length > RECORD_LIMIT) hvss.toolPath[s.seat].shift();
      }
      if (s.force) {
        stats.force[s.seat] = s.force;
        const f = new THREE.Vector3(s.force[0], s.force[1], s.force[2]);
        const len = f.length();
        t.arrow.visible = !!present && len > 1e-3;
        if (t.arrow.visible) {
          t.arrow.position.copy(t.mesh.position);
          t.arrow.setDirection(f.clone().normalize());
          const l = Math.max(len * ARROW_M_PER_N, toolRadius * 0.5);
          t.arrow.setLength(l + toolRadius, 0.3 * l, 0.15 * l);
        }
      } else {
        t.arrow.visible = false;
      }
      if (s.device) stats.clientForce[s.seat] = { response: s.response, mapped: s.mapped, device: s.device };
      record(hvss.samples.raw[s.seat] = hvss.samples.raw[s.seat] || [], s.raw);
      record(hvss.samples.client[s.seat] = hvss.samples.client[s.seat] || [], s.client);
      plotSamples(s);
    }
    dirty = true;
    if (paused) return;
    updatePanel(m);
    updateBanner();
  }

  // ---- force plots ------------------------------------------------------------------------------
  function plot(seat) {
    if (plots[seat]) return plots[seat];
    const fig = document.createElement('figure');
    const c = document.createElement('canvas');
    c.width = 360; c.height = 110;
    const cap = document.createElement('figcaption');
    fig.appendChild(c);
    fig.appendChild(cap);
    document.getElementById('plots').appendChild(fig);
    plots[seat] = { canvas: c, caption: cap, raw: [], mapped: [], device: [], response: [], dirty: true };
    return plots[seat];
  }

  const norm = (x, y, z) => Math.sqrt(x * x + y * y + z * z);

  function plotSamples(s) {
    if (s.raw.length === 0 && s.client.length === 0 && !plots[s.seat]) return;
    const p = plot(s.seat);
    for (const r of s.raw) p.raw.push([r[1], norm(r[2], r[3], r[4])]);
    for (const c of s.client) {
      p.response.push([c[1], norm(c[2], c[3], c[4])]);
      p.mapped.push([c[1], norm(c[5], c[6], c[7])]);
      p.device.push([c[1], norm(c[8], c[9], c[10])]);
    }
    const hex = '#' + tool(s.seat).colour.toString(16).padStart(6, '0');
    const v = s.variance ? s.variance.map((x) => x.toExponential(2)).join(', ') : 'n/a';
    p.caption.innerHTML = `<span style="color:${hex}">seat ${s.seat}</span> |force|, N: ` +
      '<span style="color:#cfd6dd">server response</span>, ' +
      `<span style="color:#8fb3ff">mapped (Eq. 1)</span>, <span style="color:${hex}">device</span>` +
      `<br>Eq. 2 variance of the device force (x, y, z): ${v} N²`;
    p.dirty = true;
  }

  function drawPlots(now) {
    for (const seat of Object.keys(plots)) {
      const p = plots[seat];
      if (!p.dirty) continue;
      p.dirty = false;
      const t1 = now, t0 = now - PLOT_WINDOW_S;
      for (const k of ['raw', 'mapped', 'device', 'response']) {
        const a = p[k];
        let drop = 0;
        while (drop < a.length && a[drop][0] < t0) drop++;
        if (drop) a.splice(0, drop);
      }
      let top = 0.5;
      for (const k of ['raw', 'mapped', 'device']) for (const [, f] of p[k]) top = Math.max(top, f);
      const g = p.canvas.getContext('2d');
      const w = p.canvas.width, h = p.canvas.height;
      g.clearRect(0, 0, w, h);
      g.strokeStyle = '#39414b';
      g.beginPath();
      for (let i = 0; i <= 4; ++i) { const y = h - 1 - (h - 12) * i / 4; g.moveTo(0, y); g.lineTo(w, y); }
      g.stroke();
      g.fillStyle = '#98a2ad';
      g.fillText(`${top.toFixed(2)} N`, 2, 10);
      const hex = '#' + tool(Number(seat)).colour.toString(16).padStart(6, '0');
      for (const [k, style] of [['raw', '#cfd6dd'], ['mapped', '#8fb3ff'], ['device', hex]]) {
        const a = p[k];
        if (a.length < 2) continue;
        g.strokeStyle = style;
        g.lineWidth = k === 'device' ? 2 : 1;
        g.beginPath();
        a.forEach(([t, f], i) => {
          const x = (t - t0) / (t1 - t0) * w, y = h - 1 - (h - 12) * f / top;
          if (i) g.lineTo(x, y); else g.moveTo(x, y);
        });
        g.stroke();
      }
    }
  }

  // ---- session panel and banner -----------------------------------------------------------------
  const fmt = (x, d = 1) => (x === undefined || x === null ? 'n/a' : Number(x).toFixed(d));
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

  function updatePanel(m) {
    const s = m.session;
    document.getElementById('title').textContent = `${s.name || ''} / ${s.scene || ''}`;
    let html = `<div class="row">state <b>${esc(s.state)}</b>` +
      (s.final_step !== undefined ? `, final step ${s.final_step}` : '') + '</div>';
    if (s.rate_hz !== undefined) {
      html += `<div class="row">server ${fmt(s.measured_rate_hz)} Hz (scene ${fmt(s.rate_hz, 0)} Hz), ` +
        `step ${s.server_step}</div>` +
        `<div class="row">step time mean ${fmt(s.step_us_mean / 1e3, 2)} ms, max ` +
        `${fmt(s.step_us_max / 1e3, 2)} ms, overruns ${s.overruns}</div>` +
        `<div class="row dim">meshes ${fmt(s.mesh_rate_hz, 0)} Hz` +
        (s.injected_delay_ms > 0 ? `, server injects ${fmt(s.injected_delay_ms)} ms per round trip` : '') +
        '</div>';
    }
    if (m.viewer) {
      html += `<div class="row dim">viewer: ${m.viewer.connections} page(s)` +
        (m.viewer.latency_ms_median !== undefined
          ? `, server step → page median ${fmt(m.viewer.latency_ms_median)} ms` : '') + '</div>';
    }
    document.getElementById('session').innerHTML = html;
    let seats = '';
    for (const t of m.seats) {
      const hex = '#' + tool(t.seat).colour.toString(16).padStart(6, '0');
      seats += `<div class="seat${t.present ? '' : ' absent'}" style="border-color:${hex}">` +
        `<div class="row"><b>seat ${t.seat}</b> ${t.present ? 'tool in the scene' : 'no tool'}` +
        (t.user ? ` (${esc(t.user)})` : '') + '</div>';
      if (t.driver) {
        seats += `<div class="row">driven by client ${t.driver.slice(0, 8)}` +
          (t.strength ? ` (strength ${t.strength})` : '') + '</div>';
        if (t.taken_from) {
          seats += `<div class="row takeover">instructor takeover: from client ` +
            `${t.taken_from.slice(0, 8)}</div>`;
        }
      }
      if (t.round_trip_ms !== undefined || t.injected_delay_ms !== undefined) {
        seats += `<div class="row">round trip ${fmt(t.round_trip_ms, 2)} ms` +
          (t.injected_delay_ms ? `, injected ${fmt(t.injected_delay_ms)} ms` : '') + '</div>';
      }
      if (t.force) {
        seats += `<div class="row">server force ${fmt(norm(...t.force), 3)} N` +
          (t.device ? `, device ${fmt(norm(...t.device), 3)} N` : '') + '</div>';
      }
      seats += '</div>';
    }
    document.getElementById('seats').innerHTML = seats;
    const med = stats.meshWorkMedianMs;
    document.getElementById('page-figures').textContent =
      `page: ${stats.framesDrawn} frames, step ${shownStep}, mesh update median ` +
      `${med === null ? 'n/a' : med.toFixed(2) + ' ms'}`;
  }

  function updateBanner() {
    let text = '';
    const s = latestState ? latestState.session : null;
    if (!stats.connected) {
      text = 'No connection to hvss-view: retrying…';
    } else if (s && s.error) {
      text = `Scene mismatch: ${s.error}`;
    } else if (!s || s.state === 'waiting') {
      text = 'Waiting for the session to start…';
    } else if (s.state === 'ended') {
      text = `Session ended (final step ${s.final_step}): waiting for it to start again…`;
    } else if (s.state === 'gone') {
      text = `Session lost: nothing from the server for ${fmt(s.since_server_s)} s. Waiting for it to come back…`;
    } else if (s.state === 'paused') {
      text = 'Session paused';
    }
    bannerEl.textContent = text;
    bannerEl.classList.toggle('hidden', text === '');
  }

  // ---- socket -----------------------------------------------------------------------------------
  let ws = null;
  function send(obj) {
    if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
  }

  function connect() {
    const url = `ws://${location.host}/ws${location.search}`;
    ws = new WebSocket(url, 'hvss-view');
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => { stats.connected = true; updateBanner(); };
    ws.onclose = () => {
      stats.connected = false;
      updateBanner();
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      stats.messages++;
      if (typeof ev.data !== 'string') { applyMesh(ev.data); return; }
      const m = JSON.parse(ev.data);
      if (m.type === 'hello') {
        generation = m.generation;
        stats.generation = generation;
        toolRadius = m.tool_radius_m;
        colourMax = m.colour_max_m;
        drawColourScale();
        buildObjects(m);
        shownStep = 0;
        for (const seat of Object.keys(plots)) {
          for (const k of ['raw', 'mapped', 'device', 'response']) plots[seat][k] = [];
          plots[seat].dirty = true;
        }
      } else if (m.type === 'state') {
        applyState(m);
        send({ seen: m.n });
      }
    };
  }

  // ---- render loop and screenshot ---------------------------------------------------------------
  function render() {
    renderer.render(scene, camera);
    stats.framesDrawn++;
    stats.lastStepShown = shownStep;
  }

  function frame() {
    requestAnimationFrame(frame);
    if (paused) return;
    if (latestState) drawPlots(latestState.t);
    if (!dirty) return;
    dirty = false;
    render();
  }

  const pauseButton = document.getElementById('pause');
  function setPaused(on) {
    if (on && !paused && latestState) {
      // Show the newest state once, then hold it.
      updatePanel(latestState);
      updateBanner();
      drawPlots(latestState.t);
      render();
    }
    paused = !!on;
    pauseButton.textContent = paused ? 'Resume' : 'Pause';
    dirty = true;
  }
  pauseButton.addEventListener('click', () => setPaused(!paused));

  document.getElementById('screenshot').addEventListener('click', () => {
    const a = document.createElement('a');
    a.href = hvss.screenshot();
    a.download = `hvss-step-${shownStep}.png`;
    a.click();
  });

  drawColourScale();
  updateBanner();
  connect();
  requestAnimationFrame(frame);
})();
