// What-if: sliders per variation (ranges, neutral values and units from the API), the simulated
// variant over the baseline's ghost with the metric deltas, and a sweep builder with its chart and
// best row.
import { useEffect, useMemo, useState } from "preact/hooks";
import { html, FieldError, FormError, fmt } from "../lib/html.js";
import { MetricName, changeWords, listWords, metricLabel } from "../lib/metrics.js";
import { API, get, post, watchJob } from "../lib/api.js";
import { Progress, jobProgress } from "../lib/progress.js";
import { Chart } from "../lib/chart.js";
import { SkaterSection } from "./skater.js";
import { compareHref } from "../lib/links.js";
import { CheckLine, HighLoads, LOAD_WARNINGS } from "./review.js";

const DELTA_METRICS = ["jump_height_m", "flight_time_s", "horizontal_distance_m", "official_distance_m", "takeoff_velocity_x_m_s",
  "takeoff_velocity_y_m_s", "takeoff_angle_deg", "takeoff_peak_ground_reaction_bw", "landing_peak_ground_reaction_bw", "revolutions"];

// "up", "down" or "" for a difference as shown to `digits` decimals.
export function trend(d, digits) {
  const shown = Number(fmt(d, digits));
  return shown > 0 ? "up" : shown < 0 ? "down" : "";
}

// A variation's unit as a coach reads it: "×" is a factor on the baseline's own value.
function unitWords(unit) {
  return unit === "×" ? "× baseline" : unit;
}

// An objective (a metric's API name) in words with its unit: "horizontal distance (m)".
function objectiveWords(name) {
  const { label, unit } = metricLabel(name);
  return unit ? `${label} (${unit})` : label;
}

// A variation's readable name with its unit ("Approach speed (× baseline)"), and a keyed entry's joint.
export function variationLabel(v, key) {
  const name = key ? `${v.label || v.name}: ${key}` : (v.label || v.name);
  return v.unit ? `${name} (${unitWords(v.unit)})` : name;
}

// The readable label over the API name (small, for the analyst), the meaning as the tooltip.
export function VariationName({ v, label }) {
  return html`<span class="name" title=${v.meaning}>${label}<code class="raw">${v.id || v.name}</code></span>`;
}

function Slider({ id, label, low, high, neutral, unit, value, onChange, ...rest }) {
  const step = (high - low) / 100;
  const v = value === undefined ? (neutral ?? low) : value;
  const changed = value !== undefined && value !== neutral;
  const off = value === undefined && (neutral === null || neutral === undefined);
  return html`<label class=${"slider" + (changed ? " changed" : "")}>
    <${VariationName} v=${{ ...rest, id }} label=${label} />
    <input type="range" name=${id} min=${low} max=${high} step=${step} value=${v} aria-label=${id}
      onInput=${(e) => onChange(Number(e.target.value))} />
    <span class="val">${off ? "off" : `${fmt(v, 2)} ${unit}`}</span>
    <span class="range">${fmt(low, 2)}…${fmt(high, 2)}${neutral !== null && neutral !== undefined ? `, neutral ${fmt(neutral, 2)}` : ""}</span>
    ${changed ? html`<button class="link" onClick=${(e) => { e.preventDefault(); onChange(undefined); }}>reset</button>` : null}
  </label>`;
}

// {name: value} or {name: {key: value}} for the request, leaving out untouched entries.
function requestVariations(values) {
  const out = {};
  for (const [id, v] of Object.entries(values)) {
    if (v === undefined) continue;
    const [name, key] = id.split(".");
    if (key) out[name] = { ...(out[name] || {}), [key]: v };
    else out[name] = v;
  }
  return out;
}

