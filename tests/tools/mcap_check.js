#!/usr/bin/env node
// Reads an MCAP file with the reference TypeScript library (@mcap/core, pinned in package.json)
// and prints what it found as JSON; exit 1 (message on stderr) if the file does not parse.
//   usage: node tests/tools/mcap_check.js FILE
// Both with @mcap/support's decompress handlers (zstd, lz4, bz2), as the Foxglove app opens a file.
// Three passes:
//   - McapIndexedReader: magic, Header, Footer, the summary (its CRC is checked when not 0), the
//     Schema and Channel records and the Statistics found there;
//   - its readMessages, which follows the Chunk Indexes (messagesIndexed: what the Foxglove app
//     finds; an unchunked file has no index, so 0);
//   - McapStreamReader over the whole file: every record of the data section, chunks opened, so
//     Message records are counted for real. The data section's CRC (Data End) is recomputed with
//     zlib.crc32 (Node 20.15 and later; older ones skip that comparison and print computed: null).
// Timestamps are printed as decimal strings: nanoseconds since 1970 do not fit a JS number.
"use strict";

const fs = require("node:fs");
const zlib = require("node:zlib");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const fileReadable = require("./file_readable.js");

function fail(message) {
  process.stderr.write(`mcap_check: ${message}\n`);
  process.exit(1);
}

// Every record, in file order, read 4 MiB at a time; counts the messages per channel and computes
// the CRC of the first `crcBytes` bytes (the data section).
function streamPass(fd, crcBytes, decompressHandlers) {
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  const perChannel = new Map();
  let messages = 0;
  let dataEnd;
  let crc = 0;
  const buffer = Buffer.alloc(4 << 20);
  for (let position = 0, n; (n = fs.readSync(fd, buffer, 0, buffer.length, position)) > 0; position += n) {
    const piece = buffer.subarray(0, n);
    if (position < crcBytes && zlib.crc32) crc = zlib.crc32(piece.subarray(0, Math.min(n, crcBytes - position)), crc);
    reader.append(piece);
    for (let record; (record = reader.nextRecord()); ) {
      if (record.type === "Message") {
        messages += 1;
        perChannel.set(record.channelId, (perChannel.get(record.channelId) ?? 0) + 1);
      } else if (record.type === "DataEnd" && dataEnd == undefined) {
        dataEnd = record;
      }
    }
  }
  if (!reader.done()) fail(`the stream reader stopped before the end (${reader.bytesRemaining()} bytes left)`);
  return { messages, perChannel, dataEnd, crc: zlib.crc32 ? crc : undefined };
}

async function main() {
  const path = process.argv[2];
  if (!path || process.argv.length > 3) fail("usage: node mcap_check.js FILE");
  let fd;
  try {
    fd = fs.openSync(path, "r");
  } catch (e) {
    fail(`cannot open ${path}: ${e.message}`);
  }
  const decompressHandlers = await loadDecompressHandlers();
  let indexed;
  let messagesIndexed = 0;
  try {
    indexed = await McapIndexedReader.Initialize({ readable: fileReadable(fd), decompressHandlers });
    for await (const _ of indexed.readMessages()) messagesIndexed += 1;
  } catch (e) {
    fail(`${path}: McapIndexedReader: ${e.message}`);
  }
  // The data section's CRC covers every byte before the Data End record (right before summary_start).
  let stream;
  try {
    stream = streamPass(fd, Number(indexed.dataEndOffset), decompressHandlers);
  } catch (e) {
    fail(`${path}: McapStreamReader: ${e.message}`);
  }
  const storedCrc = stream.dataEnd ? stream.dataEnd.dataSectionCrc : undefined;
  const computedCrc = stream.crc;
  if (storedCrc == undefined) fail(`${path}: no Data End record`);
  if (storedCrc !== 0 && computedCrc != undefined && storedCrc !== computedCrc) {
    fail(`${path}: data section CRC ${computedCrc} does not match Data End's ${storedCrc}`);
  }

  const stats = indexed.statistics;
  const statCounts = stats ? stats.channelMessageCounts : new Map();
  const out = {
    file: path,
    header: { profile: indexed.header.profile, library: indexed.header.library },
    schemas: [...indexed.schemasById.values()]
      .sort((a, b) => a.id - b.id)
      .map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, dataLength: s.data.length })),
    channels: [...indexed.channelsById.values()]
      .sort((a, b) => a.id - b.id)
      .map((c) => ({
        id: c.id,
        topic: c.topic,
        schemaId: c.schemaId,
        messageEncoding: c.messageEncoding,
        metadata: Object.fromEntries(c.metadata),
        messageCount: statCounts.has(c.id) ? Number(statCounts.get(c.id)) : null, // Statistics
        messagesRead: stream.perChannel.get(c.id) ?? 0, // Message records found
      })),
    messages: stats ? Number(stats.messageCount) : null,
    messagesRead: stream.messages,
    messagesIndexed,
    statistics: stats
      ? {
          schemaCount: stats.schemaCount,
          channelCount: stats.channelCount,
          chunkCount: stats.chunkCount,
          messageStartTime: stats.messageStartTime.toString(),
          messageEndTime: stats.messageEndTime.toString(),
        }
      : null,
    chunkIndexes: indexed.chunkIndexes.length,
    summaryOffsets: [...indexed.summaryOffsetsByOpcode.keys()].sort((a, b) => a - b),
    dataSectionCrc: { stored: storedCrc, computed: computedCrc ?? null },
    summaryCrc: indexed.footer.summaryCrc,
  };
  process.stdout.write(JSON.stringify(out, null, 2) + "\n");
}

main().catch((e) => fail(e.stack || String(e)));
