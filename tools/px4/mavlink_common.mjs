// Shared by the PX4 checks: node-mavlink's registry and a synchronous-looking
// decode of a byte buffer into messages, with the CRC failures counted.
import { PassThrough } from 'node:stream'
import { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } from 'node-mavlink'

export const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY }

// A decoded message as { name, id, sequence, fields: { xml_field_name: value } }.
export function toRecord(packet) {
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return { id: packet.header.msgid, unknown: true }
  const data = packet.protocol.data(packet.payload, clazz)
  const fields = {}
  for (const f of clazz.FIELDS) fields[f.source] = data[f.name]
  return { name: clazz.MSG_NAME, id: clazz.MSG_ID, sequence: packet.header.seq, fields, signed: !!packet.signature }
}

// Decodes every frame in `bytes`; resolves to { records, invalid } (invalid: CRC failures).
export function decodeAll(bytes) {
  return new Promise((resolve) => {
    const input = new PassThrough()
    const splitter = new MavLinkPacketSplitter()
    const records = []
    input.pipe(splitter).pipe(new MavLinkPacketParser())
      .on('data', (packet) => records.push(toRecord(packet)))
      .on('end', () => resolve({ records, invalid: splitter.invalidPackages }))
    input.end(bytes)
  })
}

// A field value as a plain number (BigInt for 64-bit integers) or an array of them.
export function asNumbers(value) {
  if (Array.isArray(value)) return value.map(Number)
  if (typeof value === 'string') return value
  return [Number(value)]
}
