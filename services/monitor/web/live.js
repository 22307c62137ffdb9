// pam-monitor's live page: reads the Server-Sent Events of /events (one JSON update per message,
// see services/monitor/live_feed.hpp) and draws them with Chart.js.
'use strict';

const $ = (id) => document.getElementById(id);
const seen = { updates: 0, points: 0, iterations: new Set(), meta: null, lastSummary: null };

function fmt(v, digits = 3) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '\u2013';
  if (v !== 0 && (Math.abs(v) < 1e-3 || Math.abs(v) >= 1e5)) return v.toExponential(digits - 1);
  return Number(v.toPrecision(digits)).toString();
}
function setText(id, text) { const e = $(id); if (e) e.textContent = text; }
function showError(text) { const e = $('error'); e.textContent = text; e.hidden = false; }

// --- charts
const charts = {};
const haveChart = typeof Chart !== 'undefined';
if (!haveChart) showError('Chart.js did not load from /js/chart.js (pam-monitor reads it from Debian\'s libjs-chart.js: apt install libjs-chart.js). The numbers above are still live.');

function axis(title, extra = {}) {
  return Object.assign({ title: { display: true, text: title }, ticks: { maxTicksLimit: 8 } }, extra);
}
function series(label, color, extra = {}) {
  return Object.assign({ label, data: [], borderColor: color, backgroundColor: color, borderWidth: 1.5,
    pointRadius: 0, spanGaps: false }, extra);
}
function makeChart(id, datasets, scales, extra = {}) {
  if (!haveChart) return null;
  const chart = new Chart($(id), {
    type: 'line',
    data: { datasets },
    options: Object.assign({
      animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
      interaction: { mode: 'nearest', axis: 'x', intersect: false },
      events: ['click'],  // no hover work on every mouse move; the legend still toggles a series
      plugins: { legend: { position: 'top', labels: { boxWidth: 14, boxHeight: 2 } } },
      scales,
    }, extra),
  });
  charts[id] = chart;
  return chart;
}

const timeAxis = () => axis('time in the iteration t [s]', { type: 'linear', min: 0 });
const iterAxis = () => axis('iteration k', { type: 'linear', min: 1, ticks: { precision: 0, maxTicksLimit: 12 } });
const dashed = { borderDash: [6, 4] };

// The charts of the current iteration: each dataset names the column of the update it draws.
const iterationCharts = [
  { id: 'chart-angle', sets: [series('x\u2081 (measured)', '#2e6fd8', { key: 'x1' }),
      series('x\u2081,d (reference)', '#222', Object.assign({ key: 'x1d' }, dashed))],
    scales: { x: timeAxis(), y: axis('angle [rad]') } },
  { id: 'chart-velocity', sets: [series('x\u2082 (measured, or estimated by the gateway)', '#2e6fd8', { key: 'x2' }),
      series('x\u2082,d (reference)', '#222', Object.assign({ key: 'x2d' }, dashed))],
    scales: { x: timeAxis(), y: axis('angular velocity [rad/s]') } },
  { id: 'chart-errors', sets: [series('e\u2081 [rad] (left axis)', '#2e6fd8', { key: 'e1', yAxisID: 'y' }),
      series('e\u2082 [rad/s] (right axis)', '#e67e22', { key: 'e2', yAxisID: 'y2' })],
    scales: { x: timeAxis(), y: axis('e\u2081 [rad]'), y2: axis('e\u2082 [rad/s]', { position: 'right', grid: { drawOnChartArea: false } }) } },
  { id: 'chart-input', sets: [series('u', '#222', { key: 'u' }), series('u_l (left valve)', '#27ae60', { key: 'u_l' }),
      series('u_r (right valve)', '#8e44ad', { key: 'u_r' })],
    scales: { x: timeAxis(), y: axis('voltage [V]') } },
  { id: 'chart-sphi', sets: [series('s\u03c6', '#2e6fd8', { key: 's_phi' }),
      series('+b_s', '#c0392b', Object.assign({ band: 1 }, dashed)), series('\u2212b_s', '#c0392b', Object.assign({ band: -1 }, dashed))],
    scales: { x: timeAxis(), y: axis('s\u03c6 [rad/s]') } },
];
for (const c of iterationCharts) c.chart = makeChart(c.id, c.sets, c.scales);

const jChart = makeChart('chart-j', [
  series('J\u2096 = max |s\u03c6| (from the controller\'s metrics)', '#2e6fd8', { pointRadius: 3 }),
  series('b_s (the band the law promises)', '#c0392b', dashed),
], { x: iterAxis(), y: axis('J [rad/s] (log scale)', { type: 'logarithmic' }) });

