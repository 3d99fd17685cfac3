// uamp report page: 3-D replay (three.js) and plots (uPlot) of the data embedded by uamp_report
// (report/README.md describes the data). Forward kinematics of the embedded models runs here, from
// joint values: the planned ones (sampled by uamp at `planned.rate_hz`) and, when the simulation is
// there, the measured ones, so the same models draw the planned ghost and the simulated vehicle.
(function () {
  'use strict';
  const marks = Object.assign({}, window.uampMarks || {}, { start: performance.now() });
  const D = JSON.parse(document.getElementById('uamp-data').textContent);
  marks.parsed = performance.now();
  const DEG = 180 / Math.PI;
  const api = (window.uampReport = { readyMs: null, marks: marks, time: () => now, layout: layout,
                                     setTime: (t) => setTime(t) });

  // ------------------------------------------------------------------ tables of columns
  function table(ts) {
    const index = {};
    ts.columns.forEach((c, i) => (index[c] = i));
    return { columns: ts.columns, index: index, data: ts.data, has: (c) => c in index };
  }
  const planned = table(D.planned);
  const simSeries = D.sim && D.sim.timeseries ? table(D.sim.timeseries) : null;
  const steps = D.steps || [];

  function column(tab, name) {
    const i = tab.index[name];
    return tab.data.map((r) => (r[i] === null ? NaN : r[i]));
  }
  // Index of the last row whose time is <= t (times ascending in column 0).
  function rowAt(tab, t) {
    const rows = tab.data;
    let lo = 0, hi = rows.length - 1;
    if (t <= rows[0][0]) return 0;
    if (t >= rows[hi][0]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (rows[mid][0] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }
  // Row values at time t, linearly interpolated (flags and step taken from the earlier row).
  function sample(tab, t, noInterp) {
    const i = rowAt(tab, t);
    const a = tab.data[i];
    const b = tab.data[Math.min(i + 1, tab.data.length - 1)];
    const span = b[0] - a[0];
    const s = span > 1e-9 ? Math.min(1, Math.max(0, (t - a[0]) / span)) : 0;
    const out = new Array(a.length);
    for (let k = 0; k < a.length; ++k) {
      out[k] = noInterp[k] || a[k] === null || b[k] === null ? a[k] : a[k] + s * (b[k] - a[k]);
    }
    return out;
  }
  const plannedNoInterp = planned.columns.map((c) => c === 'step' || c.endsWith('/@held'));
  const simNoInterp = simSeries ? simSeries.columns.map((c) => c === 'step') : [];

  // ------------------------------------------------------------------ timeline
  // The page's clock is the simulation's when there is one, else the plan's. A simulated instant maps
  // to the plan through its step: planned = step start in the plan + time since the step started in
  // the simulation (clamped to the step), so pauses the simulator adds between steps do not drift.
  const simStepStart = {};
  if (simSeries && simSeries.has('step')) {
    const si = simSeries.index.step;
    simSeries.data.forEach((r) => { if (!(r[si] in simStepStart)) simStepStart[r[si]] = r[0]; });
  }
  const clockTab = simSeries || planned;
  const t0 = clockTab.data[0][0];
  const t1 = clockTab.data[clockTab.data.length - 1][0];
  function plannedTime(t) {
    if (!simSeries) return t;
    if (!simSeries.has('step')) return t - t0;
    const row = simSeries.data[rowAt(simSeries, t)];
    const k = row[simSeries.index.step];
    const st = steps[k];
    if (!st || !(k in simStepStart)) return t - t0;
    return st.t0 + Math.min(Math.max(0, t - simStepStart[k]), st.t1 - st.t0);
  }
  // Step starts on the page's clock.
  const stepMarks = steps.map((st, k) => ({
    t: simSeries ? (k in simStepStart ? simStepStart[k] : null) : st.t0,
    label: k + ' ' + st.action + (st.derived_from ? ' ' + st.derived_from : ''), status: st.status, k: k,
  })).filter((m) => m.t !== null && m.t >= t0 && m.t <= t1);
  function stepAt(t) {
    if (simSeries && simSeries.has('step')) return simSeries.data[rowAt(simSeries, t)][simSeries.index.step];
    return planned.data[rowAt(planned, t)][planned.index.step];
  }

  // ------------------------------------------------------------------ kinematics (three.js maths)
  const T = window.THREE;
  function isoMatrix(p, q) {
    return new T.Matrix4().compose(new T.Vector3(p[0], p[1], p[2]), new T.Quaternion(q[0], q[1], q[2], q[3]),
                                   new T.Vector3(1, 1, 1));
  }
  // Trans(x, y, z) · Rx(roll) · Ry(pitch) · Rz(yaw): the virtual base (intrinsic x-y-z Euler angles).
  function baseMatrix(x, y, z, roll, pitch, yaw) {
    const q = new T.Quaternion().setFromEuler(new T.Euler(roll, pitch, yaw, 'XYZ'));
    return new T.Matrix4().compose(new T.Vector3(x, y, z), q, new T.Vector3(1, 1, 1));
  }
  class Kinematics {
    constructor(model) {
      this.model = model;
      this.joints = model.joints.map((j) => ({
        j: j, X_PJ: isoMatrix(j.p, j.q), X_JC: isoMatrix(j.cp, j.cq),
        axis: new T.Vector3(j.axis[0], j.axis[1], j.axis[2]).normalize(),
      }));
      this.X_WL = model.links.map(() => new T.Matrix4());
      this.value = new Array(model.joints.length).fill(0);
      this.m = new T.Matrix4();
    }
    // value(name) gives a joint's value, or undefined (then 0). Returns every link's world pose.
    update(X_WR, value) {
      const js = this.joints;
      for (let ji = 0; ji < js.length; ++ji) {
        const j = js[ji].j;
        const v = j.type === 'fixed' || j.mimic ? 0 : value(j.name);
        this.value[ji] = v === undefined || v === null || Number.isNaN(v) ? 0 : v;
      }
      for (let ji = 0; ji < js.length; ++ji) {
        const m = js[ji].j.mimic;
        if (m) this.value[ji] = m[1] * this.value[m[0]] + m[2];
      }
      this.X_WL[this.model.root].copy(X_WR);
      for (const ji of this.model.order) {
        const J = js[ji], j = J.j;
        const q = this.value[ji];
        const M = this.m;
        if (j.type === 'prismatic') {
          M.makeTranslation(J.axis.x * q, J.axis.y * q, J.axis.z * q);
        } else if (j.type === 'fixed') {
          M.identity();
        } else {
          M.makeRotationAxis(J.axis, q);
        }
        this.X_WL[j.child].copy(this.X_WL[j.parent]).multiply(J.X_PJ).multiply(M).multiply(J.X_JC);
      }
      return this.X_WL;
    }
  }

  // ------------------------------------------------------------------ state of the world at time t
  const robotModel = D.models[D.robot.model];
  const eeLink = robotModel.links.findIndex((l) => l.name === D.robot.end_effector);
  const armJoints = D.robot.arm_joints || [];
  const genCount = robotModel.joints.filter((j) => /^gen\d+_tilt$/.test(j.name)).length;
  const robotPlanKin = new Kinematics(robotModel);
  const robotSimKin = new Kinematics(robotModel);
  const objectKins = D.objects.map((o) => new Kinematics(D.models[o.model]));
  // Measured column -> robot joint.
  const simRobotJoint = {};
  if (simSeries) {
    armJoints.forEach((name, i) => { if (simSeries.has('arm_' + (i + 1))) simRobotJoint[name] = 'arm_' + (i + 1); });
    for (let i = 1; i <= genCount; ++i) {
      if (simSeries.has('alpha_' + i)) simRobotJoint['gen' + i + '_tilt'] = 'alpha_' + i;
      if (simSeries.has('beta_' + i)) simRobotJoint['gen' + i + '_twist'] = 'beta_' + i;
    }
  }
  const hasMeasuredBase = simSeries && ['x', 'y', 'z', 'roll', 'pitch', 'yaw'].every((c) => simSeries.has(c));

  function worldAt(t) {
    const p = sample(planned, plannedTime(t), plannedNoInterp);
    const pv = (name) => (name in planned.index ? p[planned.index[name]] : undefined);
    const planBase = baseMatrix(pv('base_x'), pv('base_y'), pv('base_z'), pv('base_roll'), pv('base_pitch'), pv('base_yaw'));
    const planLinks = robotPlanKin.update(planBase, pv);
    let simLinks = null;
    let sv = null;
    if (simSeries) {
      const s = sample(simSeries, t, simNoInterp);
      sv = (name) => (name in simSeries.index ? s[simSeries.index[name]] : undefined);
      const base = hasMeasuredBase ? baseMatrix(sv('x'), sv('y'), sv('z'), sv('roll'), sv('pitch'), sv('yaw')) : planBase;
      simLinks = robotSimKin.update(base, (name) => {
        const c = simRobotJoint[name];
        const v = c ? sv(c) : undefined;
        return v === undefined || v === null || Number.isNaN(v) ? pv(name) : v;
      });
    }
    // Objects: planned root poses; a free object the hand carries follows the measured hand.
    const correction = simLinks && eeLink >= 0
      ? simLinks[eeLink].clone().multiply(planLinks[eeLink].clone().invert()) : null;
    const objects = D.objects.map((o, i) => {
      const n = o.name + '/';
      const X = isoMatrix([pv(n + '@x'), pv(n + '@y'), pv(n + '@z')],
                          [pv(n + '@qx'), pv(n + '@qy'), pv(n + '@qz'), pv(n + '@qw')]);
      if (correction && pv(n + '@held') === 1) X.premultiply(correction);
      return objectKins[i].update(X, (joint) => {
        const m = sv ? sv(n + joint) : undefined;
        return m === undefined || m === null || Number.isNaN(m) ? pv(n + joint) : m;
      });
    });
    return { planLinks: planLinks, simLinks: simLinks, objects: objects };
  }

  // ------------------------------------------------------------------ 3-D view
  const canvas = document.getElementById('view');
  let renderer = null;
  try {
    renderer = new T.WebGLRenderer({ canvas: canvas, antialias: false, preserveDrawingBuffer: true });
  } catch (e) {
    renderer = null;
  }
  const scene = new T.Scene();
  scene.background = new T.Color(0xeef2f5);
  const camera = new T.PerspectiveCamera(45, 2, 0.02, 200);
  camera.up.set(0, 0, 1);
  scene.add(new T.HemisphereLight(0xffffff, 0x8899aa, 1.6));
  const sun = new T.DirectionalLight(0xffffff, 1.4);
  sun.position.set(3, -2, 6);
  scene.add(sun);
  const grid = new T.GridHelper(10, 20, 0x9aa5b1, 0xc8d0d8);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
  const axes = new T.AxesHelper(0.3);
  scene.add(axes);

  const palette = [0xc9a66b, 0x7aa6c2, 0x9bc48a, 0xd98c8c, 0xb39ddb, 0xe0b84f, 0x80cbc4];
  function robotColour(link) {
    if (/rotor/.test(link)) return 0xe8772e;
    if (/gimbal/.test(link)) return 0x3b82c4;
    if (/finger|gripper|ee/.test(link)) return 0x4a4f55;
    if (/arm/.test(link)) return 0x8a939c;
    return 0x2f353b;
  }
  const geometryCache = new Map();
  function geometryOf(s) {
    const key = JSON.stringify([s.type, s.size, s.radius, s.length, s.mesh]);
    if (geometryCache.has(key)) return geometryCache.get(key);
    let g;
    if (s.type === 'box') g = new T.BoxGeometry(s.size[0], s.size[1], s.size[2]);
    else if (s.type === 'cylinder') g = new T.CylinderGeometry(s.radius, s.radius, s.length, 24).rotateX(Math.PI / 2);
    else if (s.type === 'capsule') g = new T.CapsuleGeometry(s.radius, s.length, 4, 16).rotateX(Math.PI / 2);
    else if (s.type === 'sphere') g = new T.SphereGeometry(s.radius, 24, 16);
    else if (s.type === 'mesh') {
      const m = D.meshes[s.mesh];
      g = new T.BufferGeometry();
      g.setAttribute('position', new T.Float32BufferAttribute(m.v, 3));
      g.setIndex(m.i);
      g.computeVertexNormals();
    }
    geometryCache.set(key, g);
    return g;
  }
  // One drawn instance of a model: a group per link, moved by setting its matrix.
  function instance(model, colourOf, opacity) {
    const groups = model.links.map((link) => {
      const group = new T.Group();
      group.matrixAutoUpdate = false;
      const material = new T.MeshLambertMaterial({ color: colourOf(link.name), transparent: opacity < 1,
                                                  opacity: opacity, depthWrite: opacity >= 1 });
      for (const s of link.shapes) {
        const g = geometryOf(s);
        if (!g) continue;
        const mesh = new T.Mesh(g, material);
        mesh.matrixAutoUpdate = false;
        mesh.matrix.copy(isoMatrix(s.p, s.q));
        group.add(mesh);
      }
      scene.add(group);
      return group;
    });
    return {
      groups: groups,
      set(X_WL) { for (let i = 0; i < groups.length; ++i) { groups[i].matrix.copy(X_WL[i]); groups[i].matrixWorldNeedsUpdate = true; } },
      visible(v) { groups.forEach((g) => (g.visible = v)); },
    };
  }
  marks.renderer = performance.now();
  const vehicle = instance(robotModel, robotColour, 1);
  const ghost = simSeries ? instance(robotModel, () => 0x1f6feb, 0.25) : null;
  const objectInstances = D.objects.map((o, i) => {
    const base = new T.Color(/floor|ground/.test(o.name) ? 0xdfe3e6 : palette[i % palette.length]);
    const model = D.models[o.model];
    // Links other than the root a shade lighter (a door against its cabinet), handles darker.
    const shade = (link) => (/handle|knob/.test(link) ? base.clone().multiplyScalar(0.6)
      : link === model.links[model.root].name ? base : base.clone().lerp(new T.Color(0xffffff), 0.25));
    return instance(model, shade, 1);
  });

  // Camera: orbit about a target (the vehicle when following). Drag rotates, the wheel zooms.
  const orbit = { azimuth: -2.2, elevation: 0.45, radius: 2.4, target: new T.Vector3() };
  const follow = document.getElementById('follow');
  const ghostBox = document.getElementById('ghost');
  if (!ghost) ghostBox.parentElement.hidden = true;
  function placeCamera() {
    const c = Math.cos(orbit.elevation);
    camera.position.set(orbit.target.x + orbit.radius * c * Math.cos(orbit.azimuth),
                        orbit.target.y + orbit.radius * c * Math.sin(orbit.azimuth),
                        orbit.target.z + orbit.radius * Math.sin(orbit.elevation));
    camera.lookAt(orbit.target);
  }
  let dragging = null;
  canvas.addEventListener('pointerdown', (e) => { dragging = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointermove', (e) => {
    if (!dragging) return;
    orbit.azimuth -= (e.clientX - dragging.x) * 0.008;
    orbit.elevation = Math.min(1.5, Math.max(-0.2, orbit.elevation + (e.clientY - dragging.y) * 0.008));
    dragging = { x: e.clientX, y: e.clientY };
    draw();
  });
  canvas.addEventListener('pointerup', () => (dragging = null));
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.radius = Math.min(30, Math.max(0.3, orbit.radius * Math.exp(e.deltaY * 0.001)));
    draw();
  }, { passive: false });
  follow.addEventListener('change', () => draw());
  ghostBox.addEventListener('change', () => draw());

  function resize() {
    if (!renderer) return;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
  const sceneCentre = new T.Vector3();
  {
    const w = worldAt(t0);
    const links = w.simLinks || w.planLinks;
    sceneCentre.setFromMatrixPosition(links[robotModel.root]);
  }

  // ------------------------------------------------------------------ drawing one instant
  let now = t0;
  const clock = document.getElementById('clock');
  const stepLabel = document.getElementById('step-label');
  const scrub = document.getElementById('scrub');
  function draw() {
    const w = worldAt(now);
    const shown = w.simLinks || w.planLinks;
    vehicle.set(shown);
    if (ghost) { ghost.set(w.planLinks); ghost.visible(ghostBox.checked); }
    w.objects.forEach((links, i) => objectInstances[i].set(links));
    const target = follow.checked ? new T.Vector3().setFromMatrixPosition(shown[robotModel.root]) : sceneCentre;
    orbit.target.copy(target);
    placeCamera();
    if (renderer) renderer.render(scene, camera);
    clock.textContent = (now - t0).toFixed(2) + ' s';
    const k = stepAt(now);
    const st = steps[k];
    stepLabel.textContent = st ? 'step ' + k + ': ' + st.action + (st.derived_from ? ' — ' + st.derived_from : '') +
      (st.held ? ' (holding ' + st.held + ')' : '') +
      ' — plan ' + st.status + simStepText(k) : '';
    scrub.value = String(Math.round(1000 * (now - t0) / Math.max(1e-9, t1 - t0)));
    plots.forEach((p) => p.cursor(now));
  }
  function simStepText(k) {
    const s = D.sim && D.sim.steps && D.sim.steps[k];
    if (!s || typeof s.success !== 'boolean') return '';
    return ', simulation ' + (s.success ? 'succeeded' : 'failed');
  }
  function setTime(t) {
    now = Math.min(t1, Math.max(t0, t));
    draw();
  }

  // ------------------------------------------------------------------ controls
  const play = document.getElementById('play');
  const speed = document.getElementById('speed');
  let playing = false, lastFrame = 0;
  function tick(ts) {
    if (!playing) return;
    const dt = lastFrame ? (ts - lastFrame) / 1000 : 0;
    lastFrame = ts;
    let t = now + dt * Number(speed.value);
    if (t >= t1) { t = t1; setPlaying(false); }
    setTime(t);
    if (playing) requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    play.innerHTML = on ? '&#10074;&#10074;' : '&#9654;';
    if (on) {
      if (now >= t1) now = t0;
      lastFrame = 0;
      requestAnimationFrame(tick);
    }
  }
  play.addEventListener('click', () => setPlaying(!playing));
  document.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target.tagName !== 'INPUT' && e.target.tagName !== 'SELECT') { e.preventDefault(); setPlaying(!playing); }
  });
  scrub.addEventListener('input', () => { setPlaying(false); setTime(t0 + (t1 - t0) * Number(scrub.value) / 1000); });
  const markers = document.getElementById('markers');
  for (const m of stepMarks) {
    const div = document.createElement('div');
    div.className = 'm' + (m.status === 'success' ? '' : ' failed');
    div.style.left = (100 * (m.t - t0) / Math.max(1e-9, t1 - t0)) + '%';
    div.textContent = String(m.k);
    div.title = m.label + ' (' + m.status + ')';
    markers.appendChild(div);
  }
  // An execution's replans: markers of their own on the timeline.
  for (const ev of (D.events || [])) {
    if (ev.t < t0 || ev.t > t1) continue;
    const div = document.createElement('div');
    div.className = 'm event' + (ev.ok ? '' : ' failed');
    div.style.left = (100 * (ev.t - t0) / Math.max(1e-9, t1 - t0)) + '%';
    div.textContent = ev.label;
    div.title = ev.detail;
    markers.appendChild(div);
  }

  // ------------------------------------------------------------------ plots
  const colours = ['#d62728', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#e377c2', '#8c564b'];
  const plotsEl = document.getElementById('plots');
  const plots = [];
  function addPlot(title, x, series, unit) {
    const box = document.createElement('div');
    box.className = 'plot';
    box.dataset.name = title;
    const h = document.createElement('h3');
    h.textContent = title;
    box.appendChild(h);
    plotsEl.appendChild(box);
    const width = Math.max(300, box.clientWidth - 12);
    const opts = {
      width: width, height: 220,
      scales: { x: { time: false } },
      legend: { live: false },
      cursor: { drag: { x: true, y: false } },
      axes: [{ label: 't [s]', grid: { stroke: '#eceff2' } }, { label: unit, grid: { stroke: '#eceff2' }, size: 56 }],
      series: [{ label: 't' }].concat(series.map((s, i) => ({
        label: s.label, stroke: s.colour || colours[i % colours.length], width: 1.5, dash: s.dash, points: { show: false },
      }))),
    };
    const u = new window.uPlot(opts, [x].concat(series.map((s) => s.values)), box);
    const line = document.createElement('div');
    line.style.cssText = 'position:absolute;top:0;bottom:0;width:0;border-left:1px solid #e11d48;pointer-events:none';
    u.over.appendChild(line);
    for (const m of stepMarks) {
      const tick = document.createElement('div');
      tick.style.cssText = 'position:absolute;top:0;bottom:0;width:0;border-left:1px dashed #9aa5b1;pointer-events:none';
      tick.dataset.t = m.t;
      u.over.appendChild(tick);
    }
    function position() {
      u.over.querySelectorAll('div[data-t]').forEach((d) => (d.style.left = u.valToPos(Number(d.dataset.t), 'x') + 'px'));
    }
    position();
    u.over.addEventListener('click', (e) => {
      const rect = u.over.getBoundingClientRect();
      setPlaying(false);
      setTime(u.posToVal(e.clientX - rect.left, 'x'));
    });
    plots.push({ box: box, u: u, name: title, cursor(t) { line.style.left = u.valToPos(t, 'x') + 'px'; }, position: position });
  }
  const scaled = (values, k) => values.map((v) => v * k);

  function plotSim() {
    const S = simSeries;
    const x = column(S, 't');
    const has = (c) => S.has(c);
    const pair = (names, k, unit, title) => {
      const series = [];
      names.forEach((n, i) => {
        if (has('ref_' + n)) series.push({ label: 'ref ' + n, values: scaled(column(S, 'ref_' + n), k), colour: colours[i], dash: [5, 4] });
        if (has(n)) series.push({ label: n, values: scaled(column(S, n), k), colour: colours[i] });
      });
      if (series.length) addPlot(title, x, series, unit);
    };
    pair(['x', 'y', 'z'], 1, 'm', 'Position: reference (dashed) vs measured');
    pair(['roll', 'pitch', 'yaw'], DEG, 'deg', 'Attitude: reference (dashed) vs measured');
    // Tracking error.
    const err = [];
    if (['x', 'y', 'z'].every((n) => has(n) && has('ref_' + n))) {
      const c = ['x', 'y', 'z'].map((n) => [column(S, n), column(S, 'ref_' + n)]);
      err.push({ label: '|p − p_ref| [mm]', values: x.map((_, r) => 1000 * Math.hypot(c[0][0][r] - c[0][1][r], c[1][0][r] - c[1][1][r], c[2][0][r] - c[2][1][r])) });
    }
    if (['roll', 'pitch', 'yaw'].every((n) => has(n) && has('ref_' + n))) {
      const c = ['roll', 'pitch', 'yaw'].map((n) => [column(S, n), column(S, 'ref_' + n)]);
      const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
      err.push({ label: 'attitude error [deg]', values: x.map((_, r) => DEG * Math.hypot(wrap(c[0][0][r] - c[0][1][r]), wrap(c[1][0][r] - c[1][1][r]), wrap(c[2][0][r] - c[2][1][r]))) });
    }
    const armNames = [1, 2, 3, 4, 5, 6].map((i) => 'arm_' + i).filter((n) => has(n) && has('ref_' + n));
    if (armNames.length) {
      const c = armNames.map((n) => [column(S, n), column(S, 'ref_' + n)]);
      err.push({ label: 'arm joint error [deg]', values: x.map((_, r) => DEG * Math.max(...c.map((p) => Math.abs(p[0][r] - p[1][r])))) });
    }
    if (err.length) addPlot('Tracking error', x, err, 'mm / deg');
    const perGenerator = (prefix, k, unit, title) => {
      const series = [];
      for (let i = 1; i <= 8; ++i) if (has(prefix + i)) series.push({ label: prefix + i, values: scaled(column(S, prefix + i), k) });
      if (series.length) addPlot(title, x, series, unit);
    };
    perGenerator('T_', 1, 'N', 'Thrust T_i of each generator');
    perGenerator('alpha_', DEG, 'deg', 'Tilt α_i of each generator');
    perGenerator('beta_', DEG, 'deg', 'Twist β_i of each generator');
    pair([1, 2, 3, 4, 5, 6].map((i) => 'arm_' + i).filter(has), DEG, 'deg', 'Arm joints: reference (dashed) vs measured');
    const objectColumns = S.columns.filter((c) => c.includes('/'));
    if (objectColumns.length) addPlot('Object joints (measured)', x, objectColumns.map((c) => ({ label: c, values: column(S, c) })), 'rad / m');
  }
  function plotPlan() {
    const P = planned;
    const x = column(P, 't');
    const group = (names, k, unit, title) => {
      const series = names.filter((n) => P.has(n)).map((n) => ({ label: n, values: scaled(column(P, n), k) }));
      if (series.length) addPlot(title, x, series, unit);
    };
    group(['base_x', 'base_y', 'base_z'], 1, 'm', 'Planned position');
    group(['base_roll', 'base_pitch', 'base_yaw'], DEG, 'deg', 'Planned attitude');
    group(armJoints, DEG, 'deg', 'Planned arm joints');
    group(P.columns.filter((c) => c.includes('/') && !c.includes('/@')), 1, 'rad / m', 'Planned object joints');
  }

  // ------------------------------------------------------------------ header, notice, tables
  function text(tag, content, cls) {
    const e = document.createElement(tag);
    e.textContent = content;
    if (cls) e.className = cls;
    return e;
  }
  document.getElementById('title').textContent = 'uamp report: ' + D.task;
  {
    const s = document.getElementById('summary');
    s.appendChild(document.createTextNode('plan '));
    s.appendChild(text('b', D.plan.status, D.plan.status === 'success' ? 'ok' : 'bad'));
    s.appendChild(document.createTextNode(' · ' + steps.length + ' steps · ' + D.plan.duration_s.toFixed(1) + ' s of motion' +
      (D.plan.planning_time_s > 0 ? ' · planned in ' + D.plan.planning_time_s.toFixed(1) + ' s' : '')));
    if (D.sim) {
      s.appendChild(document.createTextNode(' · simulation '));
      s.appendChild(text('b', D.sim.status || 'unknown', D.sim.status === 'success' ? 'ok' : 'bad'));
    }
    if (D.plan.message) s.appendChild(document.createTextNode(' · ' + D.plan.message));
  }
  if (D.sim_notice) {
    const n = document.getElementById('notice');
    n.textContent = D.sim_notice;
    n.hidden = false;
  }
  document.getElementById('view-label').textContent = simSeries
    ? 'simulated vehicle (solid), planned (blue ghost) — drag to orbit, wheel to zoom'
    : 'planned motion — drag to orbit, wheel to zoom';
  function flatten(obj, prefix, out) {
    for (const [k, v] of Object.entries(obj || {})) {
      if (typeof v === 'number') out.push([prefix + k, v]);
      else if (v && typeof v === 'object' && !Array.isArray(v)) flatten(v, prefix + k + '.', out);
    }
    return out;
  }
  // The simulator's per-step figures: tracking RMSE and the success check when it wrote them
  // (uamp.sim/1), else every number of the step's object.
  function simFigures(sim) {
    const t = sim.tracking, parts = [];
    const num = (v, k, digits) => (typeof v === 'number' ? (v * k).toFixed(digits) : null);
    if (t && typeof t === 'object') {
      const p = num(t.position_rmse_m, 1000, 1), a = num(t.attitude_rmse_rad, DEG, 2), q = num(t.arm_rmse_rad, DEG, 2);
      if (p !== null) parts.push('position RMSE ' + p + ' mm');
      if (a !== null) parts.push('attitude RMSE ' + a + '°');
      if (q !== null) parts.push('arm RMSE ' + q + '°');
    }
    const c = sim.check;
    if (c && typeof c === 'object' && typeof c.measured === 'number') {
      parts.push((c.quantity || 'check') + ' ' + Number(c.measured.toPrecision(4)) +
                 (typeof c.target === 'number' ? ' (target ' + Number(c.target.toPrecision(4)) + ')' : ''));
    }
    if (parts.length) return parts.join(', ');
    return flatten(sim, '', []).filter(([k]) => k !== 'index').map(([k, v]) => k + ' = ' + Number(v.toPrecision(4))).join(', ');
  }
  {
    const tab = document.createElement('table');
    const head = tab.insertRow();
    ['step', 'action', 'plan', 'duration [s]', 'min clearance [mm]', 'simulation', 'simulation figures', 'message']
      .forEach((h) => head.appendChild(text('th', h)));
    steps.forEach((st, k) => {
      const r = tab.insertRow();
      const sim = D.sim && D.sim.steps ? D.sim.steps[k] : null;
      r.appendChild(text('td', String(k), 'num'));
      r.appendChild(text('td', st.action + (st.derived_from ? ' — ' + st.derived_from : '') +
        (st.held ? ' (' + st.held + ')' : '')));
      r.appendChild(text('td', st.status, st.status === 'success' ? 'ok' : 'bad'));
      r.appendChild(text('td', (st.t1 - st.t0).toFixed(2), 'num'));
      r.appendChild(text('td', st.status === 'success' ? (1000 * st.metrics.min_clearance_m).toFixed(1) : '', 'num'));
      const ok = sim && typeof sim.success === 'boolean' ? sim.success : null;
      r.appendChild(text('td', ok === null ? '—' : ok ? 'success' : 'failed', ok === null ? '' : ok ? 'ok' : 'bad'));
      r.appendChild(text('td', sim ? simFigures(sim) : ''));
      r.appendChild(text('td', st.message || (sim && sim.message) || ''));
    });
    document.getElementById('tables').appendChild(tab);
  }
  // A goal task: the goal facts and each symbolic plan tried, with why it was rejected.
  if (D.goal_planning) {
    const g = D.goal_planning;
    const p = document.createElement('p');
    p.textContent = 'goal: ' + g.goal_facts.join(', ') + (g.unreachable ? ' — ' + g.unreachable : '');
    document.getElementById('tables').appendChild(p);
    const tab = document.createElement('table');
    const head = tab.insertRow();
    ['symbolic plan', 'outcome', 'failed fact', 'reason'].forEach((h) => head.appendChild(text('th', h)));
    g.attempts.forEach((a, k) => {
      const r = tab.insertRow();
      r.appendChild(text('td', k + ': ' + a.actions.join(' → ')));
      r.appendChild(text('td', a.accepted ? 'accepted' : 'rejected at step ' + a.failed_step, a.accepted ? 'ok' : 'bad'));
      r.appendChild(text('td', a.failed_fact));
      r.appendChild(text('td', a.reason));
    });
    document.getElementById('tables').appendChild(tab);
  }

  // ------------------------------------------------------------------ layout for tests
  function rectOf(el) {
    const r = el.getBoundingClientRect();
    return { x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height };
  }
  function layout() {
    const regions = { view: rectOf(canvas) };
    plots.forEach((p, i) => (regions['plot' + i + ': ' + p.name] = rectOf(p.u.over)));
    return { webgl: !!renderer, regions: regions, scrubber: rectOf(scrub), time: now, t0: t0, t1: t1,
             simulation: !!simSeries, height: document.documentElement.scrollHeight,
             events: document.querySelectorAll('#markers .m.event').length };
  }

  // ------------------------------------------------------------------ start
  if (!renderer) {
    const e = document.getElementById('view-error');
    e.textContent = 'The 3-D view needs WebGL, which this browser did not provide.';
    e.hidden = false;
  }
  marks.scene = performance.now();
  if (simSeries) plotSim(); else plotPlan();
  marks.plots = performance.now();
  resize();
  window.addEventListener('resize', () => {
    resize();
    plots.forEach((p) => { p.u.setSize({ width: Math.max(300, p.box.clientWidth - 12), height: 220 }); p.position(); });
    draw();
  });
  // report.html#t=12.5 opens at 12.5 s.
  const start = /(?:^#|&)t=([0-9.]+)/.exec(window.location.hash);
  if (start) now = Math.min(t1, t0 + Number(start[1]));
  draw();
  api.readyMs = marks.drawn = performance.now();
})();
