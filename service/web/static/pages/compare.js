// Compare two or more jumps and simulations, synchronised on take-off across capture rates: the
// jumps' frames and the simulations' figures side by side at the same time from take-off, every
// item's stick-figure ghost in one picture (each aligned on its take-off CoM; GET /compare's curves
// carry the points), every item's overlaid curves and a table of differences to the first
// (GET /compare?jumps=…&simulations=…).
import uPlot from "uplot";
import { useCallback, useEffect, useMemo, useRef, useState } from "preact/hooks";
import { html, fmt } from "../lib/html.js";
import { get } from "../lib/api.js";
import { FrameSource } from "../lib/frames.js";
import { Viewer } from "../lib/viewer.js";
import { Chart, colour } from "../lib/chart.js";
import { drawOverlay, markerFrames } from "../lib/overlay.js";
import { loadModels } from "./jump.js";
import { trend } from "./whatif.js";
import { compareHref } from "../lib/links.js";
import { MetricName, changeWords, listWords, metricLabel } from "../lib/metrics.js";

function Picker() {
  const [jumps, setJumps] = useState([]);
  const [sims, setSims] = useState([]);
  const [athletes, setAthletes] = useState({});
  const [chosen, setChosen] = useState([]);
  const [chosenSims, setChosenSims] = useState([]);
  useEffect(() => {
    get("/jumps?limit=500").then((r) => setJumps(r.items));
    get("/simulations?limit=200").then((r) => setSims(r.items.filter((x) => x.status === "succeeded")));
    get("/athletes?limit=500").then((r) => setAthletes(Object.fromEntries(r.items.map((a) => [a.id, a]))));
  }, []);
  const toggle = (list, set, id) => set(list.includes(id) ? list.filter((x) => x !== id) : [...list, id]);
  const n = chosen.length + chosenSims.length;
  const who = (id) => (athletes[id] ? athletes[id].name : "");
  return html`<section class="card"><h3>Choose two or more jumps or simulations</h3>
    <table class="list"><tbody>${jumps.map((j) => html`<tr><td><input type="checkbox" aria-label=${`compare jump ${j.id}`} checked=${chosen.includes(j.id)} onChange=${() => toggle(chosen, setChosen, j.id)} /></td>
      <td>jump #${j.id}</td><td>${who(j.athlete_id)}</td><td>${j.jump_type.replace("_", " ")}</td><td>${j.recorded_on || ""}</td></tr>`)}
      ${sims.map((x) => html`<tr><td><input type="checkbox" aria-label=${`compare simulation ${x.id}`} checked=${chosenSims.includes(x.id)} onChange=${() => toggle(chosenSims, setChosenSims, x.id)} /></td>
      <td>simulation #${x.id}</td><td>${who(x.athlete_id)}</td><td>${x.jump_id ? `from jump #${x.jump_id}` : `template ${x.request.template || ""}`}</td>
      <td>${Object.entries(x.request.variations || {}).map(([k, v]) => `${k} ${JSON.stringify(v)}`).join(", ")}</td></tr>`)}</tbody></table>
    <a class=${"button" + (n < 2 ? " disabled" : "")} href=${n >= 2 ? compareHref(chosen, chosenSims) : undefined}>Compare</a>
  </section>`;
}

// The sample of a take-off-aligned curve nearest tRel (s from take-off), or -1 outside it.
function curveSample(curve, tRel) {
  const t = curve.t;
  let best = -1, gap = Infinity;
  for (let i = 0; i < t.length; i++) if (t[i] !== null && Math.abs(t[i] - tRel) < gap) { gap = Math.abs(t[i] - tRel); best = i; }
  const step = t.length > 1 ? Math.abs(t[t.length - 1] - t[0]) / (t.length - 1) : 0;
  return gap <= step ? best : -1;
}

// One item's stick figure at tRel on a canvas: its points (m, x from the take-off CoM) scaled to px
// about (ox, oy); false where the item has no sample at tRel.
function drawFigure(ctx, curve, lines, tRel, { scale, ox, oy }) {
  const k = curve && curve.points ? curveSample(curve, tRel) : -1;
  if (k < 0) return false;
  const P = (name) => {
    const p = curve.points[name], x = p && p.x[k], y = p && p.y[k];
    return x === null || x === undefined || y === null || y === undefined ? null : [ox + x * scale, oy - y * scale];
  };
  lines.forEach(([p, q]) => {
    const a = P(p), b = P(q);
    if (a && b) { ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke(); }
  });
  return true;
}

// Every item's stick figure in one picture at the same time from take-off, each aligned on its own
// take-off CoM: the filmed jumps' from their analysis points, the planar simulations' from their segment
// angles, the 3-D skater's projected onto the side view's x-y plane (the curve's projection says so).
function Ghosts({ curves, labels, tRel, linesOf }) {
  const ref = useRef(null);
  useEffect(() => {
    const c = ref.current;
    if (!c) return;
    const ctx = c.getContext("2d");
    ctx.fillStyle = "#f8f9fa"; ctx.fillRect(0, 0, c.width, c.height);
    const frame = { scale: 90, ox: c.width * 0.45, oy: c.height - 20 };
    ctx.strokeStyle = "#adb5bd"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(0, frame.oy); ctx.lineTo(c.width, frame.oy); ctx.stroke();
    ctx.fillStyle = "#868e96"; ctx.font = "12px system-ui, sans-serif";
    ctx.fillText(`${(tRel * 1000).toFixed(0)} ms from take-off · each aligned on its own take-off CoM`, 8, 16);
    const drawn = [];
    curves.forEach((curve, i) => {
      ctx.strokeStyle = colour(i); ctx.lineWidth = i === 0 ? 4 : 3; ctx.globalAlpha = i === 0 ? 1 : 0.75; ctx.lineCap = "round";
      const shown = drawFigure(ctx, curve, linesOf(i), tRel, frame);
      ctx.globalAlpha = 1;
      ctx.fillStyle = colour(i);
      ctx.fillText(`${labels[i]}${shown ? "" : curve && curve.points ? " (not at this time)" : " (no figure)"}`, 8, 34 + 16 * i);
      if (shown) drawn.push(i);
    });
    c.dataset.drawn = drawn.join(",");
  }, [curves, tRel]);
  return html`<canvas ref=${ref} width="640" height="300" class="ghosts" aria-label="stick-figure ghosts" data-testid="ghosts"></canvas>`;
}

// A simulation beside the films: its stick figure alone at the same time from take-off (it has no film).
function SimFigure({ curve, label, lines, tRel, i }) {
  const ref = useRef(null);
  useEffect(() => {
    const c = ref.current;
    if (!c) return;
    const ctx = c.getContext("2d");
    ctx.fillStyle = "#f8f9fa"; ctx.fillRect(0, 0, c.width, c.height);
    const frame = { scale: 110, ox: c.width * 0.5, oy: c.height - 24 };
    ctx.strokeStyle = "#adb5bd"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(0, frame.oy); ctx.lineTo(c.width, frame.oy); ctx.stroke();
    ctx.strokeStyle = colour(i); ctx.lineWidth = 4; ctx.lineCap = "round";
    const shown = drawFigure(ctx, curve, lines, tRel, frame);
    ctx.fillStyle = "#868e96"; ctx.font = "12px system-ui, sans-serif";
    const how = curve && curve.projection ? "simulated in 3-D: seen from the side (x-y plane, z dropped)" : "simulated: drawn from its segment angles";
    ctx.fillText(shown ? how : "the simulation has no sample at this time", 8, 16);
    c.dataset.shown = String(shown);
  }, [curve, tRel]);
  return html`<div class="compare-sim"><div class="who" style=${`border-color:${colour(i)}`}>${label} · simulated</div>
    <canvas ref=${ref} width="480" height="300" aria-label=${`simulation figure ${label}`}></canvas></div>`;
}

function joined(curves, key, joint) {
  const tables = curves.map((c) => [c.t, joint ? (c.joint_angles_deg[joint] || c.t.map(() => null)) : c[key]]);
  const data = uPlot.join(tables.map(([t, v]) => {
    const pairs = t.map((x, i) => [x, v[i]]).filter(([x]) => x !== null).sort((a, b) => a[0] - b[0]);
    return [pairs.map((p) => p[0]), pairs.map((p) => p[1])];
  }));
  return { x: data[0], values: data.slice(1) };
}

const counted = (n, what) => (n ? `${n} ${what}${n === 1 ? "" : "s"}` : "");
const idsOf = (query, name) => (query.get(name) || "").split(",").filter(Boolean).map(Number);

export function ComparePage({ query }) {
  const ids = idsOf(query, "jumps"), simIds = idsOf(query, "sims");
  const [result, setResult] = useState(null);
  const [items, setItems] = useState([]);
  const [error, setError] = useState(null);
  const [tRel, setTRel] = useState(0);
  const [joint, setJoint] = useState("knee");
  const [models, setModels] = useState(null);
  useEffect(() => {
    if (ids.length + simIds.length < 2) return;
    // answers to an earlier comparison that come in after this one was asked for are dropped: the
    // films of the jumps compared before (two, say) must not replace this comparison's (one)
    let current = true;
    const keep = (set) => (value) => { if (current) set(value); };
    setResult(null); setError(null); setItems([]);
    loadModels().then(setModels);
    const q = [ids.length ? `jumps=${ids.join(",")}` : "", simIds.length ? `simulations=${simIds.join(",")}` : ""];
    get(`/compare?${q.filter(Boolean).join("&")}`).then(keep(setResult)).catch(keep(setError));
    Promise.all(ids.map(async (id) => {
      const [jump, markers, analysis] = await Promise.all([get(`/jumps/${id}`), get(`/jumps/${id}/markers`), get(`/jumps/${id}/analysis`)]);
      const data = markerFrames(markers, jump.clip.frames);
      const takeoff = analysis.metrics.takeoff_time_s;
      return { id, jump, data, analysis, takeoff, source: new FrameSource(id, jump.clip, Math.min(jump.clip.width, 480)) };
    })).then(keep(setItems)).catch(keep(setError));
    return () => { current = false; };
  }, [query.get("jumps"), query.get("sims")]);
  const curves = result ? result.curves.filter(Boolean) : [];
  const com = useMemo(() => (curves.length ? joined(curves, "com_y") : null), [result]);
  const angle = useMemo(() => (curves.length ? joined(curves, null, joint) : null), [result, joint]);
  if (ids.length + simIds.length < 2) return html`<main class="page"><h2>Compare</h2><${Picker} /></main>`;
  if (error) return html`<main class="page"><h2>Compare</h2><p class="form-error">${error.message}</p><${Picker} /></main>`;
  if (!result || !models || items.length < ids.length) return html`<main class="page"><h2>Compare</h2><p>Loading…</p></main>`;
  // the server lists the jumps first, then the simulations, each in the order asked
  const shortLabels = result.items.map((it) => (it.kind === "jump" ? `#${it.id}` : `sim #${it.id}`));
  // a simulation's label says what it is a what-if of (the server's reads "simulation 2 (jump 1)")
  const labels = result.items.map((it, i) => (it.kind === "jump" ? `${shortLabels[i]} ${it.label}`
    : `${shortLabels[i]} (${it.jump_id ? `what-if of jump #${it.jump_id}` : it.label.replace(/^simulation \d+ \((.*)\)$/, "$1")})`));
  const curveLabels = result.curves.map((c, i) => (c ? labels[i] : null)).filter(Boolean);
  items.forEach((it, i) => { it.label = labels[i]; });
  const modelOf = (name) => models.models.find((m) => m.name === name) || models.models[0];
  const model = modelOf(result.items[0].model);
  // the 3-D skater's stick figure joins its own points (GET /models' skater3d lines), seen from the side
  const linesOf = (i) => (result.items[i].model === "skater3d" ? models.skater3d.lines : modelOf(result.items[i].model).lines);
  const span = (c) => { const t = c.t.filter((x) => x !== null); return [Math.min(...t), Math.max(...t)]; };
  // the slider covers the times every item has: a film from its first to its last frame, a simulation its record
  const spans = result.items.map((it, i) => (it.kind === "jump" && items[i] ? [-items[i].takeoff, items[i].data.frames / items[i].data.fps - items[i].takeoff]
    : result.curves[i] ? span(result.curves[i]) : null)).filter(Boolean);
  const lo = Math.max(...spans.map((r) => r[0])), hi = Math.min(...spans.map((r) => r[1]));
  const simulated = result.items.map((it, i) => [it, i]).filter(([it]) => it.kind === "simulation");
  const joints = curves.length ? Object.keys(curves[0].joint_angles_deg) : [];
  return html`<main class="page compare">
    <h2>Compare ${[counted(ids.length, "jump"), counted(simIds.length, "simulation")].filter(Boolean).join(" and ")} <small>${result.alignment}</small></h2>
    <section class="card">
      <label class="inline">Time from take-off <input type="range" name="t_rel" min=${lo} max=${hi} step="0.001" value=${tRel}
        onInput=${(e) => setTRel(Number(e.target.value))} aria-label="time from take-off" /> <b data-testid="t-rel">${(tRel * 1000).toFixed(0)} ms</b></label>
      <div class="side-by-side">${items.map((it, i) => html`<${CompareFrame} key=${it.id} item=${it} tRel=${tRel} model=${model} i=${i} />`)}
        ${simulated.map(([it, i]) => html`<${SimFigure} key=${`sim${it.id}`} curve=${result.curves[i]} label=${labels[i]} lines=${linesOf(i)} tRel=${tRel} i=${i} />`)}</div>
      <${Ghosts} curves=${result.curves} labels=${labels} tRel=${tRel} linesOf=${linesOf} />
      ${simulated.length ? html`<p class="hint" data-testid="compare-sims">${simulated.map(([it]) => (it.jump_id ? html`<a href=${`#/jumps/${it.jump_id}/whatif`}>sim #${it.id}</a> ` : `sim #${it.id} `))}
        ${simulated.length === 1 ? "has" : "have"} no film: ${simulated.length === 1 ? "its figure is" : "their figures are"} drawn from the simulation, at the same time from take-off as the films.${" "}
        ${simulated.filter(([, i]) => result.curves[i] && result.curves[i].projection).map(([it, i]) => html`<span data-testid="projection">Sim #${it.id} is three-dimensional: ${result.curves[i].projection}. </span>`)}</p>` : null}
    </section>
    <section class="card"><h3>Curves (aligned on take-off)</h3>
      <div class="charts">
        ${com ? html`<${Chart} title="CoM height" unit="m" x=${com.x} series=${curveLabels.map((l, i) => ({ label: l, values: com.values[i] }))}
          t=${tRel} onSeek=${setTRel} sync="compare" xLabel="t from take-off (s)" />` : null}
        ${angle ? html`<div><label>Joint <select value=${joint} onChange=${(e) => setJoint(e.target.value)}>${joints.map((j) => html`<option>${j}</option>`)}</select></label>
          <${Chart} title=${`${joint} angle`} unit="°" x=${angle.x} series=${curveLabels.map((l, i) => ({ label: l, values: angle.values[i] }))}
          t=${tRel} onSeek=${setTRel} sync="compare" xLabel="t from take-off (s)" /></div>` : null}
      </div>
    </section>
    <${Differences} table=${result.table} labels=${labels} shortLabels=${shortLabels} warnings=${result.warnings} />
  </main>`;
}

// The take-off figures a coach reads first, in this order: [metric name or prefix, more is better]; a
// prefix ending in "." stands for one row per joint (…_nm_per_kg.knee, …). Only the rows where more
// is plainly better colour their differences: a higher load is not "better".
const COACH_METRICS = [
  ["takeoff_velocity_x_m_s", true], ["takeoff_velocity_y_m_s", true], ["takeoff_angle_deg"], ["contact_time_s"],
  ["official_distance_m", true], ["takeoff_peak_ground_reaction_bw"], ["landing_peak_ground_reaction_bw"],
  ["takeoff_peak_joint_moment_nm_per_kg."],
];

// The table's rows split: the coach's metrics first (with their labels), then every other metric.
function splitRows(names) {
  const key = [];
  for (const [metric, better = false] of COACH_METRICS) {
    const rows = metric.endsWith(".") ? names.filter((n) => n.startsWith(metric)) : names.filter((n) => n === metric);
    rows.forEach((name) => key.push({ name, digits: metricLabel(name).digits, better }));
  }
  const taken = new Set(key.map((r) => r.name));
  return { key, more: names.filter((n) => !taken.has(n)).map((name) => ({ name, digits: metricLabel(name).digits })) };
}

function DiffTable({ rows, table, labels, shortLabels, testid }) {
  const index = new Map(table.names.map((n, r) => [n, r]));
  const cell = (v, digits, cls = "") => html`<td class=${"num " + cls}>${typeof v === "number" ? fmt(v, digits) : "–"}</td>`;
  return html`<table class="list diff" data-testid=${testid}><thead><tr><th>Metric</th>${labels.map((l) => html`<th>${l}</th>`)}
      ${shortLabels.slice(1).map((l) => html`<th>Δ ${l}</th>`)}</tr></thead>
    <tbody>${rows.map(({ name, digits, better }) => {
      const r = index.get(name);
      return html`<tr data-metric=${name}><td><${MetricName} name=${name} /></td>
        ${table.values[r].map((v) => cell(v, digits))}
        ${table.differences[r].slice(1).map((d) => cell(d, digits, better && typeof d === "number" ? trend(d, digits) : ""))}</tr>`;
    })}</tbody></table>`;
}

const simList = (ids) => listWords(ids.map((id) => `sim #${id}`));
const its = (ids) => (ids.length === 1 ? "its" : "their");

// GET /compare's warnings, as the pages show warnings; timing_matched_again in words from its details
// (its message on hover): whose activation timing a search matched again, whose kept the baseline's,
// and what each search alone gained on its unvaried baseline (part of the differences between them).
function CompareWarnings({ warnings }) {
  return (warnings || []).map((w) => {
    if (w.code !== "timing_matched_again") return html`<p class="warning" data-code=${w.code}>${w.message}</p>`;
    const { matched_again: again, timing_kept: kept, search_gain: gains } = w.details;
    const gained = again.map((id) => [id, Object.entries(gains[id] || {}).map(([name, d]) => changeWords(name, d))]).filter(([, g]) => g.length);
    return html`<p class="warning" data-code=${w.code} title=${w.message}>S${simList(again).slice(1)} had ${its(again)} activation timing matched
      again by a search after the change, ${simList(kept)} kept ${its(kept)} baseline's: part of the differences between them is the search's.
      ${gained.map(([id, g]) => html` <span data-sim=${id}>On the unvaried baseline, sim #${id}'s search alone gained ${listWords(g)}.</span>`)}</p>`;
  });
}

function Differences({ table, labels, shortLabels, warnings }) {
  const { key, more } = useMemo(() => splitRows(table.names), [table]);
  return html`<section class="card"><h3>Differences to the first <small>take-off figures; the other ${more.length} metrics below</small></h3>
    <${CompareWarnings} warnings=${warnings} />
    <${DiffTable} rows=${key} table=${table} labels=${labels} shortLabels=${shortLabels} testid="compare-table" />
    <details class="more-metrics" data-testid="more-metrics"><summary>More metrics (${more.length})</summary>
      <${DiffTable} rows=${more} table=${table} labels=${labels} shortLabels=${shortLabels} testid="compare-more" />
    </details>
  </section>`;
}

function CompareFrame({ item, tRel, model, i }) {
  const n = Math.max(0, Math.min(item.data.frames - 1, Math.round((tRel + item.takeoff) * item.data.fps)));
  const draw = useCallback((ctx, s, f) => drawOverlay(ctx, s, f, item.data, { layers: { stick: true, names: false }, model }), [item]);
  return html`<div class="compare-frame"><div class="who" style=${`border-color:${colour(i)}`}>${item.label} · ${item.data.fps} Hz</div>
    <${Viewer} source=${item.source} frame=${n} setFrame=${() => {}} fps=${item.data.fps} draw=${draw} compact=${true} label=${`jump ${item.id}`} /></div>`;
}
