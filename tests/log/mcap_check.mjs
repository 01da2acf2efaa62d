// Reads an MCAP file from `./cfsim export --mcap` with the format's own TypeScript library
// (@mcap/core, through its index: summary, chunk indexes, message indexes) and decodes every
// cfsim message as Foxglove does (its omgidl parser and CDR reader, from the schema in the
// file). Every message must equal the sample `./cfsim export --topic T --all-vehicles --json`
// wrote for the same run, and the Foxglove channels must carry the poses and set point paths.
//
//   node mcap_check.mjs RUN.mcap EXPORT_DIR BASE_RATE_HZ TOPIC...
// EXPORT_DIR holds TOPIC.json for every TOPIC. Exit 0 when everything matches; otherwise a
// message naming the first difference and exit 1.
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { open } from "node:fs/promises";
import { readFileSync } from "node:fs";

const [mcapPath, exportDir, rateArg, ...topics] = process.argv.slice(2);
const rate = BigInt(rateArg);
function fail(msg) {
  console.error(`FAIL: ${mcapPath}: ${msg}`);
  process.exit(1);
}
function check(cond, msg) {
  if (!cond) fail(msg);
}
const same = (a, b) => a === b || (Number.isNaN(a) && b === null) || Object.is(a, b);
// the export's time of a tick, as cfsim computes it (rounded to the nearest ns)
const tickNs = (tick) =>
  (tick / rate) * 1000000000n + ((tick % rate) * 1000000000n + rate / 2n) / rate;

const handle = await open(mcapPath);
const size = (await handle.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    const { bytesRead } = await handle.read(buf, 0, Number(length), Number(offset));
    check(bytesRead === Number(length), `short read at ${offset}`);
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (data, n) => decompress(data, new Uint8Array(Number(n))) },
});

// the summary: chunks with message indexes, statistics, every channel with its schema
check(reader.chunkIndexes.length > 0, "no chunk indexes");
for (const ci of reader.chunkIndexes) {
  check(ci.compression === "zstd", `chunk at ${ci.chunkStartOffset} is "${ci.compression}"`);
  check(ci.messageIndexOffsets.size > 0, `chunk at ${ci.chunkStartOffset} has no message index`);
}
const stats = reader.statistics;
check(stats !== undefined, "no statistics record");
const byTopic = new Map();
for (const [id, ch] of reader.channelsById) byTopic.set(ch.topic, { id, ch });
const decoders = new Map();
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  check(schema !== undefined, `channel ${ch.topic} has no schema`);
  if (ch.messageEncoding === "cdr") {
    check(schema.encoding === "omgidl", `${ch.topic}: schema encoding ${schema.encoding}`);
    const defs = parseIDL(new TextDecoder().decode(schema.data));
    decoders.set(id, new MessageReader(schema.name, defs));
  } else {
    check(ch.messageEncoding === "json" && schema.encoding === "jsonschema", `${ch.topic}: encoding`);
    JSON.parse(new TextDecoder().decode(schema.data));
  }
}
check(reader.schemasById.get(byTopic.get("/tf").ch.schemaId).name === "foxglove.FrameTransform",
  "/tf is not foxglove.FrameTransform");
check(reader.schemasById.get(byTopic.get("/scene").ch.schemaId).name === "foxglove.SceneUpdate",
  "/scene is not foxglove.SceneUpdate");

// every message, through the index, in log-time order
const got = new Map(); // topic -> [{logTime, msg}]
let total = 0n;
let lastTime = -1n;
for await (const m of reader.readMessages()) {
  const ch = reader.channelsById.get(m.channelId);
  check(m.logTime >= lastTime, `message ${total} goes back in time`);
  check(m.publishTime === m.logTime, `${ch.topic}: publish time differs from log time`);
  lastTime = m.logTime;
  const msg = decoders.has(m.channelId)
    ? decoders.get(m.channelId).readMessage(m.data)
    : JSON.parse(new TextDecoder().decode(m.data));
  if (!got.has(ch.topic)) got.set(ch.topic, []);
  got.get(ch.topic).push({ logTime: m.logTime, msg });
  total++;
}
check(total === stats.messageCount, `read ${total} messages, statistics say ${stats.messageCount}`);
for (const [id, ch] of reader.channelsById)
  check(BigInt((got.get(ch.topic) ?? []).length) === (stats.channelMessageCounts.get(id) ?? 0n),
    `${ch.topic}: count differs from the statistics`);

