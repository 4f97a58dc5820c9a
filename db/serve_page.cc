// The dashboard's page (db/serve.h): HTML and CSS here, its script
// (viewer/src/dashboard.js with uPlot, bundled by viewer/build.mjs) inline,
// so that opening it fetches nothing but this server's /api/ documents.
#include "db/serve.h"

#include <string_view>

namespace ercs {
namespace {

constexpr std::string_view kScriptMarker = "<!--ERCS_DASHBOARD_SCRIPT-->";

std::string PageWithScript() {
  std::string page = R"html(<!DOCTYPE html>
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
.chart{min-height:320px}
.missing{color:#a00}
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
<section><h2>Best-so-far fitness per experiment</h2><div id="curves" class="chart"></div><div id="legend" class="muted"></div></section>
<section><h2>Evaluations per 10 s</h2><div id="rate" class="chart"></div></section>
<section class="wide"><h2>Experiments</h2><div id="experiments" style="max-height:360px;overflow:auto"></div></section>
</main>
<!--ERCS_DASHBOARD_SCRIPT--></body></html>
)html";
  const std::string_view script = DashboardScript();
  const std::string element =
      script.empty() ? "<p class=\"missing\" id=\"no-script\">This ercs-query was built without the dashboard's "
                       "script (no npm at build time, or ERCS_BUILD_VIEWER=OFF): the page cannot update.</p>"
                     : "<script>" + std::string(script) + "</script>";
  page.replace(page.find(kScriptMarker), kScriptMarker.size(), element);
  return page;
}

}  // namespace

const std::string& DashboardPage() {
  static const std::string page = PageWithScript();
  return page;
}

}  // namespace ercs
