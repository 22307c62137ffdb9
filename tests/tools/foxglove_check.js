#!/usr/bin/env node
// A Foxglove WebSocket client as Foxglove's libraries make one (@foxglove/ws-protocol's
// FoxgloveClient over `ws`), for pam-foxglove: connects (retrying until the server listens),
// subscribes to a rig's plant/state, controller/telemetry (the commands' u: a dashboard may not read
// valve/command) and controller/metrics (cdr, omgidl: decoded by
// @foxglove/omgidl-serialization with the advertised schema only) and to /pam/RIG/plant/state (cdr,
// ros2msg: decoded by @foxglove/rosmsg2-serialization, as PlotJuggler and ROS 2 tools read it), and
// prints JSON once the server closes the connection: the serverInfo, every state's x1 and every
// command's u by iteration and sample, the metrics, the frames per subscription.
//   usage: node tests/tools/foxglove_check.js URL RIG SECONDS [--slow]
// --slow: subscribes to every channel of the rig, then stops reading its socket (a client that
// cannot keep up); it prints what it got when SECONDS are over or on SIGTERM.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { parse: parseRosmsg } = require("@foxglove/rosmsg");
const { MessageReader: Ros2Reader } = require("@foxglove/rosmsg2-serialization");
const { SampleCount } = require("./sample_count.js");

const [url, rig, seconds, mode] = process.argv.slice(2);
const fail = (m) => { process.stderr.write(`foxglove_check: ${m}\n`); process.exit(1); };
if (!url || !rig || !seconds) fail("usage: foxglove_check.js URL RIG SECONDS [--slow]");
const slow = mode === "--slow";
const deadline = Date.now() + 1000 * +seconds;
const stateCount = new SampleCount();
const out = { serverInfo: null, channels: 0, states: {}, stateCount, ros2States: {}, commands: {}, metrics: [], frames: {}, statuses: [] };
const done = () => { process.stdout.write(JSON.stringify(out) + "\n"); process.exit(0); };
setTimeout(() => (slow ? done() : fail(`the server did not close the connection within ${seconds} s`)), deadline - Date.now());
process.on("SIGTERM", () => (slow ? done() : fail("stopped (SIGTERM) before the server closed the connection")));

function connect() {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  let opened = false;
  const subs = new Map(); // subscription id -> {what, decode}
  client.on("open", () => { opened = true; });
  client.on("error", () => {});
  client.on("close", () => {
    if (!opened) {
      if (Date.now() > deadline) fail(`no server at ${url}`);
      setTimeout(connect, 200);
    } else if (!slow) done();
  });
  client.on("serverInfo", (info) => { out.serverInfo = info; });
  client.on("status", (s) => out.statuses.push(s));
  client.on("advertise", (channels) => {
    out.channels += channels.length;
    out.schemasParsed = 0;
    for (const ch of channels) {
      // Every schema of every channel parses with Foxglove's own parsers (as the app and PlotJuggler's
      // plugin would parse it), whether or not it is subscribed to below.
      try {
        if (ch.schemaEncoding === "omgidl") new MessageReader(ch.schemaName, parseIDL(ch.schema));
        else if (ch.schemaEncoding === "ros2msg") new Ros2Reader(parseRosmsg(ch.schema, { ros2: true }));
        else fail(`${ch.topic}: schema encoding ${ch.schemaEncoding}`);
        out.schemasParsed++;
      } catch (e) { fail(`${ch.topic}: its ${ch.schemaEncoding} schema ${ch.schemaName} does not parse: ${e.message}`); }
    }
    for (const ch of channels) {
      const base = `pam/${rig}/`;
      let what, decode;
      if (ch.schemaEncoding === "omgidl" && ch.topic.startsWith(base)) {
        what = ch.topic.slice(base.length);
        if (!slow && !["plant/state", "controller/telemetry", "controller/metrics"].includes(what)) continue;
        if (what === "controller/telemetry_sample") continue; // (a reader of it slows the run: not this test's)
        const r = new MessageReader(ch.schemaName, parseIDL(ch.schema));
        decode = (d) => r.readMessage(d);
      } else if (ch.schemaEncoding === "ros2msg" && ch.topic === `/${base}plant/state`) {
        what = "ros2:plant/state";
        const r = new Ros2Reader(parseRosmsg(ch.schema, { ros2: true }));
        decode = (d) => r.readMessage(d);
      } else continue;
      if (ch.encoding !== "cdr") fail(`${ch.topic}: encoding ${ch.encoding}`);
      subs.set(client.subscribe(ch.id), { what, decode });
    }
    if (slow) setTimeout(() => ws._socket.pause(), 100); // reads nothing more
  });
  client.on("message", ({ subscriptionId, data }) => {
    const s = subs.get(subscriptionId);
    if (!s) fail(`a frame of subscription ${subscriptionId}, which is not ours`);
    out.frames[s.what] = (out.frames[s.what] || 0) + 1;
    if (slow) return;
    let m;
    try { m = s.decode(data); } catch (e) { fail(`a message of ${s.what} does not decode: ${e.message}`); }
    const k = m.iteration, n = Number(m.sample);
    if (s.what === "plant/state") {
      // (a lockstep resend is a second frame of its sample: counted apart, equal to the first: sample_count.js)
      if (stateCount.add(k, n, String(m.x1))) (out.states[k] ??= {})[n] = m.x1;
    }
    else if (s.what === "ros2:plant/state") (out.ros2States[k] ??= {})[n] = m.x1;
    else if (s.what === "controller/telemetry") // the commands, 100 rows a message (a dashboard may not read valve/command)
      for (let i = 0; i < m.count; i++) (out.commands[k] ??= {})[Number(m.rows[i].sample)] = m.rows[i].u;
    else if (s.what === "controller/metrics") out.metrics.push({ iteration: k, J: m.J, samples: Number(m.samples) });
  });
}
connect();
