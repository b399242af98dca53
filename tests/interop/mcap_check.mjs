// Independent check of an MCAP file netpen wrote, with Foxglove's own libraries:
//   node mcap_check.mjs FILE.mcap EXPECTED.json   (the writer test: values compared with EXPECTED)
//   node mcap_check.mjs FILE.mcap                 (any file, e.g. a run.mcap: every message decoded)
// - @mcap/core McapIndexedReader (summary, chunk and message indexes) and McapStreamReader (every
//   record in order, CRCs validated; fzstd for zstd chunks, lz4js for lz4 chunks) must both read the file;
// - the Statistics record and every ChunkIndex must agree with the chunks and messages actually present;
// - each message is decoded with @foxglove/rosmsg2-serialization from the file's own ros2msg schema text
//   and must equal the value netpen wrote into EXPECTED.json (field by field, exactly); without
//   EXPECTED.json every message must decode (and the indexed and streamed counts agree).
// Prints a per-topic table and exits non-zero on any disagreement.
import fs from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";
import lz4 from "lz4js";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const [mcapPath, jsonPath] = process.argv.slice(2);
if (!mcapPath) {
  console.error("usage: node mcap_check.mjs FILE.mcap [EXPECTED.json]");
  process.exit(2);
}
const buf = fs.readFileSync(mcapPath);
const expected = jsonPath ? JSON.parse(fs.readFileSync(jsonPath, "utf8")) : null;
// lz4: the LZ4 frame format (lz4js, an independent pure-JavaScript implementation); the result must be
// exactly the chunk's uncompressed size.
const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
  lz4: (data, size) => {
    const out = lz4.decompress(data, Number(size));
    if (out.length !== Number(size)) throw new Error(`lz4 chunk expands to ${out.length} bytes, not ${size}`);
    return out;
  },
};
const failures = [];
const fail = (m) => { if (failures.length < 50) failures.push(m); };

// ---- values: decoded message vs. expected JSON --------------------------------------------------
function plain(v) {
  if (typeof v === "bigint") return Number(v);
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}
function compare(got, want, path) {
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) return `${path}: length ${got?.length} != ${want.length}`;
    for (let i = 0; i < want.length; i++) { const e = compare(got[i], want[i], `${path}[${i}]`); if (e) return e; }
    return null;
  }
  if (want && typeof want === "object") {
    if (!got || typeof got !== "object") return `${path}: not an object`;
    const gk = Object.keys(got).sort().join(","), wk = Object.keys(want).sort().join(",");
    if (gk !== wk) return `${path}: fields {${gk}} != {${wk}}`;
    for (const k of Object.keys(want)) { const e = compare(got[k], want[k], `${path}.${k}`); if (e) return e; }
    return null;
  }
  return Object.is(got, want) ? null : `${path}: ${JSON.stringify(got)} != ${JSON.stringify(want)}`;
}

// ---- indexed reading -----------------------------------------------------------------------------
const readable = { size: async () => BigInt(buf.length), read: async (o, l) => buf.subarray(Number(o), Number(o + l)) };
const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const stats = indexed.statistics;
if (!stats) fail("no Statistics record");
const readers = new Map();  // schema id -> MessageReader
for (const [id, s] of indexed.schemasById) {
  if (s.encoding !== "ros2msg") { fail(`schema ${s.name}: encoding ${s.encoding}`); continue; }
  readers.set(id, new MessageReader(parse(new TextDecoder().decode(s.data), { ros2: true })));
}
const byTopic = new Map();  // topic -> {type, indexed: [], streamed: 0}
for (const [, ch] of indexed.channelsById) {
  byTopic.set(ch.topic, { type: indexed.schemasById.get(ch.schemaId)?.name, indexed: [], streamed: 0, decoded: 0 });
}
let lastTime = -1n;
for await (const m of indexed.readMessages()) {
  if (m.logTime < lastTime) fail(`indexed messages out of log_time order at ${m.logTime}`);
  lastTime = m.logTime;
  const ch = indexed.channelsById.get(m.channelId);
  byTopic.get(ch.topic).indexed.push(m);
}