// The variant's peak loads against the published ranges (the result's load_checks, as an analysis has
// them): the high ones flagged with the figure, the range and the source; the others for scale.
export function SimulatedLoads({ checks: all, threeD = false }) {
  const checks = (all || []).filter((c) => c.comparable);
  const ranged = checks.filter((c) => c.kind !== "strength" && !c.reference);
  const strength = checks.filter((c) => c.kind === "strength");
  const byFlag = [...checks].sort((a, b) => b.flagged - a.flagged);
  return html`<div class="loads sim-loads" data-testid="sim-loads"><h4>Peak loads against published ranges and the athlete's strength <small>(hover for the source)</small></h4>
    <${HighLoads} checks=${checks} />
    ${byFlag.length ? html`<div>${byFlag.map((c) => html`<${CheckLine} c=${c} named=${true} />`)}</div>` : null}
    <p class="hint">${ranged.length ? "Flagged “high” above a published range of this jump's own movement; only ranges of this movement are shown. "
      : "No published range of this jump's own movement was found for these loads. "}
      ${strength.length ? "The take-off joint moments are held against the most the athlete's muscles of that joint can produce (the strongest strength table, × the variant's thrust); above it, “high”. "
      : threeD ? "The joint moments are not held against the athlete's strength here (the 3-D skater's moments have three axes, the strength tables one). "
      : "No joint moment is held against the athlete's strength here. "}
      No published range was found for the joints' net forces (BW): they are not flagged.</p></div>`;
}

// What the deltas are against, in one sentence (the result's compared_with): the unvaried baseline as
// it is, or the baseline matched again by the variant's own search, with what that search alone gained
// on the unvaried baseline (search_gain), which the deltas leave out. Nothing for an older result.
export function ComparedWith({ what }) {
  if (!what) return null;
  if (what.baseline !== "matched again") {
    return html`<p class="hint" data-testid="compared-with" data-baseline=${what.baseline}>The deltas are against ${what.description}.</p>`;
  }
  const gains = Object.entries(what.search_gain || {}).map(([name, d]) => changeWords(name, d));
  return html`<p class="hint" data-testid="compared-with" data-baseline=${what.baseline} title=${what.description}>The deltas are against
    the baseline with its activation timing matched again by the same search as the variant's (${what.evaluations} simulations)${gains.length
    ? `: the search alone gained ${listWords(gains)} on the unvaried baseline, and the deltas leave that out` : ""}.</p>`;
}