const trackingChart = makeChart('chart-tracking', [
  series('max |e\u2081| for t \u2265 settle time', '#2e6fd8', { pointRadius: 3 }),
  series('rms e\u2081', '#27ae60', { pointRadius: 3 }),
  series('max |e\u2081| (whole iteration)', '#7f8c8d', Object.assign({ pointRadius: 2 }, dashed)),
], { x: iterAxis(), y: axis('angle error [rad] (log scale)', { type: 'logarithmic' }) });

// Drawing is what costs (a browser on the rig's machine takes CPU from the loop), so the charts are
// redrawn at most every DRAW_EVERY ms, however often updates come; ?draw=MS changes it.
const DRAW_EVERY = Number(new URLSearchParams(location.search).get('draw')) || 250;
const dirty = new Set();
let drawTimer = null;
function redraw(chart) {
  if (!chart) return;
  dirty.add(chart);
  if (drawTimer === null) drawTimer = setTimeout(drawNow, DRAW_EVERY);
}
function drawNow() {
  drawTimer = null;
  requestAnimationFrame(() => {
    for (const chart of dirty) {
      chart.update('none');
      chart.canvas.dataset.points = String(chart.data.datasets[0].data.length);
    }
    dirty.clear();
  });
}

$('zoom-sphi').addEventListener('change', (ev) => {
  const c = charts['chart-sphi'];
  if (!c) return;
  for (const d of c.data.datasets) if (d.band) d.hidden = ev.target.checked;
  c.update('none');
});

// --- updates
function applyMeta(m) {
  seen.meta = m;
  setText('rig', m.rig);
  setText('law', m.law);
  setText('period', fmt(m.period * 1000) + ' ms');
  setText('b_s', fmt(m.b_s));
  setText('duration', fmt(m.duration));
  setText('iterations', String(m.iterations));
  setText('stride', String(m.stride));
  setText('points', String(m.points));
  setText('rate', String(m.rate));
  setText('draw-every', String(DRAW_EVERY));
  for (const c of iterationCharts) {
    if (!c.chart) continue;
    c.chart.options.scales.x.max = m.duration;
    for (const d of c.chart.data.datasets) {
      if (d.band) d.data = [{ x: 0, y: d.band * m.b_s }, { x: m.duration, y: d.band * m.b_s }];
    }
  }
  for (const c of [jChart, trackingChart]) if (c && m.iterations > 1) c.options.scales.x.max = m.iterations;
  const tracking = trackingChart && trackingChart.data.datasets[0];
  if (tracking) {
    tracking.label = 'max |e\u2081| for t \u2265 ' + fmt(m.settle_time) + ' s' +
      (m.duration <= m.settle_time ? ' (none: the iteration is shorter)' : '');
  }
}

function applyRows(u) {
  const r = u.rows;
  const n = r.t.length;
  seen.points += n;
  if (n > 0) seen.iterations.add(u.generation);
  for (const c of iterationCharts) {
    if (!c.chart) continue;
    for (const d of c.chart.data.datasets) {
      if (!d.key) continue;
      if (u.reset) d.data = [];
      const col = r[d.key];
      for (let i = 0; i < n; ++i) d.data.push({ x: r.t[i], y: col[i] });
    }
    redraw(c.chart);
  }
}

function applyProgress(u) {
  const p = u.progress, m = seen.meta;
  setText('latest-iteration', String(u.iteration || '\u2013'));
  setText('progress-t', fmt(p.t, 4));
  setText('j-so-far', fmt(p.J_so_far));
  if (m) {
    setText('j-share', '(' + fmt(100 * p.J_so_far / m.b_s, 2) + ' % of b_s)');
    $('progress-bar').style.width = Math.min(100, 100 * (p.sample + 1) / m.samples) + '%';
  }
}

const positive = (v) => (v !== null && v > 0 ? v : null);  // a log axis cannot show 0

function applySummary(s) {
  const n = s.iteration.length;
  if (jChart) {
    jChart.data.datasets[0].data = s.iteration.map((k, i) => ({ x: k, y: positive(s.J[i]) }));
    const m = seen.meta, first = n ? s.iteration[0] : 1, last = Math.max(n ? s.iteration[n - 1] : 1, m ? m.iterations : 1);
    jChart.data.datasets[1].data = m ? [{ x: first, y: m.b_s }, { x: Math.max(last, first + 1), y: m.b_s }] : [];
    redraw(jChart);
  }
  if (trackingChart) {
    const ds = trackingChart.data.datasets;
    ds[0].data = s.iteration.map((k, i) => ({ x: k, y: positive(s.e1_after_settle[i]) }));
    ds[1].data = s.iteration.map((k, i) => ({ x: k, y: positive(s.rms_e1[i]) }));
    ds[2].data = s.iteration.map((k, i) => ({ x: k, y: positive(s.max_abs_e1[i]) }));
    redraw(trackingChart);
  }
  setText('summary-points', String(n));
  if (n) {
    const own = !s.recomputed || s.recomputed[n - 1];
    setText('last-j', fmt(s.J[n - 1]) + ' (iteration ' + s.iteration[n - 1] + ')' +
            (own ? '' : ' \u2013 from the controller\'s report: the monitor missed telemetry and could not recompute it'));
    const ok = s.constraint_ok[n - 1];
    const e = $('last-ok');
    e.textContent = ok ? 'J < b_s' : 'J \u2265 b_s';
    e.className = ok ? 'ok' : 'bad';
  }
}