// ---- streamed reading: every record in file order, chunks included ----------------------------
const stream = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
stream.append(buf);
const chunks = [];  // in file order: {record, messages: [{channelId, logTime}], indexes: Map(channel -> entries)}
let streamedMessages = 0, sawFooter = false, sawDataEnd = false;
for (let r; (r = stream.nextRecord());) {
  switch (r.type) {
    case "Chunk": chunks.push({ record: r, messages: [], indexes: new Map() }); break;
    case "Message": {
      const ch = indexed.channelsById.get(r.channelId);
      if (!ch) { fail(`streamed message on unknown channel ${r.channelId}`); break; }
      byTopic.get(ch.topic).streamed++;
      streamedMessages++;
      if (chunks.length) chunks[chunks.length - 1].messages.push({ channelId: r.channelId, logTime: r.logTime });
      break;
    }
    case "MessageIndex": chunks[chunks.length - 1].indexes.set(r.channelId, r.records); break;
    case "DataEnd": sawDataEnd = true; break;
    case "Footer": sawFooter = true; break;
  }
}
if (!stream.done()) fail("stream reader did not reach the end of the file");
if (!sawDataEnd || !sawFooter) fail("no DataEnd or Footer in the stream");

// ---- summary vs. data ------------------------------------------------------------------------------
const u64 = (o) => buf.readBigUInt64LE(Number(o));
if (stats) {
  let total = 0n;
  for (const [id, ch] of indexed.channelsById) {
    const n = BigInt(byTopic.get(ch.topic).streamed);
    total += n;
    if ((stats.channelMessageCounts.get(id) ?? 0n) !== n) fail(`${ch.topic}: Statistics count ${stats.channelMessageCounts.get(id)} != ${n} present`);
  }
  if (stats.messageCount !== total || BigInt(streamedMessages) !== total) fail(`Statistics messageCount ${stats.messageCount} != ${streamedMessages}`);
  if (stats.chunkCount !== chunks.length) fail(`Statistics chunkCount ${stats.chunkCount} != ${chunks.length} chunks`);
  const times = chunks.flatMap((c) => c.messages.map((m) => m.logTime));
  const min = times.reduce((a, b) => (b < a ? b : a)), max = times.reduce((a, b) => (b > a ? b : a));
  if (stats.messageStartTime !== min || stats.messageEndTime !== max) fail(`Statistics times ${stats.messageStartTime}..${stats.messageEndTime} != ${min}..${max}`);
}
const cis = [...indexed.chunkIndexes].sort((a, b) => (a.chunkStartOffset < b.chunkStartOffset ? -1 : 1));
if (cis.length !== chunks.length) fail(`${cis.length} ChunkIndex records for ${chunks.length} chunks`);
cis.forEach((ci, k) => {
  const c = chunks[k];
  if (!c) return;
  const where = `chunk ${k} at ${ci.chunkStartOffset}`;
  if (buf[Number(ci.chunkStartOffset)] !== 0x06 || u64(ci.chunkStartOffset + 1n) + 9n !== ci.chunkLength) fail(`${where}: no Chunk record of length ${ci.chunkLength} there`);
  if (ci.compression !== c.record.compression) fail(`${where}: compression ${ci.compression} != ${c.record.compression}`);
  if (ci.uncompressedSize !== c.record.uncompressedSize) fail(`${where}: uncompressedSize differs`);
  if (ci.compressedSize !== BigInt(c.record.records.byteLength)) fail(`${where}: compressedSize ${ci.compressedSize} != ${c.record.records.byteLength}`);
  if (ci.messageStartTime !== c.record.messageStartTime || ci.messageEndTime !== c.record.messageEndTime) fail(`${where}: times differ from the Chunk's`);
  const times = c.messages.map((m) => m.logTime);
  if (times.length && (ci.messageStartTime !== times.reduce((a, b) => (b < a ? b : a)) || ci.messageEndTime !== times.reduce((a, b) => (b > a ? b : a)))) fail(`${where}: ChunkIndex times do not bound its messages exactly`);
  const perChannel = new Map();
  for (const m of c.messages) perChannel.set(m.channelId, [...(perChannel.get(m.channelId) ?? []), m.logTime]);
  const keys = [...ci.messageIndexOffsets.keys()].sort().join(","), present = [...perChannel.keys()].sort().join(",");
  if (keys !== present) fail(`${where}: ChunkIndex lists channels {${keys}}, the chunk has {${present}}`);
  for (const [channel, off] of ci.messageIndexOffsets) {
    if (buf[Number(off)] !== 0x07 || buf.readUInt16LE(Number(off) + 9) !== channel) fail(`${where}: no MessageIndex for channel ${channel} at ${off}`);
    const entries = c.indexes.get(channel) ?? [];
    const want = perChannel.get(channel) ?? [];
    if (entries.length !== want.length || entries.some(([t], i) => t !== want[i])) fail(`${where}: MessageIndex for channel ${channel} does not list its ${want.length} messages`);
  }
});

