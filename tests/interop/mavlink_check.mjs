#!/usr/bin/env node
// netpen's MAVLink codec against an independent implementation, node-mavlink (pinned in package.json).
//   node mavlink_check.mjs check FRAMES.bin EXPECTED.json   node-mavlink splits (CRC-checks) and decodes
//                                                           frames netpen packed; compares every field
//   node mavlink_check.mjs write FRAMES.bin EXPECTED.json   node-mavlink packs every message netpen
//                                                           implements with its own serializer
// JSON conventions (shared with tests/mavlink/interop_tool.cpp): 64-bit integers as decimal strings,
// floats as numbers (the float's exact value), char arrays as strings; fields by their XML names.
// Exit 0: all equal; 1: a difference (each printed); 2: usage.
import { readFileSync, writeFileSync } from 'node:fs'
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSignature,
  minimal, common, ardupilotmega,
} from 'node-mavlink'

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY }
// The messages netpen implements (src/netpen/mavlink/message_table.hpp), by id.
const NETPEN_IDS = [0, 1, 2, 27, 29, 30, 36, 69, 70, 75, 76, 77, 102, 111, 116, 137, 253, 331]

const is64 = (type) => type.startsWith('int64_t') || type.startsWith('uint64_t')
const isFloat = (type) => type.startsWith('float') || type.startsWith('double')

function toJson(field, value) {
  if (field.type === 'char[]') return value
  const one = (v) => (is64(field.type) ? v.toString() : v)
  return Array.isArray(value) ? value.map(one) : one(value)
}

function sameValue(field, want, got) {
  const one = (w, g) => {
    if (is64(field.type)) return typeof w === 'string' && typeof g === 'bigint' && BigInt(w) === g
    return typeof w === 'number' && w === g
  }
  if (field.type === 'char[]') return want === got
  if (field.length > 0) {
    return Array.isArray(want) && Array.isArray(got) && want.length === got.length && want.every((w, k) => one(w, got[k]))
  }
  return one(want, got)
}

async function split(bytes) {
  const splitter = new MavLinkPacketSplitter()
  const parser = new MavLinkPacketParser()
  const packets = []
  splitter.pipe(parser)
  parser.on('data', (p) => packets.push(p))
  const done = new Promise((resolve) => parser.on('end', resolve))
  splitter.end(bytes)
  await done
  return { packets, splitter }
}

async function check(binPath, jsonPath) {
  const expected = JSON.parse(readFileSync(jsonPath, 'utf8'))
  const { packets, splitter } = await split(readFileSync(binPath))
  const errors = []
  const wantFrames = expected.frames
  if (splitter.invalidPackages !== 0 || splitter.unknownPackagesCount !== 0) {
    errors.push(`node-mavlink rejected frames: ${splitter.invalidPackages} bad CRC, ${splitter.unknownPackagesCount} unknown`)
  }
  if (packets.length !== wantFrames.length) {
    errors.push(`frame count: node-mavlink found ${packets.length}, ${expected.producer} wrote ${wantFrames.length}`)
  }
  let fields = 0
  let truncated = 0
  let withExtensions = 0
  const names = new Set()
  for (let k = 0; k < Math.min(packets.length, wantFrames.length); k++) {
    const p = packets[k]
    const w = wantFrames[k]
    const where = `frame ${k} (${w.name}, ${w.note})`
    const h = p.header
    if (h.msgid !== w.msgid || h.seq !== w.seq || h.sysid !== w.sysid || h.compid !== w.compid) {
      errors.push(`${where}: header ${JSON.stringify(h)}`)
    }
    if (h.payloadLength !== w.payload_length) errors.push(`${where}: payload length ${h.payloadLength}, expected ${w.payload_length}`)
    const clazz = REGISTRY[h.msgid]
    if (!clazz) { errors.push(`${where}: node-mavlink does not know msgid ${h.msgid}`); continue }
    if (clazz.MSG_NAME !== w.name) errors.push(`${where}: node-mavlink calls it ${clazz.MSG_NAME}`)
    if (h.payloadLength < clazz.PAYLOAD_LENGTH) truncated++
    if (clazz.FIELDS.some((f) => f.extension && f.offset < h.payloadLength)) withExtensions++
    names.add(clazz.MSG_NAME)
    const data = p.protocol.data(p.payload, clazz)
    const wantNames = Object.keys(w.fields)
    if (wantNames.length !== clazz.FIELDS.length) {
      errors.push(`${where}: ${wantNames.length} fields from ${expected.producer}, node-mavlink has ${clazz.FIELDS.length}`)
    }
    for (const field of clazz.FIELDS) {
      if (!(field.source in w.fields)) { errors.push(`${where}: no value for ${field.source}`); continue }
      const got = data[field.name]
      if (!sameValue(field, w.fields[field.source], got)) {
        errors.push(`${where}: ${field.source} = ${JSON.stringify(toJson(field, got))}, expected ${JSON.stringify(w.fields[field.source])}`)
      }
      fields++
    }
  }
  for (const e of errors) console.error(`MISMATCH ${e}`)
  console.log(`${expected.producer} -> node-mavlink: ${packets.length} frames of ${names.size} messages decoded, ` +
    `${fields} fields compared (${truncated} truncated, ${withExtensions} with extension bytes): ` +
    (errors.length === 0 ? 'all equal' : `${errors.length} MISMATCHES`))
  return errors.length === 0 ? 0 : 1
}

