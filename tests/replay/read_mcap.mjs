// Reads an eval folder's episodes.mcap with @mcap/core, an MCAP reader that
// shares nothing with recoil's writer, and checks it against timeseries.csv:
// schemas, topics, message counts per topic, a pose, log times, the CRCs.
//   node read_mcap.mjs EVAL_DIR
import fs from 'node:fs';
import path from 'node:path';
import { webRequire, readCsv, trackRows, shotRows, check, near } from './timeseries.mjs';

const require = webRequire();
const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
const { crc32 } = require('@foxglove/crc');

const dir = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(path.join(dir, 'episodes.mcap')));
const rows = readCsv(path.join(dir, 'timeseries.csv'));
const policies = [...new Set(rows.map((r) => r.policy))];
const episodes = [...new Set(rows.map((r) => r.env))].sort((a, b) => a - b);
const decoder = new TextDecoder();
const part = (name) => name.replace(/[ /]/g, '_');  // recoil's topic names: spaces and slashes become '_'

// 1. Every record in file order, chunk CRCs checked.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const schemas = new Map(), channels = new Map(), counts = new Map(), messages = [];
let header, dataEnd, footer, statistics;
for (let record; (record = stream.nextRecord());) {
  if (record.type === 'Header') header = record;
  else if (record.type === 'Schema') schemas.set(record.id, record);
  else if (record.type === 'Channel') channels.set(record.id, record);
  else if (record.type === 'Message') {
    const topic = channels.get(record.channelId).topic;
    counts.set(topic, (counts.get(topic) || 0) + 1);
    messages.push({ ...record, topic });
  } else if (record.type === 'DataEnd') dataEnd = record;
  else if (record.type === 'Statistics') statistics = record;
  else if (record.type === 'Footer') footer = record;
}
check(stream.done(), 'the stream reader did not reach the trailing magic');
check(header && header.library.startsWith('recoil'), `header library: ${header && header.library}`);

// 2. Schemas: Foxglove's well-known ones by name, JSON Schema text whose title is the name.
const byName = new Map([...schemas.values()].map((s) => [s.name, s]));
for (const name of ['foxglove.FrameTransform', 'foxglove.SceneUpdate', 'recoil.PositionError', 'recoil.Action', 'recoil.Trigger']) {
  const s = byName.get(name);
  check(s, `no schema ${name}`);
  check(s.encoding === 'jsonschema', `${name}: encoding ${s.encoding}`);
  check(JSON.parse(decoder.decode(s.data)).title === name, `${name}: the schema's title`);
}
const schemaOf = (topic) => schemas.get([...channels.values()].find((c) => c.topic === topic).schemaId).name;

// 3. Topics and counts per policy and episode.
const transitions = (r) => r.filter((x, i) => (x.trigger > 0) !== (i > 0 ? r[i - 1].trigger > 0 : false)).length;
let expectedTotal = 2;  // /run and /set_point
for (const policy of policies) {
  for (const e of episodes) {
    const track = trackRows(rows, policy, e);
    const prefix = `/${part(policy)}/episode_${e}`;
    const expect = { pose: track.length, error: track.length, action: track.length, trigger: track.length,
      airframe: 1 + shotRows(track).length + transitions(track) };
    for (const [leaf, n] of Object.entries(expect)) {
      check(counts.get(`${prefix}/${leaf}`) === n, `${prefix}/${leaf}: ${counts.get(`${prefix}/${leaf}`)} messages, expected ${n}`);
      expectedTotal += n;
    }
    check(schemaOf(`${prefix}/pose`) === 'foxglove.FrameTransform', `${prefix}/pose: schema ${schemaOf(`${prefix}/pose`)}`);
    check(schemaOf(`${prefix}/airframe`) === 'foxglove.SceneUpdate', `${prefix}/airframe: schema`);
    check(schemaOf(`${prefix}/error`) === 'recoil.PositionError', `${prefix}/error: schema`);
  }
}
check(messages.length === expectedTotal, `${messages.length} messages, expected ${expectedTotal}`);
check(channels.size === policies.length * episodes.length * 5 + 2, `${channels.size} channels`);
for (const c of channels.values()) check(c.messageEncoding === 'json', `${c.topic}: encoding ${c.messageEncoding}`);

