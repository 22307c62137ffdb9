#!/usr/bin/env node
// Decodes every message of an MCAP file of pam-ilc topics as the Foxglove app opens a local file:
// McapIndexedReader (@mcap/core) through the chunk indexes, with @mcap/support's decompress handlers,
// and Foxglove's own OMG IDL parser and CDR reader (@foxglove/omgidl-parser,
// @foxglove/omgidl-serialization: what Foxglove uses for "omgidl"/"cdr" channels), each channel with
// its schema's text only. Prints JSON: per channel the schema's name and text, and per iteration the
// message count, and for the per-sample topics (plant/state, valve/command) `samples`: the distinct
// samples per iteration, the lockstep resends and any that differs from its first copy (sample_count.js); every controller/metrics message; the plant
// states as {iteration: {sample: x1}}; the Statistics' message count. Exit 1 (message on stderr) if anything does not decode, or if the
// indexes do not lead to every message the Statistics count.
//   usage: node tests/tools/mcap_decode.js FILE
"use strict";
const fs = require("node:fs");
const { McapIndexedReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const fileReadable = require("./file_readable.js");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { SampleCount } = require("./sample_count.js");

const fail = (m) => { process.stderr.write(`mcap_decode: ${m}\n`); process.exit(1); };
const file = process.argv[2];
if (!file) fail("usage: mcap_decode.js FILE");

async function main() {
  const readable = fileReadable(fs.openSync(file, "r"));
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
  const out = { channels: {}, metrics: [], states: {}, messages: 0, statisticsMessages: null };
  const decoders = new Map();
  for (const ch of reader.channelsById.values()) {
    const s = reader.schemasById.get(ch.schemaId);
    if (!s) fail(`channel ${ch.topic}: no schema ${ch.schemaId}`);
    const text = new TextDecoder().decode(s.data);
    try {
      decoders.set(ch.id, new MessageReader(s.name, parseIDL(text)));
    } catch (e) { fail(`channel ${ch.topic}: schema ${s.name} does not parse: ${e.message}`); }
    out.channels[ch.topic] = { schema: s.name, encoding: s.encoding, messageEncoding: ch.messageEncoding, text, iterations: {}, messages: 0 };
    if (/\/(plant\/state|valve\/command)$/.test(ch.topic)) out.channels[ch.topic].samples = new SampleCount();
  }
  for await (const rec of reader.readMessages()) {
    const ch = reader.channelsById.get(rec.channelId);
    let m;
    try { m = decoders.get(rec.channelId).readMessage(rec.data); } catch (e) { fail(`a message of ${ch.topic} does not decode: ${e.message}`); }
    const c = out.channels[ch.topic];
    c.messages++;
    c.iterations[m.iteration ?? "-"] = (c.iterations[m.iteration ?? "-"] || 0) + 1;
    if (c.samples) c.samples.add(m.iteration, m.sample, JSON.stringify(m, (k, v) => (typeof v === "bigint" ? v.toString() : v)));
    out.messages++;
    if (ch.topic.endsWith("/controller/metrics")) out.metrics.push({ iteration: m.iteration, J: m.J, samples: Number(m.samples) });
    if (ch.topic.endsWith("/plant/state")) (out.states[m.iteration] ??= {})[Number(m.sample)] = m.x1;
  }
  if (reader.statistics) out.statisticsMessages = Number(reader.statistics.messageCount);
  if (out.statisticsMessages !== out.messages)
    fail(`the chunk indexes lead to ${out.messages} messages, the Statistics count ${out.statisticsMessages}`);
  process.stdout.write(JSON.stringify(out) + "\n");
}
main().catch((e) => fail(e.stack || String(e)));