function SimulationResult({ sim }) {
  const r = sim.result || {};
  const base = r.baseline_metrics || sim.baseline_metrics || {};
  const metrics = r.metrics || sim.metrics || {};
  const [pictures, setPictures] = useState(sim.pictures);
  useEffect(() => {
    if (pictures !== "pending") return undefined;
    const timer = setInterval(async () => { const s = await get(`/simulations/${sim.id}`); if (s.pictures !== "pending") setPictures(s.pictures); }, 1000);
    return () => clearInterval(timer);
  }, [pictures]);
  const loads = r.joint_loads;
  return html`<div class="sim-result" data-testid="sim-result">
    <table class="list deltas"><thead><tr><th>Metric</th><th>Baseline</th><th>Variant</th><th>Δ</th></tr></thead>
      <tbody>${DELTA_METRICS.filter((k) => typeof metrics[k] === "number").map((k) => html`<tr data-metric=${k}><td><${MetricName} name=${k} /></td>
        <td class="num">${fmt(base[k], 3)}</td><td class="num">${fmt(metrics[k], 3)}</td>
        <td class=${"num " + trend(metrics[k] - base[k], 3)}>${fmt(metrics[k] - base[k], 3)}</td></tr>`)}</tbody></table>
    <${ComparedWith} what=${r.compared_with} />
    ${r.load_checks ? html`<${SimulatedLoads} checks=${r.load_checks} />` : null}
    ${loads && loads.flagged && loads.flagged.length ? html`<p class="warning">Peak joint force more than ${Math.round(loads.threshold * 100)} % above the baseline at: ${loads.flagged.join(", ")}.</p>` : null}
    ${(sim.warnings || []).filter((w) => !LOAD_WARNINGS.includes(w.code)).map((w) => html`<p class="warning" data-code=${w.code}>${w.message}</p>`)}
    ${sim.jump_id ? html`<p><a class="button" href=${compareHref([sim.jump_id], [sim.id])}>Compare with the filmed jump</a></p>` : null}
    ${pictures === "ready" ? html`<figure><video src=${`${API}/simulations/${sim.id}/animation?format=video`} controls loop autoplay muted playsinline class="animation"></video>
      <figcaption>The variant (solid) over the baseline's ghost (grey), slowed down.</figcaption></figure>`
      : html`<p class="hint">The animation is ${pictures === "pending" ? "being drawn…" : "not available"}.</p>`}
  </div>`;
}

// The words a sweep row's warning badge shows (its message on hover).
const ROW_WARNING_WORDS = { landing_not_feet_first: "not feet first", beyond_human_range: "beyond human range" };

// A sweep row's warnings (sim.whatif.sweep.row_warnings) as badges, each its message on hover.
export function RowWarnings({ warnings }) {
  return (warnings || []).map((w) => html`<span class="badge high" data-code=${w.code} title=${w.message}>${ROW_WARNING_WORDS[w.code] || w.code}</span> `);
}

// What the sweep's best row passed over, or that every row carries a warning (sim.whatif.sweep.best_rows).
function sweepBestCaveat(best) {
  if (best.warnings && best.warnings.length) return " Every row that scores carries a warning, this one too: read it with care.";
  if (best.passed_over) return ` ${best.passed_over} row(s) that scored higher carry warnings and were passed over.`;
  return "";
}

function SweepBuilder({ jump, athlete, model, duration, options, variations }) {
  const [param, setParam] = useState(options[0] ? options[0].id : "");
  const [from, setFrom] = useState("");
  const [to, setTo] = useState("");
  const [steps, setSteps] = useState("5");
  const [objective, setObjective] = useState("jump_height_m");
  const [job, setJob] = useState(null);
  const [sim, setSim] = useState(null);
  const [error, setError] = useState(null);
  const opt = options.find((o) => o.id === param);
  useEffect(() => { if (opt) { setFrom(String(opt.low)); setTo(String(opt.high)); } }, [param]);
  async function run() {
    setError(null); setSim(null);
    const n = Math.max(2, Math.min(25, Number(steps)));
    const values = Array.from({ length: n }, (_, i) => Math.round((Number(from) + ((Number(to) - Number(from)) * i) / (n - 1)) * 1e4) / 1e4);
    try {
      const r = await post("/simulations", { model, athlete_id: athlete.id, from_jump: { jump_id: jump.id }, duration_s: duration,
        sweep: { grid: { [param]: values }, objective } });
      setJob(r.job);
      await watchJob(r.job.id, setJob);
      setSim(await get(`/simulations/${r.id}`));
    } catch (err) { if (!(err.details && err.details.job)) setError(err); }
  }
  const rows = (sim && sim.result && sim.result.rows) || [];
  const value = (row) => { const [n, k] = param.split("."); const v = row.variations[n]; return k ? v && v[k] : v; };
  const chosen = options.find((o) => o.id === param);
  const paramLabel = chosen ? variationLabel(chosen, chosen.key) : param;
  const objectiveLabel = objectiveWords(objective);
  const x = rows.map(value);
  const series = useMemo(() => [{ label: objectiveWords(objective), values: rows.map((r) => (r.metrics ? r.metrics[objective] : null)) }], [sim]);
  const best = sim && sim.result && sim.result.best ? rows[sim.result.best.index] : null;
  return html`<section class="card sweep"><h3>Sweep</h3>
    <div class="inline">
      <label>Vary <select name="sweep_param" value=${param} onChange=${(e) => setParam(e.target.value)}>${options.map((o) => html`<option value=${o.id} title=${o.id}>${variationLabel(o, o.key)}</option>`)}</select></label>
      <label>from <input class="num" name="sweep_from" value=${from} onInput=${(e) => setFrom(e.target.value)} /></label>
      <label>to <input class="num" name="sweep_to" value=${to} onInput=${(e) => setTo(e.target.value)} /></label>
      <label>in <input class="num" name="sweep_steps" value=${steps} onInput=${(e) => setSteps(e.target.value)} /> steps</label>
      <label>best by <select name="objective" value=${objective} onChange=${(e) => setObjective(e.target.value)}>${variations.objectives.map((o) => html`<option value=${o} title=${o}>${objectiveWords(o)}</option>`)}</select></label>
      <button onClick=${run}>Run the sweep</button>
    </div>
    <${FieldError} error=${error} field=${["sweep", "variations"]} />
    ${job ? html`<${Progress} ...${jobProgress("Sweep", job)} />` : null}
    ${rows.length ? html`<${Chart} title=${`${objectiveLabel} against ${paramLabel}`} x=${x} series=${series} xLabel=${paramLabel} sync="sweep" points=${true} />
      <table class="list"><thead><tr><th title=${param}>${paramLabel}</th><th title=${objective}>${objectiveLabel}</th><th>Warnings</th></tr></thead><tbody>${rows.map((r) => html`<tr class=${best && value(best) === value(r) ? "best" : ""}>
        <td class="num">${fmt(value(r), 3)}</td><td class="num">${r.metrics ? fmt(r.metrics[objective], 3) : r.error ? r.error.message || "failed" : "–"}</td>
        <td data-cell="warnings"><${RowWarnings} warnings=${r.warnings} /></td></tr>`)}</tbody></table>
      ${best ? html`<p data-testid="sweep-best">Best: <span title=${param}>${paramLabel}</span> = <b>${fmt(value(best), 3)}</b> gives <span title=${objective}>${objectiveLabel}</span> ${fmt(sim.result.best.value, 3)}.${sweepBestCaveat(sim.result.best)}</p>` : null}` : null}
    <${FormError} error=${error} fields=${["sweep", "variations"]} />
  </section>`;
}

export function WhatifTab({ jump, athlete, analysis, models }) {
  const [variations, setVariations] = useState(null);
  const [values, setValues] = useState({});
  const [duration, setDuration] = useState(0.8);
  const [job, setJob] = useState(null);
  const [sim, setSim] = useState(null);
  const [error, setError] = useState(null);
  const model = analysis ? analysis.model : (athlete.discipline === "long_jump" ? "segments12" : "hominoid6");
  useEffect(() => { get("/simulations/variations").then(setVariations).catch(setError); }, []);
  const options = useMemo(() => {
    if (!variations) return [];
    const out = [];
    for (const v of variations.variations.filter((x) => x.models.includes(model))) {
      const high = v.high === null ? duration : v.high;
      if (v.keyed) (v.keys[model] || []).forEach((k) => out.push({ ...v, id: `${v.name}.${k}`, key: k, high }));
      else out.push({ ...v, id: v.name, high });
    }
    return out;
  }, [variations, model, duration]);
  if (!analysis) return html`<p class="empty">A what-if starts from the jump's analysis: analyse it first.</p>`;
  if (!variations) return html`<p>${error ? error.message : "Loading the variations…"}</p>`;
  async function run(e) {
    e.preventDefault();
    setError(null); setSim(null);
    try {
      const r = await post("/simulations", { model, athlete_id: athlete.id, from_jump: { jump_id: jump.id }, duration_s: Number(duration),
        variations: requestVariations(values) });
      setJob(r.job);
      await watchJob(r.job.id, setJob);
      setSim(await get(`/simulations/${r.id}`));
    } catch (err) { if (!(err.details && err.details.job)) setError(err); }
  }
  const plain = options.filter((o) => !o.key);
  const keyed = options.filter((o) => o.key);
  const groups = [...new Set(keyed.map((o) => o.name))];
  return html`<div class="whatif">
    <form class="card" onSubmit=${run} aria-label="What-if">
      <h3>What if…</h3>
      <label class="inline">Simulated time <input class="num" name="duration_s" value=${duration} onInput=${(e) => setDuration(e.target.value)} /> s
        <${FieldError} error=${error} field="duration_s" /></label>
      <div class="sliders">${plain.map((o) => html`<div><${Slider} ...${o} label=${variationLabel(o)} value=${values[o.id]}
        onChange=${(v) => setValues({ ...values, [o.id]: v })} /><${FieldError} error=${error} field=${`variations.${o.name}`} /></div>`)}</div>
      ${groups.map((g) => html`<details><summary>${variationLabel(keyed.find((o) => o.name === g))} per joint <code class="raw">${g}</code></summary><div class="sliders">${keyed.filter((o) => o.name === g).map((o) =>
        html`<div><${Slider} ...${o} label=${o.key} value=${values[o.id]} onChange=${(v) => setValues({ ...values, [o.id]: v })} />
        <${FieldError} error=${error} field=${`variations.${o.name}.${o.key}`} /></div>`)}</div></details>`)}
      <div class="actions"><button class="primary">Simulate</button>
        <button class="link" onClick=${(e) => { e.preventDefault(); setValues({}); }}>all neutral (the baseline)</button></div>
      ${job ? html`<${Progress} ...${jobProgress("Simulation", job)} />` : null}
      <${FormError} error=${error} fields=${["variations", "duration_s"]} />
      ${sim ? html`<${SimulationResult} sim=${sim} />` : null}
    </form>
    <${SweepBuilder} jump=${jump} athlete=${athlete} model=${model} duration=${Number(duration)} options=${options} variations=${variations} />
    ${athlete.discipline === "figure_skating" ? html`<${SkaterSection} jump=${jump} athlete=${athlete} models=${models} />` : null}
  </div>`;
}
