/* setplan plan inspector: the plan tree, failed refinements, figures and a three.js replay
 * of the bottom level's trajectories. Reads the page's #plan-data JSON and the model assets
 * (window.SETPLAN_ASSETS); forward kinematics runs here from the URDF's kinematic tree. */
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("plan-data").textContent);
  const ASSETS = window.SETPLAN_ASSETS || {};
  const side = document.getElementById("side");
  const el = (tag, cls, text) => {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  };
  const fmt = (x, nd) => (x === null || x === undefined ? "-" : Number(x).toFixed(nd === undefined ? 3 : nd));

  // ------------------------------------------------------------------ summary and figures
  function summary() {
    const s = D.summary, box = el("section", "summary");
    box.appendChild(el("h1", "", s.domain || "plan"));
    const ok = s.status === "success";
    const line = el("div", "status " + (ok ? "ok" : "bad"),
      `${s.status}${s.reason ? " - " + s.reason : ""} · ${s.optimized ? "optimized" : "original"} domain`);
    box.appendChild(line);
    const facts = el("div", "facts");
    facts.textContent = `${s.plan_length} ${s.bottom_level || ""} steps · ${s.backtracks} backtracks · ` +
      `${D.failures} failed refinements · planning ${fmt(s.planning_time_s, 2)} s` +
      (s.execution_time_s ? ` · execution ${fmt(s.execution_time_s, 1)} s` : "") +
      (s.valid === null || s.valid === undefined ? "" : ` · validator: ${s.valid ? "valid" : "INVALID " + (s.validation || "")}`);
    box.appendChild(facts);
    side.appendChild(box);
  }

  function bars(title, rows, key, unit, nd) {
    const max = Math.max(1e-12, ...rows.map(r => r[1][key] || 0));
    const wrap = el("div", "bars");
    wrap.appendChild(el("div", "bars-title", title));
    for (const [name, st] of rows) {
      const row = el("div", "bar-row");
      row.appendChild(el("span", "bar-name", name));
      const track = el("span", "bar-track"), bar = el("span", "bar");
      bar.style.width = (100 * (st[key] || 0) / max).toFixed(1) + "%";
      track.appendChild(bar);
      row.appendChild(track);
      row.appendChild(el("span", "bar-value", fmt(st[key] || 0, nd) + unit));
      wrap.appendChild(row);
    }
    return wrap;
  }

  function levels() {
    const rows = Object.entries(D.levels || {});
    if (!rows.length) return;
    const sec = section("Levels", true);
    const t = el("table", "levels");
    const head = el("tr");
    for (const h of ["level", "steps", "searches", "expansions", "generated", "backtracks", "time [s]"]) head.appendChild(el("th", "", h));
    t.appendChild(head);
    for (const [name, st] of rows) {
      const tr = el("tr");
      for (const v of [name, st.steps, st.searches, st.expansions, st.generated, st.backtracks, fmt(st.time_s, 3)]) tr.appendChild(el("td", "", v));
      t.appendChild(tr);
    }
    sec.body.appendChild(t);
    const fig = el("div", "figures");
    fig.appendChild(bars("planning time per level", rows, "time_s", " s", 3));
    fig.appendChild(bars("expansions per level", rows, "expansions", "", 0));
    fig.appendChild(bars("backtracks per level", rows, "backtracks", "", 0));
    sec.body.appendChild(fig);
  }

  function section(title, open) {
    const d = el("details", "section");
    d.open = !!open;
    d.appendChild(el("summary", "", title));
    const body = el("div", "section-body");
    d.appendChild(body);
    side.appendChild(d);
    return { root: d, body: body };
  }

  function harmonizer() {
    const sec = section("Harmonizer report", false);
    sec.root.id = "harmonizer";
    const r = D.harmonizer;
    sec.body.appendChild(el("div", "source", "source: " + D.harmonizer_source));
    if (!r) return;
    const list = el("ul", "report");
    const add = (text, cls) => list.appendChild(el("li", cls || "", text));
    add("goal concept bases: " + ((r.goal_bases || []).join(", ") || "-"));
    if (!r.changed) add("nothing changed: " + (r.reason || "no reformulation applies"));
    for (const f of r.reformulations || []) {
      const target = f.target_base || f.element_base;
      add(`reformulated: ${f.holder_base}.${f.role} (${f.array ? "array" : "direct role"}) → instances of ${f.element_base}` +
          (target !== f.element_base ? ` (itself reformulated into ${target})` : "") +
          (f.may_be_empty ? `; ${target} extended with ∅` : "") +
          ((f.sources || []).length ? `; used by ${f.sources.join(", ")}` : ""));
    }
    for (const c of r.chains || []) add("holder chain: " + c);
    for (const c of r.concepts || []) {
      const li = el("li", "");
      li.appendChild(el("div", "", `at ${c.where}: ${c.before_base || ""} → ${c.after_base || ""}`));
      li.appendChild(el("div", "mono", "before: " + (c.before || "")));
      li.appendChild(el("div", "mono", "after:  " + (c.after || "")));
      list.appendChild(li);
    }
    for (const e of r.empty_extensions || []) add(typeof e === "string" ? "∅ extension: " + e :
      `∅ extension: base ${e.base} ∪ {∅} for empty ${e.holder_base}.${e.role}`);
    for (const w of r.wrapped_operators || []) add(`wrapped operator ${w.name} (level ${w.level}` + (w.cost !== undefined ? `, cost ${w.cost}` : "") + ")" +
      (w.roles ? ": " + Object.entries(w.roles).map(([k, v]) => `${k}=${v}`).join(", ") : ""));
    const views = (r.state_view_operators || []).map(v => v.name);
    if (views.length) add("operators seeing the back-translated state only: " + views.join(", "));
    for (const s of r.skipped || []) add("skipped: " + (typeof s === "string" ? s : JSON.stringify(s)));
    sec.body.appendChild(list);
  }

  function execution() {
    const ex = D.execution;
    if (!ex) return;
    const sec = section("Execution: localization estimates vs. truth", true);
    sec.root.id = "execution";
    if (ex.goal_in_sim !== undefined) sec.body.appendChild(el("div", "facts", "goal in the simulated cell: " + JSON.stringify(ex.goal_in_sim)));
    const loc = ex.localization || [];
    if (loc.length) {
      const t = el("table", "levels");
      const head = el("tr");
      for (const h of ["object", "phase", "source", "error [mm]", "error [deg]", "time [s]"]) head.appendChild(el("th", "", h));
      t.appendChild(head);
      for (const r of loc) {
        const tr = el("tr");
        for (const v of [r.object, r.phase, r.source, fmt(r.error_mm, 2), fmt(r.error_deg, 2), fmt(r.time_s, 2)]) tr.appendChild(el("td", "", v));
        t.appendChild(tr);
      }
      sec.body.appendChild(t);
    }
    const checks = ex.wrist_checks || [];
    if (checks.length) {
      sec.body.appendChild(el("div", "bars-title", "wrist-camera checks (absolute pose from the wrist image vs. the depth estimate)"));
      const t = el("table", "levels");
      const head = el("tr");
      for (const h of ["object", "arm", "found", "gap [mm]", "gap [deg]", "error [mm]", "error [deg]"]) head.appendChild(el("th", "", h));
      t.appendChild(head);
      for (const r of checks) {
        const tr = el("tr");
        for (const v of [r.object, r.arm, r.ok ? "yes" : "no" + (r.reason ? ": " + r.reason : ""), fmt(r.gap_to_depth_mm, 2), fmt(r.gap_to_depth_deg, 2), fmt(r.error_mm, 2), fmt(r.error_deg, 2)]) tr.appendChild(el("td", "", v));
        t.appendChild(tr);
      }
      sec.body.appendChild(t);
    }
    for (const line of ex.summary || []) sec.body.appendChild(el("pre", "mono", line));
    if ((ex.events || []).length) {
      const ul = el("ul", "report");
      for (const e of ex.events) ul.appendChild(el("li", "", e));
      sec.body.appendChild(ul);
    }
  }

  // ------------------------------------------------------------------ the plan tree
  const nodeEls = {};
  let replayIndex = {};          // node id -> index into timeline.steps

  function firstReplayed(n) {
    if (n.id in replayIndex) return replayIndex[n.id];
    for (const c of n.children) {
      const k = firstReplayed(c);
      if (k !== undefined) return k;
    }
    return undefined;
  }

  function nodeRow(n, discarded) {
    const label = el("span", "label");
    label.appendChild(el("span", "lvl lvl-" + n.level, n.level));
    label.appendChild(el("span", "step", n.step || "(meet the goal on this level)"));
    if (n.original) {
      const o = el("span", "orig", "original: " + n.original);
      o.title = "the same step in the original domain's ids (the harmonizer renamed it)";
      label.appendChild(o);
    }
    if (n.executed) {
      const ex = n.exec || {};
      const failedInCell = ex.ok === false;
      const tag = el("span", "tag " + (failedInCell ? "exec-failed" : "executed"),
        failedInCell ? "failed in the cell" : "executed" + (ex.sim_s !== undefined ? ` · ${fmt(ex.sim_s, 1)} s simulated` : ""));
      if (ex.reason || ex.error) tag.title = ex.reason || ex.error;
      label.appendChild(tag);
    }
    if (n.failed.length) label.appendChild(el("span", "tag backtrack", `${n.failed.length} backtrack${n.failed.length > 1 ? "s" : ""}`));
    if (n.has_traj) label.appendChild(el("span", "tag traj", n.phases.length + " motions"));
    if (!discarded) {
      const k = firstReplayed(n);
      if (k !== undefined) {
        label.classList.add("seekable");
        label.title = "replay from here";
        label.addEventListener("click", ev => { ev.preventDefault(); ev.stopPropagation(); hideGhost(); seekStep(k); });
      }
    }
    return label;
  }

  function renderNode(n, discarded) {
    const hasKids = n.children.length || n.failed.length;
    let box;
    if (hasKids) {
      box = el("details", "node");
      box.open = true;
      const s = el("summary");
      s.appendChild(nodeRow(n, discarded));
      box.appendChild(s);
    } else {
      box = el("div", "node leaf");
      box.appendChild(nodeRow(n, discarded));
    }
    box.dataset.node = n.id;
    box.dataset.level = n.level;
    if (n.failed.length) box.classList.add("backtracked");
    nodeEls[n.id] = box;
    const kids = el("div", "kids");
    for (const f of n.failed) {
      const fd = el("div", "failed");
      fd.appendChild(el("div", "failed-head", `✗ failed refinement (${f.level}) ${f.step}`));
      fd.appendChild(el("div", "reason", f.reason));
      if (!discarded && V && V.timeline && V.timeline.times.length) {
        const b = el("button", "show3d", "show in 3D");
        b.title = "replay the state this refinement was tried in, the bodies its reason names in red";
        b.addEventListener("click", ev => { ev.preventDefault(); ev.stopPropagation(); showFailure(f, n); });
        fd.appendChild(b);
      }
      if (f.partial.length) {
        const pd = el("details", "partial");
        pd.appendChild(el("summary", "", `discarded partial refinement: ${f.partial.length} step${f.partial.length > 1 ? "s" : ""}`));
        for (const p of f.partial) pd.appendChild(renderNode(p, true));
        fd.appendChild(pd);
      }
      kids.appendChild(fd);
    }
    for (const c of n.children) kids.appendChild(renderNode(c, discarded));
    if (hasKids) box.appendChild(kids);
    return box;
  }

  function tree() {
    const sec = section("Plan tree", true);
    sec.root.id = "tree";
    const tools = el("div", "tree-tools");
    const levelsSeen = [];
    (function walk(ns) { for (const n of ns) { if (!levelsSeen.includes(n.level)) levelsSeen.push(n.level); walk(n.children); } })(D.tree);
    for (const lv of levelsSeen) {
      const b = el("button", "", "expand to " + lv);
      b.addEventListener("click", () => {
        const depth = levelsSeen.indexOf(lv);
        document.querySelectorAll("#tree details.node").forEach(d => {
          d.open = levelsSeen.indexOf(d.dataset.level) < depth;
        });
      });
      tools.appendChild(b);
    }
    const fb = el("button", "", "failures only");
    fb.addEventListener("click", () => {
      document.querySelectorAll("#tree details.node").forEach(d => { d.open = !!d.querySelector(".failed"); });
    });
    tools.appendChild(fb);
    sec.body.appendChild(tools);
    const root = el("div", "tree");
    for (const n of D.tree) root.appendChild(renderNode(n, false));
    sec.body.appendChild(root);
  }

  // ------------------------------------------------------------------ 3D replay
  const V = D.view3d;
  let T = null, renderer, scene3, camera, controls, armsState = [], objectMeshes = {}, ghosts = [];
  let playing = false, speed = 1, t = 0, tEnd = 0, lastStep = -1, dirty = true, lastClock = null;
  let labels = [], highlighted = [];
  let ghost = null;              // a failed refinement's refuted pose: {arm, q, what, meshes, marker}

  function m4(flat) { const m = new THREE.Matrix4(); m.set(...flat); return m; }
  function m4rows(rows) { return m4(rows.flat ? rows.flat() : rows); }
  function decode(b64, Type) {
    const bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  function buildArm(a, k) {
    const asset = ASSETS[a.asset];
    if (!asset) throw new Error("setplan view: model asset " + a.asset + " is missing (assets/" + a.asset + ".js)");
    const tint = [[0.93, 0.95, 1.0], [1.0, 0.95, 0.9]][k % 2];
    const geoms = asset.meshes.map(m => {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.BufferAttribute(decode(m.v, Float32Array), 3));
      g.setIndex(new THREE.BufferAttribute(decode(m.i, m.i32 ? Uint32Array : Uint16Array), 1));
      g.computeVertexNormals();
      return g;
    });
    const byName = {};
    asset.joints.forEach((j, idx) => { byName[j.name] = idx; });
    const q0 = new Float64Array(Math.max(1, asset.nq));
    for (const [name, v] of Object.entries(a.fixed || {})) if (name in byName) q0[asset.joints[byName[name]].iq] = v;
    const armIq = a.joints.map(n => {
      if (!(n in byName)) throw new Error("setplan view: joint " + n + " not in the URDF of arm " + a.name);
      return asset.joints[byName[n]].iq;
    });
    const visuals = asset.visuals.map(v => {
      const dark = /hand|finger|link7/.test(v.name);
      const c = dark ? [0.25, 0.25, 0.28] : v.color.map((x, i) => Math.min(1, x * tint[i]));
      const mat = new THREE.MeshStandardMaterial({ color: new THREE.Color(c[0], c[1], c[2]), roughness: 0.6, metalness: 0.05 });
      const mesh = new THREE.Mesh(geoms[v.mesh], mat);
      mesh.matrixAutoUpdate = false;
      mesh.name = a.name + "/" + v.name;
      scene3.add(mesh);
      return { v: v, mesh: mesh, origin: m4(v.origin) };
    });
    return { spec: a, asset: asset, q0: q0, armIq: armIq, visuals: visuals, base: m4rows(a.base || [1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]),
             jointOrigins: asset.joints.map(j => m4(j.origin)), oMi: asset.joints.map(() => new THREE.Matrix4()),
             tcpFrame: asset.frames[a.tcp] };
  }

  const tmpM = new THREE.Matrix4(), tmpV = new THREE.Vector3();
  function armFK(arm, row) {
    const q = arm.q0.slice();
    arm.armIq.forEach((iq, k) => { q[iq] = row[k]; });
    arm.asset.joints.forEach((j, idx) => {
      const M = arm.oMi[idx];
      if (j.parent < 0) { M.copy(arm.base); return; }
      M.multiplyMatrices(arm.oMi[j.parent], arm.jointOrigins[idx]);
      if (j.type === "R") M.multiply(tmpM.makeRotationAxis(tmpV.set(j.axis[0], j.axis[1], j.axis[2]), q[j.iq]));
      else if (j.type === "P") M.multiply(tmpM.makeTranslation(j.axis[0] * q[j.iq], j.axis[1] * q[j.iq], j.axis[2] * q[j.iq]));
    });
    const f = arm.tcpFrame;
    return new THREE.Matrix4().multiplyMatrices(arm.oMi[f.joint], m4(f.origin));
  }

  // an object's geometry by its shape (docs/viewer.md): a box of its size, a cylinder along its
  // z axis (radius, length), or a mesh embedded in the scene (vertices, faces, part frame)
  function shapeGeometry(o) {
    const s = o.size || [0.05, 0.05, 0.05];
    if (o.shape === "cylinder") {
      const r = o.radius !== undefined ? o.radius : s[0] / 2, h = o.length !== undefined ? o.length : s[2];
      return new THREE.CylinderGeometry(r, r, h, 24).rotateX(Math.PI / 2);
    }
    if (o.shape === "mesh" && o.mesh && o.mesh.vertices && o.mesh.faces) {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(o.mesh.vertices, 3));
      g.setIndex(o.mesh.faces);
      g.computeVertexNormals();
      return g;
    }
    return new THREE.BoxGeometry(s[0], s[1], s[2]);
  }

  function boxMesh(o, color, wire) {
    const g = shapeGeometry(o);
    const mat = wire ? new THREE.MeshBasicMaterial({ color: color, wireframe: true })
                     : new THREE.MeshStandardMaterial({ color: color, roughness: 0.7 });
    const m = new THREE.Mesh(g, mat);
    m.matrixAutoUpdate = false;
    return m;
  }

  function init3d() {
    T = V.timeline;
    tEnd = T.times.length ? T.times[T.times.length - 1] : 0;
    const stage = document.getElementById("stage");
    controlsBar();
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    renderer.setSize(stage.clientWidth, stage.clientHeight);
    renderer.setClearColor(0xeef1f5);
    stage.appendChild(renderer.domElement);
    scene3 = new THREE.Scene();
    camera = new THREE.PerspectiveCamera(45, stage.clientWidth / Math.max(1, stage.clientHeight), 0.02, 20);
    camera.up.set(0, 0, 1);
    controls = new THREE.OrbitControls(camera, renderer.domElement);
    frameScene();
    controls.addEventListener("change", () => { dirty = true; });
    scene3.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 0.75));
    const sun = new THREE.DirectionalLight(0xffffff, 0.75);
    sun.position.set(1.5, -1.0, 2.5);
    scene3.add(sun);
    const grid = new THREE.GridHelper(3, 30, 0xb0b8c0, 0xd0d6dc);
    grid.rotation.x = Math.PI / 2;
    scene3.add(grid);
    armsState = V.arms.map(buildArm);
    for (const o of V.objects) {
      const m = boxMesh(o, o.color || "#999999", false);
      m.name = o.name;
      scene3.add(m);
      objectMeshes[o.name] = { mesh: m, pose0: m4rows(o.pose) };
    }
    ghostBoxes();
    buildLabels();
    window.addEventListener("resize", () => {
      renderer.setSize(stage.clientWidth, stage.clientHeight);
      camera.aspect = stage.clientWidth / Math.max(1, stage.clientHeight);
      camera.updateProjectionMatrix();
      dirty = true;
    });
    apply(0);
    requestAnimationFrame(loop);
  }

  function frameScene() {
    // look at the middle of the arms' bases and the objects, from the front right, far enough
    // to see all of them (the dual-arm cell: about 1.7 m away)
    const pts = V.objects.map(o => { const p = o.pose; return [p[0][3], p[1][3], p[2][3]]; });
    // every arm whole: its base and the height it stands up to at its ready posture (~1 m)
    for (const a of V.arms) if (a.base) {
      pts.push([a.base[0][3], a.base[1][3], a.base[2][3]]);
      pts.push([a.base[0][3], a.base[1][3], a.base[2][3] + 1.0]);
    }
    const lo = [0, 1, 2].map(i => Math.min(...pts.map(p => p[i]))), hi = [0, 1, 2].map(i => Math.max(...pts.map(p => p[i])));
    const c = lo.map((v, i) => (v + hi[i]) / 2), size = Math.max(0.5, ...hi.map((v, i) => v - lo[i]));
    const d = 2.1 * size;
    controls.target.set(c[0], c[1], c[2]);
    camera.position.set(c[0] + 0.70 * d, c[1] - 0.62 * d, c[2] + 0.42 * d);
    camera.near = 0.02; camera.far = 20;
    camera.updateProjectionMatrix();
    controls.update();
    dirty = true;
  }

  function ghostBoxes() {
    const loc = (D.execution || {}).localization || [];
    const sizes = {};
    for (const o of V.objects) sizes[o.name] = o;
    for (const r of loc) {
      if (!r.estimate || !r.truth) continue;
      const o = sizes[r.object] || { size: [0.05, 0.05, 0.05] };
      for (const [pose, color] of [[r.estimate, 0xffaa00], [r.truth, 0x00aa44]]) {
        const g = boxMesh(o, color, true);
        g.matrix.copy(m4rows(pose));
        g.visible = false;
        scene3.add(g);
        ghosts.push(g);
      }
    }
    if (ghosts.length) {
      const lab = el("label", "ghosts"), cb = el("input");
      cb.type = "checkbox";
      cb.id = "ghosts";
      cb.addEventListener("change", () => { ghosts.forEach(g => { g.visible = cb.checked; }); dirty = true; });
      lab.append(cb, document.createTextNode(" localization: estimates (orange) vs truth (green)"));
      document.getElementById("controls").insertBefore(lab, document.querySelector("#controls .source"));
    }
  }

  function frameAt(time) {
    const ts = T.times;
    let lo = 0, hi = ts.length - 1;
    if (time <= ts[0]) return [0, 0];
    if (time >= ts[hi]) return [hi, 0];
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (ts[mid] <= time) lo = mid; else hi = mid; }
    return [lo, (time - ts[lo]) / Math.max(1e-9, ts[lo + 1] - ts[lo])];
  }

  function segmentOf(frame) {
    const S = T.segments;
    let lo = 0, hi = S.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (S[mid].frame <= frame) lo = mid; else hi = mid - 1; }
    return lo;
  }

  function stepOf(seg) {
    let k = 0;
    while (k + 1 < T.steps.length && T.steps[k + 1].first <= seg) k++;
    return k;
  }

  function apply(time) {
    if (!T || !T.times.length) return;
    t = Math.max(0, Math.min(tEnd, time));
    const [i, a] = frameAt(t);
    const j = Math.min(i + 1, T.times.length - 1);
    const tcp = {};
    for (const arm of armsState) {
      const Q = T.q[arm.spec.name];
      const row = Q[i].map((v, k) => v + a * (Q[j][k] - v));
      tcp[arm.spec.name] = armFK(arm, row);
      for (const vis of arm.visuals) vis.mesh.matrix.multiplyMatrices(arm.oMi[vis.v.joint], vis.origin);
    }
    const s = segmentOf(i);
    for (const name in objectMeshes) objectMeshes[name].mesh.matrix.copy(objectMeshes[name].pose0);
    for (let k = 0; k <= s; k++) {
      for (const [name, pose] of Object.entries(T.segments[k].rest || {})) {
        if (objectMeshes[name]) objectMeshes[name].mesh.matrix.copy(m4(pose));
      }
    }
    for (const [armName, list] of Object.entries(T.segments[s].held || {})) {
      for (const [name, rel] of list) {
        if (objectMeshes[name] && tcp[armName]) objectMeshes[name].mesh.matrix.multiplyMatrices(tcp[armName], m4(rel));
      }
    }
    for (const lab of labels) {
      const e = lab.object ? objectMeshes[lab.object].mesh.matrix.elements : (tcp[lab.arm] || {}).elements;
      if (e) lab.sprite.position.set(e[12], e[13], e[14] + (lab.object ? lab.lift : 0.16));
    }
    const k = stepOf(s);
    if (k !== lastStep) { highlight(k); lastStep = k; }
    const seg = T.segments[s];
    const info = document.getElementById("now");
    if (info) info.textContent = `step ${k + 1}/${T.steps.length} · ${seg.arm}: ${seg.phase} · ${t.toFixed(2)} / ${tEnd.toFixed(2)} s`;
    const scrub = document.getElementById("scrubber");
    if (scrub && document.activeElement !== scrub) scrub.value = String(Math.round(1000 * t / Math.max(1e-9, tEnd)));
    dirty = true;
  }

  function highlight(k) {
    document.querySelectorAll("#tree .current").forEach(e => e.classList.remove("current"));
    const st = T.steps[k];
    if (!st) return;
    const box = nodeEls[st.node];
    if (!box) return;
    box.classList.add("current");
    let p = box.parentElement;
    while (p && p.id !== "tree") { if (p.tagName === "DETAILS" && p.classList.contains("node")) p.open = true; p = p.parentElement; }
    box.scrollIntoView({ block: "nearest" });
  }

  function seekStep(k) {
    if (!T || !T.steps[k]) return;
    apply(T.times[T.segments[T.steps[k].first].frame]);
    renderNow();
  }

  function textSprite(text, color) {
    const c = document.createElement("canvas"), g = c.getContext("2d");
    const px = 28;
    g.font = `${px}px sans-serif`;
    c.width = Math.ceil(g.measureText(text).width) + 16; c.height = px + 14;
    g.font = `${px}px sans-serif`;
    g.fillStyle = "rgba(255,255,255,0.82)"; g.fillRect(0, 0, c.width, c.height);
    g.fillStyle = color || "#222"; g.textBaseline = "middle"; g.fillText(text, 8, c.height / 2);
    const tex = new THREE.CanvasTexture(c);
    const sp = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true }));
    const h = 0.045;
    sp.scale.set(h * c.width / c.height, h, 1);
    sp.renderOrder = 10;
    return sp;
  }

  function buildLabels() {
    // the arms by name above their bases, every loose part above itself (following it)
    for (const a of V.arms) {
      const sp = textSprite(a.name + " arm", "#1a3d7a");
      scene3.add(sp);
      labels.push({ sprite: sp, arm: a.name });         // placed above its hand, following it
    }
    const largest = Math.max(...V.objects.map(o => Math.max(...(o.size || [0]))));
    for (const o of V.objects) {
      const size = Math.max(...(o.size || [0]));
      if (size >= largest || size < 0.03) continue;     // the table; small parts (dozens of them)
      const sp = textSprite(o.name, "#333");
      scene3.add(sp);
      labels.push({ sprite: sp, object: o.name, lift: (o.size ? o.size[2] / 2 : 0.03) + 0.05 });
    }
  }

  function collidingNames(reason) {
    // "('right_panda_link5_0', 'table')" pairs and "left_panda_hand - right_panda_link7" pairs
    const names = [];
    for (const m of String(reason).matchAll(/\('([\w.-]+)', '([\w.-]+)'\)/g)) names.push(m[1], m[2]);
    for (const m of String(reason).matchAll(/([A-Za-z][\w.]*) - ([A-Za-z][\w.]*)/g)) names.push(m[1], m[2]);
    return [...new Set(names)];
  }

  function meshesNamed(name) {
    if (objectMeshes[name]) return [objectMeshes[name].mesh];
    const out = [];
    for (const arm of armsState) {
      const prefix = arm.spec.name + "_";
      if (!name.startsWith(prefix)) continue;
      const rest = name.slice(prefix.length), link = rest.replace(/_\d+$/, "");
      for (const vis of arm.visuals) {
        const vn = vis.v.name;
        if (vn === rest || vn.replace(/_\d+$/, "") === link) out.push(vis.mesh);
      }
    }
    return out;
  }

  function clearHighlight() {
    for (const h of highlighted) h.mesh.material.emissive.setHex(h.emissive);
    highlighted = [];
  }

  const ghostMaterial = () => new THREE.MeshStandardMaterial({ color: 0xff2020, emissive: 0x880000, roughness: 0.5,
                                                                transparent: true, opacity: 0.45, depthWrite: false });

  function hideGhost() {
    if (!ghost) return;
    for (const m of ghost.meshes) m.visible = false;
    if (ghost.marker) ghost.marker.visible = false;
    ghost.shown = false;
    dirty = true;
  }

  function showGhost(g) {
    // the refuted pose of a failed refinement (the plan file's failed[].detail): the arm's
    // meshes again, translucent red, at the refuted joints `q`; where the failure has no
    // configuration (out of reach), a marker at its tcp target. The replayed arm stays where it stood.
    hideGhost();
    if (!g || typeof g.arm !== "string") return null;
    const arm = armsState.find(a => a.spec.name === g.arm);
    if (!arm) return null;
    if (ghost && ghost.arm !== g.arm) { dropGhost(); ghost = null; }
    if (!ghost) {
      ghost = { arm: g.arm, meshes: arm.visuals.map(vis => {
        const mesh = new THREE.Mesh(vis.mesh.geometry, ghostMaterial());
        mesh.matrixAutoUpdate = false;
        mesh.renderOrder = 5;
        mesh.name = "ghost/" + vis.mesh.name;
        mesh.visible = false;
        scene3.add(mesh);
        return mesh;
      }), marker: null };
    }
    ghost.q = null; ghost.what = g.what || "";
    for (const m of ghost.meshes) { m.material.opacity = 0.4; m.material.emissive.setHex(0x660000); }
    if (Array.isArray(g.q) && g.q.length === arm.armIq.length) {
      armFK(arm, g.q);             // overwrites the arm's link poses: the replayed ones are set already
      arm.visuals.forEach((vis, i) => {
        ghost.meshes[i].matrix.multiplyMatrices(arm.oMi[vis.v.joint], vis.origin);
        ghost.meshes[i].visible = true;
      });
      ghost.q = g.q.slice();
    } else if (Array.isArray(g.tcp) && g.tcp.length === 4) {
      if (!ghost.marker) {
        ghost.marker = new THREE.AxesHelper(0.12);
        ghost.marker.matrixAutoUpdate = false;
        ghost.marker.renderOrder = 6;
        scene3.add(ghost.marker);
      }
      ghost.marker.matrix.copy(m4rows(g.tcp));
      ghost.marker.visible = true;
    } else {
      return null;
    }
    ghost.shown = true;
    dirty = true;
    return ghost;
  }

  function dropGhost() {
    for (const m of ghost.meshes) { scene3.remove(m); m.material.dispose(); }
    if (ghost.marker) scene3.remove(ghost.marker);
  }

  function showFailure(f, node) {
    // the state the refinement was tried in: the replay at the node that carries it; the
    // bodies its reason names (a colliding pair, a link and the table) drawn in red, and,
    // where the plan file has it, the refuted pose as a red ghost of the arm (showGhost)
    clearHighlight();
    const g = f.ghost || null;
    const names = [...new Set([...collidingNames(f.reason), ...((g && g.pairs) || []).flat()])];
    const k = firstReplayed(node);
    if (k !== undefined) seekStep(k);
    const shown = showGhost(g);
    // a link of the ghost's arm is red on the ghost (at the refuted pose), not where the arm stands
    const ghostArm = shown && shown.q ? armsState.find(a => a.spec.name === shown.arm) : null;
    for (const name of names) for (const mesh of meshesNamed(name)) {
      const i = ghostArm ? ghostArm.visuals.findIndex(v => v.mesh === mesh) : -1;
      const target = i >= 0 ? shown.meshes[i] : mesh;
      if (!target.material.emissive) continue;
      if (i >= 0) target.material.opacity = 0.85;
      highlighted.push({ mesh: target, emissive: target.material.emissive.getHex() });
      target.material.emissive.setHex(0xdd0000);
    }
    const pose = !shown ? "" : (shown.q ? `${g.arm} arm at the refuted pose (${g.what || "refuted"}): red ghost · `
                                        : `${g.arm} arm: no configuration (${g.what || "refuted"}), its tcp target drawn as axes · `);
    const note = document.getElementById("failure-note");
    if (note) note.textContent = `✗ ${f.step} (${f.level}): ` + pose +
      (names.length ? "in collision: " + names.join(", ") + " (red)" : "no colliding bodies named") +
      " · shown at the state it was tried in";
    dirty = true;
    renderNow();
    return names;
  }

  function controlsBar() {
    const bar = document.getElementById("controls");
    const play = el("button", "", "▶ play");
    play.id = "play";
    play.addEventListener("click", () => { playing ? pause() : start(); });
    const sp = el("select");
    sp.id = "speed";
    for (const v of [0.25, 0.5, 1, 2, 4, 8, 16]) { const o = el("option", "", v + "x"); o.value = v; if (v === 1) o.selected = true; sp.appendChild(o); }
    sp.addEventListener("change", () => { speed = Number(sp.value); });
    const scrub = el("input");
    scrub.type = "range"; scrub.min = 0; scrub.max = 1000; scrub.value = 0; scrub.id = "scrubber";
    scrub.addEventListener("input", () => { apply(tEnd * Number(scrub.value) / 1000); });
    const prev = el("button", "", "◀ step"), next = el("button", "", "step ▶");
    prev.addEventListener("click", () => seekStep(Math.max(0, lastStep - 1)));
    next.addEventListener("click", () => seekStep(Math.min(T.steps.length - 1, lastStep + 1)));
    const reset = el("button", "", "⟲ reset view");
    reset.id = "reset-view";
    reset.title = "back to the default framing (both arms and the table)";
    reset.addEventListener("click", () => { frameScene(); renderNow(); });
    const lab = el("label", "labels"), cb = el("input");
    cb.type = "checkbox"; cb.id = "labels"; cb.checked = true;
    cb.addEventListener("change", () => { labels.forEach(l => { l.sprite.visible = cb.checked; }); dirty = true; });
    lab.append(cb, document.createTextNode(" labels"));
    bar.append(play, prev, next, sp, scrub, reset, lab, el("span", "now", ""));
    bar.lastChild.id = "now";
    const why = el("div", "failure-note", "");
    why.id = "failure-note";
    bar.appendChild(why);
    const src = el("div", "source", `scene: ${V.scene_source} · held objects: ${T.held_source}`);
    bar.appendChild(src);
  }

  function start() { if (t >= tEnd) t = 0; playing = true; lastClock = null; document.getElementById("play").textContent = "❚❚ pause"; }
  function pause() { playing = false; document.getElementById("play").textContent = "▶ play"; }

  function renderNow() { renderer.render(scene3, camera); dirty = false; }

  function loop(now) {
    if (playing) {
      if (lastClock !== null) apply(t + speed * (now - lastClock) / 1000);
      lastClock = now;
      if (t >= tEnd) pause();
    }
    if (dirty) renderNow();
    if (window.setplanReady === undefined) window.setplanReady = performance.now();
    requestAnimationFrame(loop);
  }

  // ------------------------------------------------------------------ page
  if (V && V.timeline) V.timeline.steps.forEach((st, k) => { replayIndex[st.node] = k; });
  summary();
  levels();
  tree();
  if (D.execution) execution();
  harmonizer();
  // sections other scripts register (learned.js: the learned rules and one failed pose each)
  for (const add of window.setplanSections || []) add({ D: D, V: V, el: el, section: section, showFailure: showFailure,
                                                       replay: !!(V && V.timeline && V.timeline.times.length) });
  if (V && V.timeline && V.timeline.times.length) {
    init3d();
  } else {
    document.getElementById("stage").appendChild(el("div", "no3d", "no 3D replay: " + D.scene_source));
    window.setplanReady = performance.now();
  }
  window.setplanView = {
    seekStep: seekStep, play: start, pause: pause, time: () => t, duration: () => tEnd,
    steps: () => (T ? T.steps.length : 0), currentStep: () => lastStep,
    tcp: (arm, row) => { const a = armsState.find(x => x.spec.name === arm); return a ? armFK(a, row).elements.slice() : null; },
    objectMatrix: name => (objectMeshes[name] ? objectMeshes[name].mesh.matrix.elements.slice() : null),
    highlighted: () => highlighted.map(h => h.mesh.name),
    ghost: () => (ghost && ghost.shown ? { arm: ghost.arm, q: ghost.q, what: ghost.what,
                                          meshes: ghost.meshes.filter(m => m.visible).length,
                                          marker: !!(ghost.marker && ghost.marker.visible) } : null),
    labels: () => labels.map(l => l.object || "arm"),
    cameraPosition: () => camera.position.toArray(),
    resetView: () => { frameScene(); renderNow(); return camera.position.toArray(); },
    project: p => { camera.updateMatrixWorld(); const v = p.clone().project(camera); return [v.x, v.y, v.z]; },
  };
})();