// 4. A pose: the message at row k of the last policy's last episode equals the row, to the bit.
const policy = policies[policies.length - 1], episode = episodes[episodes.length - 1];
const track = trackRows(rows, policy, episode);
const row = track[Math.floor(track.length / 2)];
const poses = messages.filter((m) => m.topic === `/${part(policy)}/episode_${episode}/pose`);
const ns = BigInt(Math.round(row.t * 1e9));
const at = poses.find((m) => m.logTime === ns);
check(at, `no pose at log time ${ns} ns`);
check(at.publishTime === at.logTime, 'publish time = log time');
const pose = JSON.parse(decoder.decode(at.data));
check(pose.parent_frame_id === 'world' && pose.child_frame_id === `${part(policy)}/episode_${episode}/body`, `frames ${pose.parent_frame_id} → ${pose.child_frame_id}`);
const want = { x: row.px, y: row.py, z: row.pz };
for (const k of ['x', 'y', 'z']) check(pose.translation[k] === want[k], `translation.${k} ${pose.translation[k]} vs ${want[k]}`);
const q = { w: row.qw, x: row.qx, y: row.qy, z: row.qz };
for (const k of ['w', 'x', 'y', 'z']) check(pose.rotation[k] === q[k], `rotation.${k} ${pose.rotation[k]} vs ${q[k]}`);
check(pose.timestamp.sec * 1e9 + pose.timestamp.nsec === Number(ns), 'the pose timestamp is its log time');
// The error message at the same time is e_p; the airframe model comes first, at t = 0.
const error = JSON.parse(decoder.decode(messages.find((m) => m.topic === `/${part(policy)}/episode_${episode}/error` && m.logTime === ns).data));
near(error.norm, Math.hypot(row.px, row.py, row.pz), 1e-12, 'error.norm');
const model = JSON.parse(decoder.decode(messages.find((m) => m.topic === `/${part(policy)}/episode_${episode}/airframe`).data));
check(model.entities[0].frame_id === pose.child_frame_id && model.entities[0].frame_locked, 'the airframe rides on the body frame');
check(model.entities[0].cylinders.length === 9 && model.entities[0].cubes.length === 5,
  'the airframe: hub, 4 arms, 4 rotor discs with 4 spin marks, the cannon');
// quad_x's rotors in the entity's metadata: rotor 1 front left at (d cos 45°, d sin 45°), spin +1.
const meta = Object.fromEntries(model.entities[0].metadata.map((kv) => [kv.key, kv.value]));
check(meta.rotors === '4' && meta.rotor_1 === '0.19799 0.19799 0 spin +1' && meta.rotor_4 === '0.19799 -0.19799 0 spin -1',
  `the rotors listed: ${JSON.stringify(meta)}`);
// Log times are the simulation clock: the first pose at the episode's start, one step apart.
check(poses[0].logTime === 0n && poses[1].logTime === BigInt(Math.round(track[1].t * 1e9)), 'log times from t = 0 by steps');

// 5. The summary: statistics and the indexed reader (summary CRC, chunk indexes).
check(statistics && Number(statistics.messageCount) === messages.length, 'statistics.messageCount');
check(statistics.channelMessageCounts.size === channels.size, 'statistics per channel');
const indexed = await McapIndexedReader.Initialize({
  readable: { size: async () => BigInt(bytes.length), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) },
});
let n = 0;
for await (const m of indexed.readMessages({ topics: [`/${part(policy)}/episode_${episode}/pose`] })) n += m ? 1 : 0;
check(n === poses.length, `the indexed reader finds ${n} poses, expected ${poses.length}`);
check(indexed.chunkIndexes.length >= 1, 'chunk indexes');

// 6. The data section CRC, over every byte before the Data End record (from the magic on).
const dataEndAt = Number(footer.summaryStart) - (1 + 8 + 4);
check(bytes[dataEndAt] === 0x0f, 'a Data End record before the summary');
check(dataEnd.dataSectionCrc === crc32(bytes.subarray(0, dataEndAt)), `data section CRC ${dataEnd.dataSectionCrc} vs ${crc32(bytes.subarray(0, dataEndAt))}`);
check(footer.summaryCrc !== 0, 'a summary CRC');

console.log(`read_mcap: ${messages.length} messages on ${channels.size} channels, ${schemas.size} schemas, ${indexed.chunkIndexes.length} chunks: ok`);