function cell(tr, text, cls, title) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  if (title) td.title = title;
  tr.appendChild(td);
  return td;
}

// When the status was last heard. The monitor sends it at least once a second: after
// kStaleAfter seconds without one (the monitor died, or the page lost it), the page no longer
// claims that anything is alive: every state reads "unknown" with how long the page has not heard.
let lastStatusAt = 0;
const kStaleAfter = 3;
function markStale() {
  if (!lastStatusAt) return;
  const quiet = (Date.now() - lastStatusAt) / 1000;
  if (quiet < kStaleAfter) return;
  const rows = $('services').querySelectorAll('tbody tr');
  rows.forEach((tr, i) => {
    const state = tr.children[1];
    if (!state) return;
    state.textContent = i === 0 ? 'lost ' + fmt(quiet, 2) + ' s' : 'unknown';
    state.className = 'bad';
    state.title = 'no word from the monitor for ' + fmt(quiet, 2) + ' s: what this table says is not current';
  });
}
setInterval(markStale, 1000);

function applyStatus(st) {
  lastStatusAt = Date.now();
  const body = $('services').querySelector('tbody');
  body.replaceChildren();
  const mon = document.createElement('tr');
  cell(mon, 'monitor');
  cell(mon, 'alive', 'ok');
  for (let i = 0; i < 4; ++i) cell(mon, '');
  cell(mon, 'serving this page', 'msg dim');
  cell(mon, '');
  body.appendChild(mon);
  for (const s of st.services) {
    const tr = document.createElement('tr');
    cell(tr, s.name);
    cell(tr, s.alive ? 'alive' : 'silent ' + fmt(s.age, 2) + ' s', s.alive ? 'ok' : 'bad');
    cell(tr, String(s.pid), 'num');
    cell(tr, String(s.iteration), 'num');
    cell(tr, String(s.events), 'num');
    cell(tr, String(s.faults), s.faults ? 'num warn' : 'num');
    cell(tr, s.last_event, 'msg', s.last_event);
    cell(tr, s.last_fault, 'msg', s.last_fault);
    body.appendChild(tr);
  }
  const p = st.plant;
  if (p) {
    const e = $('plant-state');
    e.textContent = p.state + ', iteration ' + p.iteration;
    e.className = p.state === 'safe' ? 'bad' : (p.state === 'running' ? 'ok' : '');
    setText('plant-samples', p.samples_done + ' of ' + p.samples_total);
    setText('plant-late', String(p.late));
    setText('plant-dropped', String(p.dropped));
    const safe = $('plant-safe');
    safe.textContent = p.safe_events + (p.safe_events ? ' (last: ' + p.safe_reason + ')' : '');
    safe.className = p.safe_events ? 'warn' : '';
    setText('plant-clipped', String(p.clipped));
  }
  const s = st.store;
  if (s) {
    setText('store-latest', s.latest_iteration ? '1 \u2026 ' + s.latest_iteration : 'none yet');
    setText('store-lineage', s.lineage + ' (of ' + s.lineages + ')');
    setText('store-commits', String(s.commits));
    setText('store-bytes', fmt(s.latest_bytes / 1e6) + ' MB');
    setText('store-rejected', String(s.rejected_chunks));
    const q = $('store-quarantined');
    q.textContent = s.quarantined ? s.quarantined + ' damaged iteration(s) set aside; the lineage went on from the last good one (pam-memory list)' : '0';
    q.className = s.quarantined ? 'warn' : '';
    $('store').title = s.database;
  }
  const m = st.monitor;
  setText('monitor-counts', m.gaps + ', ' + m.mismatches + ', ' + m.clients);
}

function apply(u) {
  seen.updates += 1;
  if (u.meta) applyMeta(u.meta);
  if (u.rows) applyRows(u);
  if (u.progress) applyProgress(u);
  if (u.summary) applySummary(u.summary);
  if (u.status) applyStatus(u.status);
  setText('updates-received', String(seen.updates));
  setText('points-received', String(seen.points));
  setText('iterations-seen', String(seen.iterations.size));
  document.body.dataset.updates = String(seen.updates);
}

// --- the stream
const connection = $('connection');
const source = new EventSource('events');
source.onopen = () => { connection.textContent = 'live'; connection.className = 'badge on'; };
source.onerror = () => { connection.textContent = 'reconnecting'; connection.className = 'badge off'; markStale(); };
source.onmessage = (ev) => {
  try {
    apply(JSON.parse(ev.data));
  } catch (err) {
    showError('bad update from pam-monitor: ' + err);
  }
};
