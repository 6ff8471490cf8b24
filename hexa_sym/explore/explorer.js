/* hexa explore: the page's logic. Data: the JSON block #hexa-data (numbers at full precision, written by
   hexa_sym.explore); robotPoints(q, p): the robot's leg_points, generated from its CasADi expressions. */
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("hexa-data").textContent);
  const M = D.meta, S = D.designs, N = S.X.length, NOBJ = M.objectives.length;
  const COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"];
  const state = { selected: null, compare: [], pose: 0, picks: {}, brushed: null };
  const $ = (id) => document.getElementById(id);
  const num = (v) => (v === null || v === undefined || Number.isNaN(v)) ? "nan" : String(v);
  const short = (v, d) => (v === null || v === undefined) ? "nan" : Number(v).toPrecision(d || 6);
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
  const cfg = { displaylogo: false, responsive: true };

  function designString(i) {
    return M.var_names.map((n, k) => `${n.replace(/_deg$/, "")}=${num(S.X[i][k])}`).join(",");
  }
  function hoverText(i) {
    const lines = M.var_names.map((n, k) => `${n} = ${short(S.X[i][k])}`);
    const objs = M.objectives.map((o, k) => `${M.objective_labels[k]} = ${short(S.objectives[i][k])}`);
    return `design ${i}<br>` + objs.join("<br>") + "<br>" + lines.join("<br>");
  }

  /* ------------------------------------------------------------------ the front */
  const frontDivs = [];
  const INFEASIBLE = S.G.map((g, i) => (g.some((v) => v > 0) ? i : -1)).filter((i) => i >= 0);
  const baseCache = new Map();
  function frontTraces(a, b, c) {
    const key = [a, b, c].join(",");
    if (!baseCache.has(key)) baseCache.set(key, baseTraces(a, b, c));
    // fresh trace objects over the same arrays: Plotly.react sees the changed selection, not new data
    return baseCache.get(key).map((t) => Object.assign({}, t)).concat(markTraces(a, b, c));
  }
  function baseTraces(a, b, c) {
    const traces = [];
    D.fronts.forEach((f, k) => {
      const rows = f.rows;
      const P = rows ? rows.map((i) => S.objectives[i]) : f.F;
      const t = {
        type: c === undefined ? "scattergl" : "scatter3d", mode: "markers", name: f.label,
        x: P.map((r) => r[a]), y: P.map((r) => r[b]),
        marker: { size: c === undefined ? (f.kind === "reference" ? 5 : 8) : 3, color: f.kind === "reference" ? "#777" : COLORS[k % COLORS.length],
                  opacity: f.kind === "reference" ? 0.55 : 0.9 },
        customdata: rows || P.map(() => -1),
        text: rows ? rows.map(hoverText) : P.map((r) => M.objective_labels.map((l, j) => `${l} = ${short(r[j])}`).join("<br>") + "<br>(objectives only)"),
        hovertemplate: `<b>${esc(f.label)}</b><br>%{text}<extra></extra>`,
        unselected: { marker: { opacity: 0.08 } },
      };
      if (c !== undefined) t.z = P.map((r) => r[c]);
      traces.push(t);
    });
    return traces;
  }
  function markTraces(a, b, c) {
    const traces = [];
    const mark = (name, rows, symbol, color, size) => {
      const t = { type: c === undefined ? "scatter" : "scatter3d", mode: "markers", name, showlegend: rows.length > 0,
        x: rows.map((i) => S.objectives[i][a]), y: rows.map((i) => S.objectives[i][b]), customdata: rows,
        text: rows.map(hoverText), hovertemplate: `<b>${name}</b><br>%{text}<extra></extra>`,
        marker: { symbol: c === undefined ? symbol + "-open" : symbol, size, color, line: { color, width: 2.5 } } };
      if (c !== undefined) { t.z = rows.map((i) => S.objectives[i][c]); t.marker.color = color; t.marker.line = undefined; t.marker.size = size / 2; }
      return t;
    };
    traces.push(mark("infeasible (some g > 0)", INFEASIBLE, c === undefined ? "x-thin" : "x", "#c0392b", 12));
    traces.push(mark("compared", state.compare, "square", "#9467bd", 14));
    ["knee", "pseudo-weights", "eps"].forEach((k, j) => {
      const sym = c === undefined ? ["star", "diamond", "triangle-up"][j] : ["diamond", "circle", "square"][j];
      traces.push(mark(`pick: ${k}`, state.picks[k] === undefined ? [] : [state.picks[k]], sym, ["#e67e22", "#16a085", "#8e44ad"][j], 16));
    });
    traces.push(mark("selected", state.selected === null ? [] : [state.selected], "circle", "#000", 20));
    return traces;
  }
  function axisTitle(k) { return M.objective_labels[k]; }
  const views = NOBJ === 2 ? [[0, 1]] : [[0, 1, 2], [0, 1], [0, 2], [1, 2]];
  function drawFront() {
    views.forEach((v, j) => {
      const div = frontDivs[j];
      const layout = { margin: { l: 60, r: 10, t: 10, b: 45 }, hovermode: "closest", legend: { orientation: "h", y: -0.18 },
        uirevision: "front" };
      if (v.length === 3) {
        layout.scene = { xaxis: { title: { text: axisTitle(v[0]) } }, yaxis: { title: { text: axisTitle(v[1]) } }, zaxis: { title: { text: axisTitle(v[2]) } } };
      } else {
        layout.xaxis = { title: { text: axisTitle(v[0]) } }; layout.yaxis = { title: { text: axisTitle(v[1]) } };
        layout.showlegend = j === 0 || NOBJ === 2;
      }
      Plotly.react(div, frontTraces(v[0], v[1], v[2]), layout, cfg);
    });
  }
  function setupFront() {
    const host = $("front");
    if (NOBJ === 2) { frontDivs.push(host); } else {
      host.classList.add("three");
      views.forEach(() => { const d = document.createElement("div"); host.appendChild(d); frontDivs.push(d); });
    }
    drawFront();
    frontDivs.forEach((div) => div.on("plotly_click", (ev) => {
      const p = ev && ev.points && ev.points[0];
      if (p && p.customdata !== undefined && p.customdata >= 0) select(p.customdata);
    }));
  }

  /* ------------------------------------------------------------------ parallel coordinates */
  const pcDims = [];
  function setupParcoords() {
    M.var_names.forEach((n, k) => pcDims.push({ label: n, values: S.X.map((r) => r[k]), range: [M.lower[k], M.upper[k]] }));
    M.objectives.forEach((o, k) => pcDims.push({ label: M.objective_labels[k], values: S.objectives.map((r) => r[k] === null ? 0 : r[k]) }));
    pcDims.push({ label: "min 1/k_J", values: S.min_inv_kJ.map((v) => v === null ? 0 : v) });
    pcDims.push({ label: "min 1/k_M", values: S.min_inv_kM.map((v) => v === null ? 0 : v) });
    const div = $("parcoords");
    Plotly.newPlot(div, [{ type: "parcoords", dimensions: pcDims,
      line: { color: S.objectives.map((r) => r[0] === null ? 0 : r[0]), colorscale: "Viridis", showscale: true,
              colorbar: { title: { text: M.objective_labels[0] }, thickness: 12 } } }],
      { margin: { l: 60, r: 60, t: 40, b: 20 } }, cfg);
    div.on("plotly_restyle", () => {
      const dims = div.data[0].dimensions;
      let mask = null;
      dims.forEach((d, k) => {
        let cr = d.constraintrange;
        if (!cr || !cr.length) return;
        if (!Array.isArray(cr[0])) cr = [cr];
        mask = mask || new Array(N).fill(true);
        for (let i = 0; i < N; i++) {
          const v = pcDims[k].values[i];
          if (!cr.some((r) => v >= r[0] && v <= r[1])) mask[i] = false;
        }
      });
      state.brushed = mask;
      applyBrush();
    });
  }
  function applyBrush() {
    const mask = state.brushed;
    $("brush-count").textContent = mask ? `${mask.filter(Boolean).length} of ${N} designs inside the brushes` : "";
    baseCache.forEach((traces) => D.fronts.forEach((f, k) => {
      if (!f.rows) return;
      traces[k].selectedpoints = mask ? f.rows.map((i, j) => (mask[i] ? j : -1)).filter((j) => j >= 0) : null;
    }));
    drawFront();
  }

  /* ------------------------------------------------------------------ the design panel */
  function params(i) { return S.X[i].map((v, k) => v * M.param_scale[k]).concat(M.param_tail); }
  function row(cells, cls) { return `<tr${cls ? ` class="${cls}"` : ""}>` + cells.join("") + "</tr>"; }
  function cell(key, v) { return `<td class="num" data-key="${esc(key)}" data-value="${num(v)}">${num(v)}</td>`; }
  function bar(frac, cls) {
    const f = Math.max(0, Math.min(1, frac));
    return `<td><div class="bar ${cls || ""}"><span style="left:${(100 * f).toFixed(2)}%"></span></div></td>`;
  }
  function binding(i) {
    let k = 0;
    S.G[i].forEach((g, j) => { if (g > S.G[i][k]) k = j; });
    return k;
  }
  function fillPanel(i) {
    $("panel").classList.remove("empty");
    $("panel-hint").textContent = "";
    const f = D.fronts[S.front[i]];
    $("panel-title").textContent = `Design ${i}` + (f ? ` (${f.label})` : "");
    $("design-string").textContent = `--robot ${M.robot} --design ${designString(i)}`;
    let h = row(["<th>variable</th><th>value</th><th>within bounds</th><th>lower</th><th>upper</th><th>unit</th>"]);
    M.var_names.forEach((n, k) => {
      const x = S.X[i][k], lo = M.lower[k], hi = M.upper[k];
      h += row([`<td>${esc(n)}</td>`, cell(n, x), bar((x - lo) / (hi - lo)), `<td class="num">${num(lo)}</td>`, `<td class="num">${num(hi)}</td>`, `<td>${esc(M.units[k])}</td>`]);
    });
    $("vars").innerHTML = h;
    h = row(["<th>quantity</th><th>value</th><th>floor</th>"]);
    M.objectives.forEach((o, k) => { h += row([`<td>${esc(M.objective_labels[k])}</td>`, cell(o, S.objectives[i][k]), "<td></td>"]); });
    h += row(["<td>min 1/k_J</td>", cell("min_inv_kJ", S.min_inv_kJ[i]), `<td class="num">${num(M.index_floors[0])}</td>`]);
    h += row(["<td>min 1/k_M</td>", cell("min_inv_kM", S.min_inv_kM[i]), `<td class="num">${num(M.index_floors[1])}</td>`]);
    $("objs").innerHTML = h;
    const b = binding(i);
    const gmin = Math.min(...S.G[i].map((g) => Math.max(g, -1)), -1e-9);
    h = row(["<th>constraint</th><th>g</th><th>margin</th><th></th>"]);
    M.constraint_names.forEach((n, k) => {
      const g = S.G[i][k];
      const cls = k === b ? "binding" : (g > 0 ? "violated" : "");
      h += row([`<td>${esc(n)}</td>`, cell("g:" + n, g), bar(1 - Math.max(g, -1) / gmin, "g" + (g > 0 ? " bad" : "")),
        `<td>${k === b ? '<span class="tag">binding</span>' : ""}${g > 0 ? '<span class="tag">violated</span>' : ""}</td>`], cls);
    });
    $("cons").innerHTML = h;
    const t0 = performance.now();
    drawRobot();
    const t1 = performance.now();
    drawMaps(i);
    state.timing = { tables: t0 - tStart, robot: t1 - t0, maps: performance.now() - t1 };
  }
  let tStart = 0;
  function select(i) {
    tStart = performance.now();
    state.selected = i;
    fillPanel(i);
    const t = performance.now();
    drawFront();
    state.timing.front = performance.now() - t;
  }

  /* ---- the robot drawing */
  const poseSlider = $("pose");
  function poseLabel(q) {
    const deg = (r) => (r * 180 / Math.PI).toFixed(2);
    return `x=${q[0].toFixed(4)} y=${q[1].toFixed(4)} z=${q[2].toFixed(4)} m, rx=${deg(q[3])} ry=${deg(q[4])} rz=${deg(q[5])} deg`;
  }
  function mapIndexOf(q) {
    if (Math.abs(q[3]) + Math.abs(q[4]) + Math.abs(q[5]) !== 0) return -1;
    return D.map_poses.findIndex((m) => m[0] === q[0] && m[1] === q[1] && m[2] === q[2]);
  }
  function drawRobot() {
    const i = state.selected;
    if (i === null) return;
    const q = D.poses[state.pose];
    const pts = robotPoints(q, params(i));
    const L = M.n_legs, K = M.chain_points;
    const P = (leg, j) => { const c = leg * K + j; return [pts[3 * c], pts[3 * c + 1], pts[3 * c + 2]]; };
    const traces = [];
    const ring = (j, name, color) => {
      const r = []; for (let l = 0; l <= L; l++) r.push(P(l % L, j));
      traces.push({ type: "scatter3d", mode: "lines+markers", name, x: r.map((p) => p[0]), y: r.map((p) => p[1]), z: r.map((p) => p[2]),
        line: { color, width: 5 }, marker: { size: 3, color }, hoverinfo: "name" });
    };
    ring(0, "base", "#999");
    ring(K - 1, "platform", "#111");
    for (let l = 0; l < L; l++) {
      const c = []; for (let j = 0; j < K; j++) c.push(P(l, j));
      traces.push({ type: "scatter3d", mode: "lines+markers", name: `leg ${l + 1}`, showlegend: false,
        x: c.map((p) => p[0]), y: c.map((p) => p[1]), z: c.map((p) => p[2]),
        line: { color: COLORS[(l + 1) % COLORS.length], width: 7 }, marker: { size: 4, color: "#222" },
        hovertemplate: `leg ${l + 1}<br>(%{x:.4f}, %{y:.4f}, %{z:.4f}) m<extra></extra>` });
    }
    traces.push({ type: "scatter3d", mode: "markers", name: "grid positions", x: D.map_poses.map((m) => m[0]), y: D.map_poses.map((m) => m[1]),
      z: D.map_poses.map((m) => m[2]), marker: { size: 2, color: "#bbb" }, hoverinfo: "skip" });
    traces.push({ type: "scatter3d", mode: "markers", name: "platform centre", x: [q[0]], y: [q[1]], z: [q[2]], marker: { size: 5, color: "#d62728" }, hoverinfo: "name" });
    const ok = Array.from(pts).every(Number.isFinite);
    Plotly.react($("robot3d"), traces, { margin: { l: 0, r: 0, t: 0, b: 0 }, uirevision: "robot", legend: { x: 0, y: 1 },
      scene: { aspectmode: "data", xaxis: { title: { text: "x [m]" } }, yaxis: { title: { text: "y [m]" } }, zaxis: { title: { text: "z [m]" } } } }, cfg);
    const k = mapIndexOf(q);
    let info = `pose ${state.pose + 1}/${D.poses.length}: ${poseLabel(q)}` + (ok ? "" : " (not reached)");
    if (k >= 0) info += `; here 1/k_J = ${num(S.map_inv_kJ[i][k])}, 1/k_M = ${num(S.map_inv_kM[i][k])}`;
    $("pose-info").textContent = info;
  }
  poseSlider.max = String(D.poses.length - 1);
  poseSlider.addEventListener("input", () => { state.pose = Number(poseSlider.value); drawRobot(); });

  /* ---- the maps */
  const uniq = (a) => Array.from(new Set(a)).sort((u, v) => u - v);
  const MX = uniq(D.map_poses.map((m) => m[0])), MY = uniq(D.map_poses.map((m) => m[1])), MZ = uniq(D.map_poses.map((m) => m[2]));
  function drawMaps(i) {
    const traces = [], layout = { margin: { l: 95, r: 10, t: 30, b: 40 }, annotations: [],
      grid: { rows: 2, columns: MZ.length, pattern: "independent" },
      coloraxis: { colorscale: "Viridis", colorbar: { title: { text: "1/k_J" }, y: 0.78, len: 0.45, thickness: 10 } },
      coloraxis2: { colorscale: "Cividis", colorbar: { title: { text: "1/k_M" }, y: 0.22, len: 0.45, thickness: 10 } } };
    [["map_inv_kJ", "1/k_J", "coloraxis"], ["map_inv_kM", "1/k_M", "coloraxis2"]].forEach(([key, label, ca], r) => {
      MZ.forEach((z, c) => {
        const grid = MY.map(() => MX.map(() => null));
        D.map_poses.forEach((m, k) => { if (m[2] === z) grid[MY.indexOf(m[1])][MX.indexOf(m[0])] = S[key][i][k]; });
        const n = r * MZ.length + c + 1, ax = n === 1 ? "" : String(n);
        traces.push({ type: "heatmap", x: MX, y: MY, z: grid, coloraxis: ca, xaxis: "x" + ax, yaxis: "y" + ax,
          hovertemplate: `${label} = %{z}<br>x = %{x} m, y = %{y} m, z = ${z} m<extra></extra>` });
        layout["xaxis" + ax] = { title: { text: r === 1 ? "x [m]" : "" }, constrain: "domain" };
        layout["yaxis" + ax] = { scaleanchor: "x" + ax };
        if (c === 0) layout.annotations.push({ text: `<b>${label}</b>`, xref: "paper", yref: `y${ax} domain`, x: -0.11, y: 0.5, textangle: -90, showarrow: false, font: { size: 12 } });
        if (r === 0) layout.annotations.push({ text: `z = ${z} m`, xref: `x${ax} domain`, yref: `y${ax} domain`, x: 0.5, y: 1.12, showarrow: false, font: { size: 11 } });
      });
    });
    Plotly.react($("maps"), traces, layout, cfg);
  }

  /* ------------------------------------------------------------------ picks */
  const pickSet = () => D.picks[Number($("pick-set").value)];
  function setPick(kind, i) { state.picks[kind] = i; select(i); }
  function pickKnee() { const p = pickSet(); setPick("knee", p.knee); $("knee-info").textContent = `design ${p.knee}; pymoo finds ${p.high_tradeoff.length} high trade-off point(s)`; return p.knee; }
  const NSTEP = Math.round(1 / Math.min(...M.weights.map((w) => w.filter((v) => v > 0)).flat().concat([1])));
  const weightIndex = new Map(M.weights.map((w, k) => [w.slice(0, NOBJ - 1).map((v) => Math.round(v * NSTEP)).join(","), k]));
  function pickPseudo(counts) {
    const k = weightIndex.get(counts.join(","));
    if (k === undefined) return null;
    const i = pickSet().pseudo[k];
    setPick("pseudo-weights", i);
    return i;
  }
  function epsPick(x, a, b) {
    let best = null;
    pickSet().rows.forEach((i) => {
      const o = S.objectives[i];
      if (o[a] === null || o[b] === null || !(o[a] >= x)) return;
      if (best === null || o[b] > S.objectives[best][b] || (o[b] === S.objectives[best][b] && o[a] > S.objectives[best][a])) best = i;
    });
    return best;
  }
  function pickEps(x, a, b) {
    a = a === undefined ? 0 : a; b = b === undefined ? 1 : b;
    const i = epsPick(x, a, b);
    $("eps-info").textContent = i === null ? `no design with ${M.objective_labels[a]} >= ${short(x)}`
      : `best ${M.objective_labels[b]} = ${num(S.objectives[i][b])} with ${M.objective_labels[a]} >= ${short(x)}: design ${i}`;
    if (i !== null) setPick("eps", i);
    return i;
  }
  function setupPicks() {
    if (!D.picks.length) {
      $("picks").innerHTML = '<h2>Picks</h2><div class="hint">No design of the source has finite objectives: nothing to pick.</div>';
      return;
    }
    const sel = $("pick-set");
    D.picks.forEach((p, k) => { const o = document.createElement("option"); o.value = String(k); o.textContent = `${p.label} (${p.rows.length})`; sel.appendChild(o); });
    $("pick-knee").addEventListener("click", pickKnee);
    let h = "";
    for (let k = 0; k < NOBJ - 1; k++) h += `<label>weight of ${M.objective_labels[k]} <input type="range" id="pw-${k}" min="0" max="${NSTEP}" value="${Math.floor(NSTEP / NOBJ)}"></label>`;
    $("pw-controls").innerHTML = "<span>pseudo-weights (pymoo):</span>" + h + '<span id="pw-info" class="hint"></span>';
    const onPw = () => {
      const c = []; for (let k = 0; k < NOBJ - 1; k++) c.push(Number($("pw-" + k).value));
      const rest = NSTEP - c.reduce((u, v) => u + v, 0);
      if (rest < 0) { $("pw-info").textContent = "weights sum above 1"; return; }
      const i = pickPseudo(c);
      const w = c.concat([rest]).map((v) => (v / NSTEP).toFixed(2));
      $("pw-info").textContent = `w = (${w.join(", ")}): design ${i}`;
    };
    for (let k = 0; k < NOBJ - 1; k++) $("pw-" + k).addEventListener("input", onPw);
    $("eps-controls").innerHTML = `<span>&epsilon; query: best ${M.objective_labels[1]} with ${M.objective_labels[0]} &ge; x</span>` +
      '<input type="range" id="eps" min="0" max="1000" value="500"><span id="eps-info" class="hint"></span>';
    $("eps").addEventListener("input", () => {
      const rows = pickSet().rows.map((i) => S.objectives[i][0]).filter((v) => v !== null);
      const lo = Math.min(...rows), hi = Math.max(...rows);
      pickEps(lo + (hi - lo) * Number($("eps").value) / 1000);
    });
  }

  /* ------------------------------------------------------------------ compare and download */
  function drawCompare() {
    const c = state.compare;
    $("compare-hint").textContent = c.length ? (c.length < 2 ? "Add one more design to compare." : "") : "Add designs from the panel.";
    if (!c.length) { $("compare-body").innerHTML = ""; return; }
    let h = row(["<th></th>"].concat(c.map((i) => `<th>design ${i} <button data-remove="${i}">remove</button></th>`)));
    M.var_names.forEach((n, k) => { h += row([`<td>${esc(n)}</td>`].concat(c.map((i) => cell(n, S.X[i][k])))); });
    M.objectives.forEach((o, k) => { h += row([`<td>${esc(M.objective_labels[k])}</td>`].concat(c.map((i) => cell(o, S.objectives[i][k])))); });
    h += row(["<td>min 1/k_J</td>"].concat(c.map((i) => cell("min_inv_kJ", S.min_inv_kJ[i]))));
    h += row(["<td>min 1/k_M</td>"].concat(c.map((i) => cell("min_inv_kM", S.min_inv_kM[i]))));
    M.constraint_names.forEach((n, k) => { h += row([`<td>g ${esc(n)}</td>`].concat(c.map((i) => cell("g:" + n, S.G[i][k])))); });
    h += row(["<td>binding</td>"].concat(c.map((i) => `<td>${esc(M.constraint_names[binding(i)])}</td>`)));
    $("compare-body").innerHTML = `<table id="compare-table">${h}</table>`;
    $("compare-body").querySelectorAll("button[data-remove]").forEach((btn) => btn.addEventListener("click", () => {
      state.compare = state.compare.filter((j) => j !== Number(btn.dataset.remove)); drawCompare(); drawFront();
    }));
  }
  function addCompare() {
    const i = state.selected;
    if (i === null || state.compare.includes(i)) return;
    if (state.compare.length >= 4) state.compare.shift();
    state.compare.push(i);
    drawCompare(); drawFront();
  }
  function designJSON(i) {
    const design = {}; M.var_names.forEach((n, k) => { design[n] = S.X[i][k]; });
    const g = {}; M.constraint_names.forEach((n, k) => { g[n] = S.G[i][k]; });
    const obj = {}; M.objectives.forEach((o, k) => { obj[o] = S.objectives[i][k]; });
    return { robot: M.robot, problem: M.problem, grid: M.grid, design, design_string: designString(i),
      objectives: obj, min_inv_kJ: S.min_inv_kJ[i], min_inv_kM: S.min_inv_kM[i], constraints: g,
      binding: M.constraint_names[binding(i)], hexa_sym: M.version };
  }
  function download(name, text, type) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], { type }));
    a.download = name; document.body.appendChild(a); a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }
  $("add-compare").addEventListener("click", addCompare);
  $("download-json").addEventListener("click", () => {
    if (state.selected !== null) download(`${M.problem}-design-${state.selected}.json`, JSON.stringify(designJSON(state.selected), null, 2), "application/json");
  });
  let mjcfTexts = null;
  async function mjcfOf(i) {          // the packed texts are inflated once, on the first download
    if (!D.mjcf_z) return null;
    if (mjcfTexts === null) {
      const bin = Uint8Array.from(atob(D.mjcf_z), (ch) => ch.charCodeAt(0));
      const stream = new Blob([bin]).stream().pipeThrough(new DecompressionStream("deflate"));
      mjcfTexts = (await new Response(stream).text()).split("\u0000");
    }
    return mjcfTexts[i] || null;
  }
  $("download-mjcf").addEventListener("click", async () => {
    const i = state.selected;
    if (i === null) return;
    const text = await mjcfOf(i);
    if (text) download(`${M.problem}-design-${i}.xml`, text, "application/xml");
    else if (!D.mjcf_z) $("design-string").textContent = "this page holds no MJCF (written with --no-mjcf, or the robot has no MuJoCo export)";
    else $("design-string").textContent = `no MJCF for this design at the workspace centre; try hexa export --robot ${M.robot} --design ${designString(i)} --pose ... --out design.xml`;
  });
  $("download-mjcf").title = D.mjcf_z ? "MuJoCo model at the workspace centre (hexa_sym.mjcf)" : "written without MJCF; use hexa export";

  /* ------------------------------------------------------------------ start */
  $("meta").textContent = `${M.description} | problem ${M.problem}, robot ${M.robot}, grid ${M.grid} (${M.n_poses} poses) | ${N} designs | hexa_sym ${M.version}`;
  setupFront();
  setupParcoords();
  setupPicks();
  window.hexaExplorer = { data: D, state, select, mjcfOf, pickKnee, pickPseudo, pickEps, epsPick, addCompare, designJSON, params,
    points: (q, i) => Array.from(robotPoints(q, params(i))), ready: true, readyAt: performance.now() };
})();
