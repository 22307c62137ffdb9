// Per-sample messages of a lockstep run, counted as a reader should: a lockstep resend (pam-plant sends a
// state again when no command came within 0.1 s, and the controller answers it again) is a real second
// message of its sample on the wire, so a sample is counted once per iteration (`distinct`), a repeat apart
// (`repeats`), and a repeat whose values differ from its first copy's is listed (`conflicts`). Used by
// mcap_decode.js, foxglove_check.js and Distributed.cyclone_subscriber's verdict.
"use strict";
class SampleCount {
  constructor() {
    this.first = new Map();
    this.distinct = {};
    this.repeats = 0;
    this.conflicts = [];
  }
  // The message of sample SAMPLE of iteration ITERATION, its values as a string (compared with a repeat's);
  // true when it is the sample's first copy.
  add(iteration, sample, values) {
    const key = `${iteration}/${sample}`, seen = this.first.get(key);
    if (seen === undefined) {
      this.first.set(key, values);
      this.distinct[iteration] = (this.distinct[iteration] || 0) + 1;
      return true;
    }
    this.repeats++;
    if (seen !== values) this.conflicts.push(`${key}: ${values} after ${seen}`);
    return false;
  }
  // What goes into a JSON report: the counts, not the values kept.
  toJSON() { return { distinct: this.distinct, repeats: this.repeats, conflicts: this.conflicts }; }
}
module.exports = { SampleCount };
