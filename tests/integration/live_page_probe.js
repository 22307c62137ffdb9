#!/usr/bin/env node
// Loads the live page in headless Chromium and reports what the page shows, over the Chrome
// DevTools protocol on a pipe (--remote-debugging-pipe: no port, no npm package).
//   node live_page_probe.js URL SCREENSHOT.png TIMEOUT_S
// Waits until the page has received rows of two different iterations and every chart has points
// (or TIMEOUT_S passes), takes a screenshot, and prints one JSON line with what the page holds:
//   {"ok":true,"first":{...},"last":{...},"screenshot":"..."}  (first: when the charts first had points)
// Exit 0 when the condition was met, 1 when it was not (the JSON says what was seen), 2 on an error.
'use strict';

const { spawn } = require('child_process');
const fs = require('fs');
const path = require('path');

// SYNC (optional): once the page passed, the probe creates SYNC.ready, waits (at most 30 s) for
// SYNC.stopped (the test froze the monitor), reads the page 5 s later and reports it as "stale".
const [url, screenshot, timeoutArg, sync] = process.argv.slice(2);
if (!url || !screenshot) {
  console.error('usage: live_page_probe.js URL SCREENSHOT.png [TIMEOUT_S] [SYNC]');
  process.exit(2);
}
const timeout = 1000 * Number(timeoutArg || 60);
// A fresh profile beside the screenshot (so a test can find and kill what it started).
const profile = fs.mkdtempSync(path.join(path.dirname(path.resolve(screenshot)), 'chromium-profile-'));

// The flags the project uses for Chromium: a fresh profile, nothing in the background, no QUIC.
const chromium = spawn(process.env.CHROMIUM || 'chromium', [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-extensions', '--disable-default-apps', '--hide-scrollbars', '--mute-audio',
  `--user-data-dir=${profile}`, '--remote-debugging-pipe', 'about:blank',
], { stdio: ['ignore', 'ignore', 'ignore', 'pipe', 'pipe'] });

let finished = false;
function finish(code, text) {
  if (finished) return;
  finished = true;
  if (text) console.log(text);
  process.exitCode = code;
  // The profile goes once Chromium is gone (it writes into it until then).
  const done = () => {
    try { fs.rmSync(profile, { recursive: true, force: true }); } catch (e) { /* left in /tmp */ }
    process.exit(code);
  };
  if (chromium.exitCode !== null || chromium.signalCode !== null) { done(); return; }
  chromium.once('exit', done);
  chromium.kill('SIGKILL');
  setTimeout(done, 5000).unref();
}
chromium.on('error', (e) => finish(2, JSON.stringify({ ok: false, error: 'cannot start chromium: ' + e.message })));
chromium.on('exit', (c) => finish(2, JSON.stringify({ ok: false, error: 'chromium exited with ' + c })));

// Messages are JSON texts ended by a NUL byte: fd 3 to the browser, fd 4 from it.
const toBrowser = chromium.stdio[3], fromBrowser = chromium.stdio[4];
let nextId = 1, buffered = '';
const pending = new Map();
fromBrowser.on('data', (chunk) => {
  buffered += chunk.toString('utf8');
  let end;
  while ((end = buffered.indexOf('\0')) >= 0) {
    const msg = JSON.parse(buffered.slice(0, end));
    buffered = buffered.slice(end + 1);
    if (msg.id && pending.has(msg.id)) {
      const { resolve, reject } = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) reject(new Error(JSON.stringify(msg.error))); else resolve(msg.result);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  const msg = { id, method, params };
  if (sessionId) msg.sessionId = sessionId;
  toBrowser.write(JSON.stringify(msg) + '\0');
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// What the page shows, read from its DOM (ids and data-points of live.js).
const READ = `JSON.stringify({
  connection: document.getElementById('connection').textContent,
  updates: +document.getElementById('updates-received').textContent,
  points: +document.getElementById('points-received').textContent,
  iterations_seen: +document.getElementById('iterations-seen').textContent,
  latest_iteration: document.getElementById('latest-iteration').textContent,
  summary_points: +document.getElementById('summary-points').textContent,
  charts: Object.fromEntries([...document.querySelectorAll('canvas')].map((c) => [c.id, +(c.dataset.points || 0)])),
  services: [...document.querySelectorAll('#services tbody tr')].map((r) => r.cells[0].textContent + ':' + r.cells[1].textContent),
  plant: document.getElementById('plant-state').textContent,
  store: document.getElementById('store-latest').textContent,
  error: document.getElementById('error').hidden ? '' : document.getElementById('error').textContent,
})`;

(async () => {
  const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
  const { sessionId } = await send('Target.attachToTarget', { targetId, flatten: true });
  await send('Emulation.setDeviceMetricsOverride', { width: 1500, height: 1750, deviceScaleFactor: 1, mobile: false }, sessionId);
  await send('Page.enable', {}, sessionId);
  await send('Page.navigate', { url }, sessionId);
  const deadline = Date.now() + timeout;
  let first = null, last = null, ok = false;
  while (Date.now() < deadline) {
    await sleep(250);
    const r = await send('Runtime.evaluate', { expression: READ, returnByValue: true }, sessionId);
    if (!r.result || typeof r.result.value !== 'string') continue;  // the page is not there yet
    last = JSON.parse(r.result.value);
    const counts = Object.values(last.charts);
    const allCharts = counts.length > 0 && counts.every((n) => n > 0);
    if (allCharts && !first) first = last;
    if (allCharts && last.iterations_seen >= 2 && last.summary_points >= 1) { ok = true; break; }
  }
  await sleep(300);  // let the last update be drawn
  const shot = await send('Page.captureScreenshot', { format: 'png' }, sessionId);
  fs.writeFileSync(screenshot, Buffer.from(shot.data, 'base64'));
  let stale = null;
  if (ok && sync) {
    fs.writeFileSync(sync + '.ready', '');
    for (let i = 0; i < 300 && !fs.existsSync(sync + '.stopped'); ++i) await sleep(100);
    await sleep(5000);
    const r = await send('Runtime.evaluate', { expression: READ, returnByValue: true }, sessionId);
    stale = JSON.parse(r.result.value);
  }
  finish(ok ? 0 : 1, JSON.stringify({ ok, first, last, stale, screenshot }));
})().catch((e) => finish(2, JSON.stringify({ ok: false, error: String(e) })));
