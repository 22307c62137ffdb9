// An IReadable of @mcap/core (size, read) over a file descriptor, for McapIndexedReader.Initialize.
"use strict";
const fs = require("node:fs");

module.exports = function fileReadable(fd) {
  return {
    size: async () => BigInt(fs.fstatSync(fd).size),
    read: async (offset, size) => {
      const buffer = Buffer.alloc(Number(size));
      const n = fs.readSync(fd, buffer, 0, buffer.length, Number(offset));
      if (n !== buffer.length) throw new Error(`short read at ${offset}: ${n} of ${size} bytes`);
      return new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength);
    },
  };
};
