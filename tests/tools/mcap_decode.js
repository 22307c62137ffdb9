#!/usr/bin/env node
// Decodes every message of an MCAP file of pam-ilc topics with Foxglove's own OMG IDL parser and
// CDR reader (@foxglove/omgidl-parser, @foxglove/omgidl-serialization: what Foxglove uses to open
// "omgidl"/"cdr" channels), each channel with its schema's text only; prints JSON: per channel the
// schema's name and text, and per iteration the message count; every controller/metrics message;
// the plant states as {iteration: {sample: x1}}. Exit 1 (message on stderr) if anything does not decode.
//   usage: node tests/tools/mcap_decode.js FILE
"use strict";
const fs = require("node:fs");
const { McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const fail = (m) => { process.stderr.write(`mcap_decode: ${m}\n`); process.exit(1); };
const file = process.argv[2];
if (!file) fail("usage: mcap_decode.js FILE");
const reader = new McapStreamReader({ validateCrcs: true });
const fd = fs.openSync(file, "r");
const buffer = Buffer.alloc(4 << 20);
const schemas = new Map(), channels = new Map(), decoders = new Map();
const out = { channels: {}, metrics: [], states: {} };
const count = (topic, k) => { const c = out.channels[topic].iterations; c[k] = (c[k] || 0) + 1; };
let dataEnd = false;  // the summary section repeats the Schema and Channel records: stop before it
for (let pos = 0, n; !dataEnd && (n = fs.readSync(fd, buffer, 0, buffer.length, pos)) > 0; pos += n) {
  reader.append(buffer.subarray(0, n));
  for (let rec; !dataEnd && (rec = reader.nextRecord()); ) {
    if (rec.type === "DataEnd") dataEnd = true;
    else if (rec.type === "Schema") schemas.set(rec.id, rec);
    else if (rec.type === "Channel") {
      const s = schemas.get(rec.schemaId);
      if (!s) fail(`channel ${rec.topic}: no schema ${rec.schemaId}`);
      const text = new TextDecoder().decode(s.data);
      try {
        decoders.set(rec.id, new MessageReader(s.name, parseIDL(text)));
      } catch (e) { fail(`channel ${rec.topic}: schema ${s.name} does not parse: ${e.message}`); }
      channels.set(rec.id, rec);
      out.channels[rec.topic] = { schema: s.name, encoding: s.encoding, messageEncoding: rec.messageEncoding, text, iterations: {}, messages: 0 };
    } else if (rec.type === "Message") {
      const ch = channels.get(rec.channelId);
      let m;
      try { m = decoders.get(rec.channelId).readMessage(rec.data); } catch (e) { fail(`a message of ${ch.topic} does not decode: ${e.message}`); }
      out.channels[ch.topic].messages++;
      count(ch.topic, m.iteration ?? "-");
      if (ch.topic.endsWith("/controller/metrics")) out.metrics.push({ iteration: m.iteration, J: m.J, samples: Number(m.samples) });
      if (ch.topic.endsWith("/plant/state")) (out.states[m.iteration] ??= {})[Number(m.sample)] = m.x1;
    }
  }
}
process.stdout.write(JSON.stringify(out) + "\n");
