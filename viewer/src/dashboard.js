// The live dashboard of `ercs-query serve` (db/serve.h): polls the server's
// /api/ documents once a second and draws the sweep's progress, workers,
// heat map, experiments and, with uPlot, the best-so-far curves and the
// evaluation rate. Bundled by build.mjs into ercs-query (nothing is fetched
// from elsewhere when the page opens).
import uPlot from 'uplot';
import uplotCss from 'uplot/dist/uPlot.min.css';

let current = decodeURIComponent((location.hash.match(/sweep=([^&]*)/) || [])[1] || "");
let compare = decodeURIComponent((location.hash.match(/compare=([^&]*)/) || [])[1] || "");
const $ = id => document.getElementById(id);
const lastResults = {};  // per worker: its result count at the previous poll, for the rate now
const setHash = () => { location.hash = "sweep=" + encodeURIComponent(current) + (compare ? "&compare=" + encodeURIComponent(compare) : ""); };
const esc = s => String(s).replace(/[&<>"]/g, c => ({"&":"&amp;","<":"&lt;",">":"&gt;",'"':"&quot;"})[c]);
$("sweep").onchange = e => { current = e.target.value; setHash(); tick(); };
$("compare").onchange = e => { compare = e.target.value; setHash(); tick(); };
{
  const style = document.createElement("style");
  style.textContent = uplotCss;
  document.head.appendChild(style);
}
const colours = ["#1b9e77","#d95f02","#7570b3","#e7298a","#66a61e","#e6ab02","#a6761d","#666666"];
const charts = {};  // id -> {plot, key}: a chart is rebuilt when its series change, else given new data
// Draws `data` (uPlot's columns: x, then one array per series) into the
// element `id`, which records what it shows in data-series and data-points
// (for people and the browser test: a canvas has no DOM to read).
// `xrange`, if given, fixes the x axis to [min, max].
function chart(id, key, opts, data, xrange) {
  const el = $(id);
  const c = charts[id];
  if (c && c.key === key) {
    c.plot.setData(data);
  } else {
    if (c) c.plot.destroy();
    el.innerHTML = "";
    charts[id] = {plot: new uPlot(opts, data, el), key};
  }
  if (xrange) charts[id].plot.setScale("x", {min: xrange[0], max: xrange[1]});
  let points = 0;
  for (let s = 1; s < data.length; ++s) for (const v of data[s]) if (v !== null && v !== undefined) ++points;
  el.dataset.series = String(data.length - 1);
  el.dataset.points = String(points);
}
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
  const exps = d.experiments_detail.filter(e => e.curve.length).slice(0, 200);
  let gmax = 0;
  for (const e of exps) for (const [g] of e.curve) gmax = Math.max(gmax, g);
  const xs = Array.from({length: gmax + 1}, (_, g) => g);
  const columns = [xs, ...exps.map(e => {
    const col = new Array(gmax + 1).fill(null);
    for (const [g, f] of e.curve) col[g] = f;
    return col;
  })];
  chart("curves", d.name + ":" + exps.map(e => e.index).join(","), {
    width: 640, height: 320, legend: {show: false}, cursor: {points: {show: false}},
    scales: {x: {time: false}},
    axes: [{label: "generation", incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000]},
           {label: "best-so-far fitness (the task's score)", size: 60}],
    series: [{label: "generation"}, ...exps.map((e, k) => ({
      label: `${e.morphology}/${e.task}/${e.replicate}`, stroke: colours[k % colours.length], width: 1.5,
      spanGaps: true, points: {show: false}}))],
  }, columns);
  const drawn = d.experiments_detail.filter(e => e.curve.length).length;
  $("legend").textContent = `${drawn} experiment(s) with results` + (drawn > 200 ? " (first 200 drawn)" : "");
  $("experiments").innerHTML = `<table class="heat" id="experiment-table"><tr><th>#</th><th>morphology</th><th>task</th>` +
    `<th>replicate</th><th>optimizer</th><th>generation</th><th>best</th><th>gait</th></tr>` +
    d.experiments_detail.slice(0, 1000).map(e => `<tr><td>${e.index}</td><td>${esc(e.morphology)}</td><td>${esc(e.task)}</td>` +
      `<td>${e.replicate}</td><td>${esc(e.optimizer)}</td><td>${e.generation}${e.finished ? " (done)" : ""}</td>` +
      `<td>${e.best === undefined ? "&ndash;" : e.best.toPrecision(5)}</td><td>${e.best === undefined ? "" :
        `<a target="_blank" href="/gait?name=${encodeURIComponent(d.name)}&amp;experiment=${e.index}">view</a>`}</td></tr>`).join("") +
    "</table>" + (d.experiments_detail.length > 1000 ? `<p class="muted">first 1000 of ${d.experiments_detail.length}</p>` : "");
  // evaluations per 10-s bucket, at the bucket's time (UTC, oldest left)
  const t = d.timeline;
  const when = t.map(([w], i) => { const s = Date.parse(w.replace(" ", "T") + (/Z$/.test(w) ? "" : "Z")) / 1000; return isFinite(s) ? s : i; });
  chart("rate", d.name, {
    width: 640, height: 320, legend: {show: false},
    scales: {x: {time: true}},
    axes: [{}, {label: "evaluations per 10 s", size: 60}],
    series: [{label: "time"}, {label: "evaluations", stroke: "#2a7", fill: "rgba(34,170,119,0.35)",
      paths: uPlot.paths.bars({size: [0.9, 40]}), points: {show: false}}],
  }, [when, t.map(([, n]) => n)],
  // a bucket's width either side, so that one bucket is not a span of years
  when.length ? [Math.min(...when) - 10, Math.max(...when) + 10] : null);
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