// ---- decode every message and compare with what netpen meant to write --------------------------
if (!expected) {
  for (const [topic, entry] of byTopic) {
    entry.indexed.forEach((m, i) => {
      const ch = indexed.channelsById.get(m.channelId);
      const reader = readers.get(ch.schemaId);
      if (!reader) { fail(`${topic}: no ros2msg schema`); return; }
      try { reader.readMessage(m.data); entry.decoded++; } catch (e) { fail(`${topic}[${i}]: decode failed: ${e.message}`); }
    });
    if (entry.indexed.length !== entry.streamed) fail(`${topic}: ${entry.indexed.length} indexed, ${entry.streamed} streamed`);
  }
}
for (const t of expected?.topics ?? []) {
  const entry = byTopic.get(t.topic);
  if (!entry) { fail(`${t.topic}: not in the file`); continue; }
  if (entry.type !== t.type) fail(`${t.topic}: schema ${entry.type} != ${t.type}`);
  if (entry.indexed.length !== t.messages.length) fail(`${t.topic}: ${entry.indexed.length} messages indexed, ${t.messages.length} expected`);
  const sorted = [...t.messages].sort((a, b) => (BigInt(a.log_time) < BigInt(b.log_time) ? -1 : 1));
  entry.indexed.forEach((m, i) => {
    const want = sorted[i];
    if (!want) return;
    if (m.logTime !== BigInt(want.log_time) || m.publishTime !== BigInt(want.publish_time)) fail(`${t.topic}[${i}]: times differ`);
    const ch = indexed.channelsById.get(m.channelId);
    let value;
    try { value = plain(readers.get(ch.schemaId).readMessage(m.data)); } catch (e) { fail(`${t.topic}[${i}]: decode failed: ${e.message}`); return; }
    const err = compare(value, want.value, `${t.topic}[${i}]`);
    if (err) fail(err); else entry.decoded++;
  });
}
if (expected && byTopic.size !== expected.topics.length) fail(`${byTopic.size} channels in the file, ${expected.topics.length} expected`);

console.log(`mcap_check: ${mcapPath}: ${chunks.length} chunks (${[...new Set(cis.map((c) => c.compression || "none"))].join(", ")}), ${streamedMessages} messages, ${indexed.schemasById.size} schemas, ${indexed.channelsById.size} channels`);
console.log(`| topic | type | streamed | indexed | Statistics | ${expected ? "decoded = expected" : "decoded"} |`);
console.log("|---|---|---|---|---|---|");
for (const [topic, e] of [...byTopic].sort()) {
  const id = [...indexed.channelsById].find(([, c]) => c.topic === topic)[0];
  console.log(`| ${topic} | ${e.type} | ${e.streamed} | ${e.indexed.length} | ${stats?.channelMessageCounts.get(id) ?? "-"} | ${e.decoded} |`);
}
if (failures.length) {
  console.log(`mcap_check: FAILED\n  ${failures.join("\n  ")}`);
  process.exit(1);
}
console.log("mcap_check: OK");