const flat = (msg) => {
  const out = [];
  for (const [k, v] of Object.entries(msg))
    if (k !== "vehicle" && k !== "tick") out.push(...(typeof v === "number" ? [v] : Array.from(v)));
  return out;
};
const order = (a, b) => (a.t < b.t ? -1 : a.t > b.t ? 1 : a.v - b.v);
const rowsOf = {};
let samples = 0;
for (const topic of topics) {
  const rows = JSON.parse(readFileSync(`${exportDir}/${topic}.json`, "utf8"));
  rowsOf[topic] = rows;
  const msgs = (got.get(`/${topic}`) ?? []).map((x) => ({ ...x, t: x.logTime, v: x.msg.vehicle }));
  check(msgs.length === rows.length, `/${topic}: ${msgs.length} messages, the export has ${rows.length}`);
  msgs.sort(order);
  const sorted = rows.map((r) => ({ r, t: tickNs(BigInt(r.tick)), v: r.vehicle })).sort(order);
  for (let i = 0; i < rows.length; i++) {
    const { msg, logTime } = msgs[i];
    const r = sorted[i].r;
    check(r.episode === 0, "this check covers runs without episodes");
    check(msg.vehicle === r.vehicle && msg.tick === BigInt(r.tick),
      `/${topic} message ${i}: vehicle ${msg.vehicle} tick ${msg.tick}, export ${r.vehicle} ${r.tick}`);
    check(logTime === tickNs(BigInt(r.tick)), `/${topic} tick ${r.tick}: log time ${logTime}`);
    const want = Object.values(r).slice(4);
    const have = flat(msg);
    check(have.length === want.length, `/${topic} tick ${r.tick}: ${have.length} values, ${want.length} exported`);
    for (let k = 0; k < want.length; k++)
      check(same(have[k], want[k]), `/${topic} tick ${r.tick} vehicle ${r.vehicle} value ${k}: ${have[k]} != ${want[k]}`);
  }
  samples += rows.length;
}

// /tf: one FrameTransform per state sample, world -> cf<vehicle>, the state's pose
const states = rowsOf.state;
const tf = got.get("/tf") ?? [];
check(tf.length === states.length, `/tf: ${tf.length} transforms for ${states.length} states`);
const tfKey = new Map(tf.map(({ logTime, msg }) => [`${logTime}/${msg.child_frame_id}`, { logTime, msg }]));
const vehicles = new Set();
for (const r of states) {
  vehicles.add(r.vehicle);
  const e = tfKey.get(`${tickNs(BigInt(r.tick))}/cf${r.vehicle}`);
  check(e !== undefined, `/tf: no transform of cf${r.vehicle} at tick ${r.tick}`);
  const m = e.msg;
  check(m.parent_frame_id === "world", "/tf parent is not world");
  check(BigInt(m.timestamp.sec) * 1000000000n + BigInt(m.timestamp.nsec) === e.logTime, "/tf timestamp");
  const t = m.translation, q = m.rotation;
  check(t.x === r.pos_x_m && t.y === r.pos_y_m && t.z === r.pos_z_m, `/tf cf${r.vehicle} tick ${r.tick}: translation`);
  check(q.x === r.quat_x && q.y === r.quat_y && q.z === r.quat_z && q.w === r.quat_w, `/tf cf${r.vehicle} tick ${r.tick}: rotation`);
}

// /scene: once at time 0, per vehicle the set point path (held set points once) and its box
const scene = got.get("/scene") ?? [];
check(scene.length === 1 && scene[0].logTime === 0n, "/scene: not one message at time 0");
const entities = new Map(scene[0].msg.entities.map((e) => [e.id, e]));
for (const v of vehicles) {
  const box = entities.get(`vehicle/cf${v}`);
  check(box && box.frame_id === `cf${v}` && box.frame_locked && box.cubes.length === 1, `/scene: box of cf${v}`);
  const path = entities.get(`setpoint_path/cf${v}/episode0`);
  check(path && path.frame_id === "world" && path.lines.length === 1, `/scene: path of cf${v}`);
  const want = [];
  for (const r of rowsOf.setpoint.filter((r) => r.vehicle === v)) {
    const p = { x: r.target_pos_x_m, y: r.target_pos_y_m, z: r.target_pos_z_m };
    const last = want[want.length - 1];
    if (!last || last.x !== p.x || last.y !== p.y || last.z !== p.z) want.push(p);
  }
  const pts = path.lines[0].points;
  check(pts.length === want.length && want.length > 1, `/scene cf${v}: ${pts.length} points, want ${want.length}`);
  for (let i = 0; i < want.length; i++)
    check(pts[i].x === want[i].x && pts[i].y === want[i].y && pts[i].z === want[i].z, `/scene cf${v} point ${i}`);
}
check(BigInt(samples + tf.length + 1) === total, `${total} messages, expected ${samples} samples + ${tf.length} + 1`);

// seeking: a window in the middle of the run through the index gives exactly its messages
const mid = lastTime / 2n, end = mid + lastTime / 10n;
let inWindow = 0;
for await (const m of reader.readMessages({ topics: ["/state"], startTime: mid, endTime: end })) {
  check(m.logTime >= mid && m.logTime <= end, "seek returned a message outside the window");
  inWindow++;
}
const wantWindow = got.get("/state").filter((x) => x.logTime >= mid && x.logTime <= end).length;
check(inWindow === wantWindow && wantWindow > 0, `seek: ${inWindow} messages, expected ${wantWindow}`);

await handle.close();
console.log(`${mcapPath}: ${total} messages in ${reader.chunkIndexes.length} zstd chunks decode to ` +
  `the exported samples (${samples} samples, ${tf.length} transforms, ${vehicles.size} vehicles); ` +
  `seek ok (${inWindow} /state messages in a window)`);