// Deterministic values, chosen by node-mavlink's field type, independent of netpen's sample values.
function valueFor(field, i, j) {
  const k = i * 5 + j * 2 + 1
  const base = field.type.replace('[]', '')
  switch (base) {
    case 'char': return `node-mavlink ${field.source}`.slice(0, field.length)
    case 'int8_t': return -((k * 13) % 120) - 1
    case 'uint8_t':
    case 'uint8_t_mavlink_version': return 255 - ((k * 7) % 200)
    case 'int16_t': return -32000 + ((k * 1013) % 60000)
    case 'uint16_t': return 65535 - ((k * 2111) % 60000)
    case 'int32_t': return -2147483000 + k * 987654
    case 'uint32_t': return 4294967295 - k * 7654321
    case 'int64_t': return -(2n ** 62n) - BigInt(k) * 1000003n
    case 'uint64_t': return 2n ** 63n + BigInt(k) * 998244353n
    case 'float': return Math.fround(Math.PI * k / 9 - 5)
    case 'double': return Math.E * k / 7 - 3
    default: throw new Error(`no value for type ${field.type}`)
  }
}

function fill(clazz, zeroExtensions = false) {
  const msg = new clazz()
  const fields = {}
  clazz.FIELDS.forEach((field, i) => {
    let value
    if (zeroExtensions && field.extension) {
      value = field.length > 0 ? new Array(field.length).fill(field.type.startsWith('int64') || field.type.startsWith('uint64') ? 0n : 0) : (is64(field.type) ? 0n : 0)
    } else if (field.type === 'char[]') {
      value = valueFor(field, i, 0)
    } else if (field.length > 0) {
      value = Array.from({ length: field.length }, (_, j) => valueFor(field, i, j))
    } else {
      value = valueFor(field, i, 0)
    }
    msg[field.name] = value
    fields[field.source] = toJson(field, value)
  })
  return { msg, fields }
}

function write(binPath, jsonPath) {
  const buffers = []
  const frames = []
  let seq = 0
  const add = (clazz, protocol, note, zeroExtensions = false, version = 2) => {
    const { msg, fields } = fill(clazz, zeroExtensions)
    const s = seq++
    const buffer = protocol.serialize(msg, s)
    buffers.push(buffer)
    frames.push({ name: clazz.MSG_NAME, msgid: clazz.MSG_ID, seq: s, sysid: protocol.sysid, compid: protocol.compid,
      payload_length: buffer[1], version, note, fields })
  }
  const v2 = new MavLinkProtocolV2(1, 1)
  for (const id of NETPEN_IDS) add(REGISTRY[id], v2, 'every field set')
  add(REGISTRY[69], new MavLinkProtocolV2(255, 190), 'extensions zero: truncated by node-mavlink', true)
  add(REGISTRY[77], v2, 'extensions zero: truncated by node-mavlink', true)
  add(REGISTRY[0], new MavLinkProtocolV1(1, 1), 'MAVLink 1', false, 1)
  add(REGISTRY[30], new MavLinkProtocolV1(1, 1), 'MAVLink 1', false, 1)
  // A signed frame (node-mavlink's own signing): netpen must reject it as unsupported, and it is not
  // listed among the frames netpen should deliver.
  const signer = new MavLinkProtocolV2(1, 1, MavLinkProtocolV2.IFLAG_SIGNED)
  const { msg } = fill(REGISTRY[30])
  const key = MavLinkPacketSignature.key('netpen interop check')
  buffers.push(signer.sign(signer.serialize(msg, seq++), 1, key, Date.UTC(2026, 0, 1)))
  add(REGISTRY[111], v2, 'after the signed frame')

  writeFileSync(binPath, Buffer.concat(buffers))
  writeFileSync(jsonPath, JSON.stringify({ producer: 'node-mavlink', signed_frames: 1, frames }, null, 1) + '\n')
  console.log(`node-mavlink wrote ${frames.length} frames (+1 signed) of ${NETPEN_IDS.length} messages to ${binPath}`)
  return 0
}

const [mode, binPath, jsonPath] = process.argv.slice(2)
if (!jsonPath || (mode !== 'check' && mode !== 'write')) {
  console.error('usage: node mavlink_check.mjs check|write FRAMES.bin EXPECTED.json')
  process.exit(2)
}
process.exitCode = mode === 'check' ? await check(binPath, jsonPath) : write(binPath, jsonPath)
