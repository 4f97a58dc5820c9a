// The dashboard's page (db/serve.h): plain HTML, CSS and script, inline, so
// that opening it fetches nothing but this server's /api/ documents.
#include "db/serve.h"

namespace ercs {

const std::string& DashboardPage() {
  static const std::string page = R"html(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>ERCS dashboard</title>
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#234;color:#fff;padding:10px 20px;display:flex;gap:20px;align-items:baseline}
header h1{font-size:18px;margin:0} header select{font-size:14px}
main{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:16px;padding:16px 20px;max-width:1400px}
section{background:#fff;border:1px solid #ddd;border-radius:6px;padding:12px 14px;overflow:auto}
section h2{font-size:15px;margin:0 0 8px}
.wide{grid-column:1 / span 2}
.big{font-size:28px;font-weight:600}
.counters{display:flex;flex-wrap:wrap;gap:18px}
.counters div span{display:block;color:#666;font-size:12px}
table.heat{border-collapse:collapse} table.heat td,table.heat th{padding:4px 8px;text-align:center;font-size:13px}
table.heat td{color:#000;min-width:70px}
.bar{height:10px;background:#ddd;border-radius:5px;overflow:hidden}.bar div{height:100%;background:#2a7}
.muted{color:#777;font-size:12px}
</style></head>
<body>
<header><h1>ERCS dashboard</h1><label>sweep <select id="sweep"></select></label>
<label>compare with <select id="compare"></select></label>
<span id="updated" class="muted"></span></header>
<main>
<section><h2>Progress</h2><div id="progress"></div></section>
<section><h2>Verification and workers</h2><div id="counters" class="counters"></div><p id="workers" class="muted"></p></section>
<section class="wide"><h2>Workers</h2><div id="worker-list" style="max-height:300px;overflow:auto"></div></section>
<section class="wide"><h2>Best score: morphology x task (normalised per task; mean over replicates)</h2><div id="heat"></div>
<div id="heat2"></div></section>
<section><h2>Best-so-far fitness per experiment</h2><svg id="curves" width="640" height="320"></svg><div id="legend" class="muted"></div></section>
<section><h2>Evaluations per 10 s</h2><svg id="rate" width="640" height="320"></svg></section>
<section class="wide"><h2>Experiments</h2><div id="experiments" style="max-height:360px;overflow:auto"></div></section>
</main>
<script>
"use strict";
let current = decodeURIComponent((location.hash.match(/sweep=([^&]*)/) || [])[1] || "");
let compare = decodeURIComponent((location.hash.match(/compare=([^&]*)/) || [])[1] || "");
const $ = id => document.getElementById(id);
const lastResults = {};  // per worker: its result count at the previous poll, for the rate now
const setHash = () => { location.hash = "sweep=" + encodeURIComponent(current) + (compare ? "&compare=" + encodeURIComponent(compare) : ""); };
const esc = s => String(s).replace(/[&<>"]/g, c => ({"&":"&amp;","<":"&lt;",">":"&gt;",'"':"&quot;"})[c]);
$("sweep").onchange = e => { current = e.target.value; setHash(); tick(); };
$("compare").onchange = e => { compare = e.target.value; setHash(); tick(); };
function svgEl(svg, tag, attrs, text) {
  const el = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const k in attrs) el.setAttribute(k, attrs[k]);
  if (text !== undefined) el.textContent = text;
  svg.appendChild(el); return el;
}
function axes(svg, xmax, ylo, yhi, xlabel, ylabel) {
  const W = +svg.getAttribute("width"), H = +svg.getAttribute("height"), M = 46;
  svg.innerHTML = "";
  svgEl(svg, "line", {x1: M, y1: H - M, x2: W - 10, y2: H - M, stroke: "#000"});
  svgEl(svg, "line", {x1: M, y1: 10, x2: M, y2: H - M, stroke: "#000"});
  svgEl(svg, "text", {x: (W + M) / 2, y: H - 10, "text-anchor": "middle"}, xlabel);
  svgEl(svg, "text", {x: 12, y: (H - M) / 2, transform: `rotate(-90 12 ${(H - M) / 2})`, "text-anchor": "middle"}, ylabel);
  svgEl(svg, "text", {x: M - 4, y: H - M, "text-anchor": "end", "font-size": 11}, (+ylo).toPrecision(3));
  svgEl(svg, "text", {x: M - 4, y: 18, "text-anchor": "end", "font-size": 11}, (+yhi).toPrecision(3));
  svgEl(svg, "text", {x: W - 10, y: H - M + 14, "text-anchor": "end", "font-size": 11}, xmax);
  return {x: v => M + (W - 10 - M) * v / Math.max(1e-9, xmax), y: v => H - M - (H - M - 10) * (v - ylo) / Math.max(1e-9, yhi - ylo)};
}
const colours = ["#1b9e77","#d95f02","#7570b3","#e7298a","#66a61e","#e6ab02","#a6761d","#666666"];
function heatTable(d, id) {
  const h = d.heatmap;
  const cell = (m, t) => h.cells.find(c => c.morphology === m && c.task === t);
  return `<table class="heat" id="${id}"><tr><th></th>${h.tasks.map(t => `<th>${esc(t)}</th>`).join("")}</tr>` +
    h.morphologies.map(m => `<tr><th>${esc(m)}</th>` + h.tasks.map(t => {
      const c = cell(m, t);
      if (!c) return `<td class="muted">&ndash;</td>`;
      const light = 95 - 55 * c.normalised;
      return `<td class="filled" style="background:hsl(150,55%,${light}%)" title="score ${c.score.toPrecision(4)}, ${c.replicates} replicate(s); click: the best replicate's gait">` +
        `<a style="color:inherit;text-decoration:none" target="_blank" href="/gait?name=${encodeURIComponent(d.name)}&amp;experiment=${c.champion}">${c.normalised.toFixed(2)}</a></td>`;
    }).join("") + "</tr>").join("") + "</table>";
}
function render(d) {
  const pct = d.experiments ? 100 * d.experiments_done / d.experiments : 0;
  $("progress").innerHTML =
    `<div class="big" id="evaluations">${d.evaluations.toLocaleString("en")} evaluations</div>` +
    `<div>experiments ${d.experiments_done} / ${d.experiments} done; generation ${d.generation.toFixed(1)} / ${d.generations}` +
    `${d.finished ? " &mdash; <b>finished</b>" : ""}</div><div class="bar"><div style="width:${pct}%"></div></div>` +
    `<div class="muted">created ${esc(d.created_at)}; ${d.individuals.toLocaleString("en")} individuals</div>`;
  const s = d.stats;
  const items = [["verified", s.verified], ["mismatches", s.mismatches], ["unverified", s.unverified],
    ["results corrected", s.results_corrected], ["workers quarantined", s.workers_quarantined],
    ["workers barred", s.workers_barred], ["workers drained", s.workers_drained], ["jobs quarantined", s.quarantined_jobs],
    ["requeued", s.requeued], ["reused", s.results_reused]];
  $("counters").innerHTML = items.map(([k, v]) => `<div><span>${k}</span>${v}</div>`).join("");
  const ws = d.workers || [];
  const now = Date.now();
  const open = ws.filter(w => !w.left_at);
  $("workers").textContent = `${open.length} connected now, ${ws.length} connection(s) in all` +
    (open.some(w => now - Date.parse(w.seen_at) > 10000) ? "; some not seen for over 10 s (is the master running?)" : "");
  const secs = (a, b) => Math.max(1e-3, (Date.parse(b) - Date.parse(a)) / 1000);
  $("worker-list").innerHTML = ws.length === 0 ? `<p class="muted">no worker has connected to this sweep</p>` :
    `<table class="heat" id="worker-table"><tr><th>worker</th><th>state</th><th>own</th><th>threads</th><th>jobs held</th>` +
    `<th>results</th><th>results/s now</th><th>results/s mean</th><th>joined</th><th>last seen</th></tr>` +
    ws.map(w => {
      const key = d.name + " " + w.worker, prev = lastResults[key];
      const rate = prev && !w.left_at && now > prev.t ? (w.results - prev.n) * 1000 / (now - prev.t) : null;
      lastResults[key] = {n: w.results, t: now};
      const state = w.quarantined ? "quarantined" : w.state;
      return `<tr class="worker ${esc(state)}"><td>${esc(w.worker)}</td><td>${esc(state)}</td><td>${w.own ? "yes" : "no"}</td>` +
        `<td>${w.threads}</td><td>${w.leases}</td><td>${w.results.toLocaleString("en")}</td>` +
        `<td>${rate === null ? "&ndash;" : rate.toFixed(1)}</td><td>${(w.results / secs(w.joined_at, w.seen_at)).toFixed(2)}</td>` +
        `<td>${esc(w.joined_at)}</td><td>${esc(w.left_at ? "left " + w.left_at : w.seen_at)}</td></tr>`;
    }).join("") + "</table>";
  $("heat").innerHTML = heatTable(d, "heatmap");
  const exps = d.experiments_detail.filter(e => e.curve.length);
  let gmax = 1, lo = Infinity, hi = -Infinity;
  for (const e of exps) for (const [g, f] of e.curve) { gmax = Math.max(gmax, g); lo = Math.min(lo, f); hi = Math.max(hi, f); }
  if (!isFinite(lo)) { lo = 0; hi = 1; }
  const ax = axes($("curves"), gmax, lo, hi > lo ? hi : lo + 1, "generation", "best so far");
  exps.slice(0, 200).forEach((e, k) => {
    svgEl($("curves"), "polyline", {fill: "none", stroke: colours[k % colours.length], "stroke-width": 1.5, class: "curve",
      points: e.curve.map(([g, f]) => `${ax.x(g).toFixed(1)},${ax.y(f).toFixed(1)}`).join(" ")})
      .appendChild(document.createElementNS("http://www.w3.org/2000/svg", "title")).textContent = `${e.morphology}/${e.task}/${e.replicate}`;
  });
  $("legend").textContent = `${exps.length} experiment(s) with results` + (exps.length > 200 ? " (first 200 drawn)" : "");
  $("experiments").innerHTML = `<table class="heat" id="experiment-table"><tr><th>#</th><th>morphology</th><th>task</th>` +
    `<th>replicate</th><th>optimizer</th><th>generation</th><th>best</th><th>gait</th></tr>` +
    d.experiments_detail.slice(0, 1000).map(e => `<tr><td>${e.index}</td><td>${esc(e.morphology)}</td><td>${esc(e.task)}</td>` +
      `<td>${e.replicate}</td><td>${esc(e.optimizer)}</td><td>${e.generation}${e.finished ? " (done)" : ""}</td>` +
      `<td>${e.best === undefined ? "&ndash;" : e.best.toPrecision(5)}</td><td>${e.best === undefined ? "" :
        `<a target="_blank" href="/gait?name=${encodeURIComponent(d.name)}&amp;experiment=${e.index}">view</a>`}</td></tr>`).join("") +
    "</table>" + (d.experiments_detail.length > 1000 ? `<p class="muted">first 1000 of ${d.experiments_detail.length}</p>` : "");
  const t = d.timeline;
  const rmax = Math.max(1, ...t.map(r => r[1]));
  const rx = axes($("rate"), Math.max(1, t.length), 0, rmax, "10-s buckets (oldest left)", "evaluations");
  t.forEach(([when, n], i) => svgEl($("rate"), "rect", {x: rx.x(i), y: rx.y(n), width: Math.max(1, rx.x(1) - rx.x(0) - 1),
    height: rx.y(0) - rx.y(n), fill: "#2a7", class: "rate"}).appendChild(
    document.createElementNS("http://www.w3.org/2000/svg", "title")).textContent = `${when}: ${n}`);
}
async function tick() {
  try {
    const sweeps = await (await fetch("/api/sweeps")).json();
    const sel = $("sweep");
    if (!current && sweeps.length) current = (sweeps.find(s => !s.finished) || sweeps[sweeps.length - 1]).name;
    sel.innerHTML = sweeps.map(s => `<option${s.name === current ? " selected" : ""}>${esc(s.name)}</option>`).join("");
    $("compare").innerHTML = `<option value="">none</option>` +
      sweeps.map(s => `<option${s.name === compare ? " selected" : ""}>${esc(s.name)}</option>`).join("");
    if (current) render(await (await fetch("/api/sweep?name=" + encodeURIComponent(current))).json());
    if (compare) {
      const o = await (await fetch("/api/sweep?name=" + encodeURIComponent(compare))).json();
      $("heat2").innerHTML = o.heatmap ? `<h2>compared with ${esc(o.name)} (${o.evaluations.toLocaleString("en")} evaluations)</h2>` +
        heatTable(o, "heatmap-compare") : `<p class="muted">${esc(o.error || "no such sweep")}</p>`;
    } else {
      $("heat2").innerHTML = "";
    }
    $("updated").textContent = "updated " + new Date().toLocaleTimeString();
  } catch (e) {
    $("updated").textContent = "server unreachable: " + e;
  }
}
tick();
setInterval(tick, 1000);
</script></body></html>
)html";
  return page;
}

}  // namespace ercs
