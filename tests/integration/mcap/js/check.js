// Reads pitsense MCAP files with the MCAP project's TypeScript reader (@mcap/core: indexed and
// streaming, CRCs validated) and decodes every message with @foxglove/rosmsg (the ros2msg
// schema text) + @foxglove/rosmsg2-serialization (CDR), as ROS 2 / Foxglove tools do.
//   node check.js live FILE.mcap EXPECT.json   summary, channels, counts, decoded contents
//   node check.js protobuf PB.mcap CDR.mcap EXPECT.json   the --encoding protobuf file: Foxglove
//                                               schemas, protobufjs-decoded, = the ros2 file
//   node check.js same A.mcap B.mcap TOPIC      TOPIC's payloads byte-identical, in order
//   node check.js pick FILE.mcap TOPIC N        the chunk holding TOPIC's N-th message (JSON)
//   node check.js prefix FILE.mcap GOT.mcap TOPIC CHUNK   GOT holds exactly TOPIC's messages of
//                                               FILE's chunks before CHUNK (by offset order)
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const fzstd = require("fzstd");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

const decompressHandlers = {
  zstd: (buf, size) => {
    const out = fzstd.decompress(buf);
    if (BigInt(out.byteLength) !== size) throw new Error(`zstd gave ${out.byteLength} bytes, want ${size}`);
    return out;
  },
};

let failures = 0;
function check(cond, what) {
  console.log((cond ? "ok   " : "FAIL ") + what);
  if (!cond) failures++;
}

async function openIndexed(path) {
  const fh = await fs.promises.open(path, "r");
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(fh), decompressHandlers });
  return { reader, close: () => fh.close() };
}

// Every message, in log-time order, with its topic and (lazily) decoded contents.
async function readAll(path) {
  const { reader, close } = await openIndexed(path);
  const readers = new Map();
  for (const [id, ch] of reader.channelsById) {
    const s = reader.schemasById.get(ch.schemaId);
    const defs = parse(new TextDecoder().decode(s.data), { ros2: true });
    readers.set(id, { topic: ch.topic, type: s.name, enc: s.encoding, msgEnc: ch.messageEncoding, reader: new MessageReader(defs) });
  }
  const msgs = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const r = readers.get(m.channelId);
    msgs.push({ topic: r.topic, type: r.type, logTime: m.logTime, data: m.data, decode: () => r.reader.readMessage(m.data) });
  }
  await close();
  return { reader, readers, msgs };
}

function streamCount(path) {
  const s = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  s.append(fs.readFileSync(path));
  let n = 0, stats, dataEnd;
  for (let r; (r = s.nextRecord()); ) {
    if (r.type === "Message") n++;
    if (r.type === "Statistics") stats = r;
    if (r.type === "DataEnd") dataEnd = r;
  }
  return { n, done: s.done(), stats, dataEnd };
}

async function live(path, expectPath) {
  const exp = JSON.parse(fs.readFileSync(expectPath, "utf8"));
  const { reader, readers, msgs } = await readAll(path);
  check(reader.header.profile === "ros2", `header profile '${reader.header.profile}' is ros2`);
  const topics = [...readers.values()].map((r) => r.topic).sort();
  check(JSON.stringify(topics) === JSON.stringify([...exp.topics].sort()), `channels: ${topics.length} topics = every pitsense topic`);
  for (const r of readers.values()) {
    if (r.enc !== "ros2msg" || r.msgEnc !== "cdr") check(false, `${r.topic}: ${r.enc}/${r.msgEnc}`);
  }
  check([...readers.values()].every((r) => r.enc === "ros2msg" && r.msgEnc === "cdr"), "every channel: schema ros2msg, messages cdr");
  const count = {};
  for (const m of msgs) count[m.topic] = (count[m.topic] || 0) + 1;
  console.log("messages per topic: " + JSON.stringify(count));
  const stats = reader.statistics;
  check(stats && stats.messageCount === BigInt(msgs.length), `statistics: ${stats && stats.messageCount} messages = ${msgs.length} read`);
  check(stats && stats.channelCount === reader.channelsById.size, `statistics: ${stats && stats.channelCount} channels`);
  check(reader.chunkIndexes.length === (stats && stats.chunkCount), `${reader.chunkIndexes.length} chunk indexes = statistics chunk count`);
  for (const [id, c] of stats.channelMessageCounts) {
    const t = reader.channelsById.get(id).topic;
    if (Number(c) !== (count[t] || 0)) check(false, `statistics count of ${t}`);
  }
  const st = streamCount(path);
  check(st.done && st.n === msgs.length, `streaming reader (CRCs validated): ${st.n} messages, complete file`);
  check(st.dataEnd && st.dataEnd.dataSectionCrc !== 0, "DataEnd carries a data-section CRC");
  // What the services published (their own counters) arrived, every one decodable.
  for (const [topic, n] of Object.entries(exp.counts)) {
    check(count[topic] === n, `${topic}: ${count[topic] || 0} messages, the publisher reported ${n}`);
  }
  for (const t of exp.nonempty) check((count[t] || 0) > 0, `${t}: ${count[t] || 0} messages (> 0)`);
  let decoded = 0, bad = 0;
  const lidarFrames = new Set();
  for (const m of msgs) {
    const v = m.decode();
    decoded++;
    if (m.type === "sensor_msgs/msg/PointCloud2") {
      const ok = v.header.frame_id === "site" && v.data.length === v.width * v.height * v.point_step &&
        v.row_step === v.width * v.point_step && v.fields.length > 3 && v.fields[0].name === "x" &&
        (v.width > 1000 || m.topic.startsWith("/pitsense/cloud/live"));   // a sweep, or a live frame / window
      if (!ok) { bad++; console.log(`bad cloud on ${m.topic}: ${v.header.frame_id} ${v.width}x${v.height} step ${v.point_step} data ${v.data.length}`); }
    }
    if (m.type === "pitsense_msgs/msg/ScanFrame" || m.type === "sensor_msgs/msg/LaserScan") lidarFrames.add(v.header.frame_id);
  }
  check(bad === 0 && decoded === msgs.length, `${decoded} messages decoded from their ros2msg schema; clouds: frame site, data = width x height x point_step`);
  const clouds = msgs.filter((m) => m.topic === "/pitsense/cloud/conditioned").map((m) => m.decode());
  if (clouds.length) console.log(`first conditioned cloud: ${clouds[0].width} x ${clouds[0].height} points, ${clouds[0].data.length} bytes, fields ${clouds[0].fields.map((f) => f.name).join(",")}`);
  // /tf_static: base_link -> lidar_<id> with the configured mounts; the scans' frames are its children.
  const tfs = msgs.filter((m) => m.topic === "/tf_static").map((m) => m.decode());
  check(tfs.length === 1, `/tf_static: ${tfs.length} message`);
  if (tfs.length) {
    const got = {};
    for (const t of tfs[0].transforms) got[t.child_frame_id] = t;
    for (const [child, w] of Object.entries(exp.tf_static)) {
      const t = got[child];
      const v = t && [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z,
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w];
      check(t && t.header.frame_id === "base_link" && v.every((x, i) => Math.abs(x - w[i]) < 1e-12),
        `/tf_static base_link -> ${child} = configured mount ${JSON.stringify(w)}`);
    }
    check([...lidarFrames].every((f) => f in got) && lidarFrames.size === Object.keys(exp.tf_static).length,
      `scan/frame frame_ids ${[...lidarFrames].sort().join(",")} are /tf_static children`);
  }
  // /tf: one site -> base_link per pose, equal to it.
  const poses = msgs.filter((m) => m.topic === "/pitsense/pose").map((m) => m.decode());
  const tf = msgs.filter((m) => m.topic === "/tf").map((m) => m.decode());
  check(tf.length === poses.length && tf.length > 0, `/tf: ${tf.length} messages, one per pose (${poses.length})`);
  let same = 0;
  const key = (s) => `${s.sec}.${s.nanosec}`;
  const byStamp = new Map(poses.map((p) => [key(p.header.stamp), p]));
  for (const t of tf) {
    const x = t.transforms[0];
    const p = byStamp.get(key(x.header.stamp));
    if (p && x.header.frame_id === "site" && x.child_frame_id === "base_link" &&
      x.transform.translation.x === p.pose.pose.position.x && x.transform.translation.y === p.pose.pose.position.y &&
      x.transform.rotation.w === p.pose.pose.orientation.w && x.transform.rotation.z === p.pose.pose.orientation.z) same++;
  }
  check(same === tf.length, `/tf: ${same}/${tf.length} transforms equal the pose of the same stamp (site -> base_link)`);
}

async function same(a, b, topic) {
  const A = (await readAll(a)).msgs.filter((m) => m.topic === topic);
  const B = (await readAll(b)).msgs.filter((m) => m.topic === topic);
  check(A.length > 0, `${a}: ${A.length} messages on ${topic}`);
  check(A.length === B.length, `${b}: ${B.length} messages on ${topic} (live ${A.length})`);
  let eq = 0;
  for (let i = 0; i < Math.min(A.length, B.length); i++) {
    if (Buffer.compare(Buffer.from(A[i].data), Buffer.from(B[i].data)) === 0) eq++;
  }
  check(eq === A.length && A.length === B.length, `${eq}/${A.length} payloads byte-identical`);
}

async function pick(path, topic, n) {
  const { reader, close } = await openIndexed(path);
  const id = [...reader.channelsById.values()].find((c) => c.topic === topic).id;
  const order = [...reader.chunkIndexes].sort((x, y) => (x.chunkStartOffset < y.chunkStartOffset ? -1 : 1));
  let seen = 0;
  for (let k = 0; k < order.length; k++) {
    const ci = order[k];
    if (!ci.messageIndexOffsets.has(id)) continue;
    // count this chunk's messages on the topic
    let inChunk = 0;
    for await (const m of reader.readMessages({ topics: [topic], startTime: ci.messageStartTime, endTime: ci.messageEndTime })) {
      if (m.channelId === id) inChunk++;
    }
    if (seen + inChunk >= n) {
      const recordsStart = ci.chunkStartOffset + ci.chunkLength - ci.compressedSize;
      console.log(JSON.stringify({ chunk: k, chunk_start: Number(ci.chunkStartOffset), chunk_length: Number(ci.chunkLength),
        flip_at: Number(recordsStart + ci.compressedSize / 2n), cut_at: Number(ci.chunkStartOffset + ci.chunkLength / 2n) }));
      await close();
      return;
    }
    seen += inChunk;
  }
  await close();
  throw new Error(`no ${n}-th message on ${topic}`);
}

async function prefix(path, got, topic, chunk) {
  const { reader, close } = await openIndexed(path);
  const id = [...reader.channelsById.values()].find((c) => c.topic === topic).id;
  const before = [], after = [];
  // Messages of each chunk, via a stream reader over the chunk's bytes range (file order).
  const s = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  s.append(fs.readFileSync(path));
  let k = -1;
  for (let r; (r = s.nextRecord()); ) {
    if (r.type === "Chunk") k++;
    if (r.type === "Message" && r.channelId === id) (k < chunk ? before : after).push(Buffer.from(r.data));
  }
  await close();
  const G = (await readAll(got)).msgs.filter((m) => m.topic === topic).map((m) => Buffer.from(m.data));
  check(before.length > 0, `${before.length} ${topic} messages lie in the chunks before the bad chunk ${chunk}`);
  check(G.length === before.length && G.every((g, i) => Buffer.compare(g, before[i]) === 0),
    `replay published exactly those ${G.length} messages, byte-identical, in order`);
  check(!G.some((g) => after.some((a) => Buffer.compare(g, a) === 0)), `none of the ${after.length} messages of the bad chunk or later was published`);
}

// pitsense-record --encoding protobuf: the Foxglove schemas (as the gateway serves them), decoded
// with protobufjs from each schema record's FileDescriptorSet; the contents are compared with the
// ros2 file recorded from the same run at the same time.
async function protobufFile(path, cdrPath, expectPath) {
  const exp = JSON.parse(fs.readFileSync(expectPath, "utf8"));
  const { reader, close } = await openIndexed(path);
  check(reader.header.profile === "", `header profile '${reader.header.profile}' is empty (no ros2 profile)`);
  const schemaOf = { "/pitsense/cloud/assembled": "foxglove.PointCloud", "/pitsense/cloud/conditioned": "foxglove.PointCloud",
    "/pitsense/pose": "foxglove.PoseInFrame", "/tf": "foxglove.FrameTransforms", "/tf_static": "foxglove.FrameTransforms",
    "/pitsense/gnss/fix": "foxglove.LocationFix", "/pitsense/diagnostics": "pitsense.Status", "/pitsense/time/status": "pitsense.Status" };
  const want = exp.topics.filter((t) => !t.endsWith("/frame")).sort();   // ScanFrame: no Foxglove schema
  const types = new Map();
  for (const [id, ch] of reader.channelsById) {
    const sc = reader.schemasById.get(ch.schemaId);
    const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(sc.data));
    types.set(id, { topic: ch.topic, name: sc.name, enc: sc.encoding, msgEnc: ch.messageEncoding, type: root.lookupType(sc.name) });
  }
  const topics = [...types.values()].map((t) => t.topic).sort();
  check(JSON.stringify(topics) === JSON.stringify(want), `channels: ${topics.length} topics = every pitsense topic but the scan frames`);
  check([...types.values()].every((t) => t.enc === "protobuf" && t.msgEnc === "protobuf"), "every channel: schema protobuf, messages protobuf");
  for (const t of types.values()) {
    const w = schemaOf[t.topic] || (t.topic.startsWith("/pitsense/cloud/") ? "foxglove.PointCloud"
      : t.topic.endsWith("/scan") ? "foxglove.LaserScan" : "pitsense.Status");
    if (t.name !== w) check(false, `${t.topic}: schema ${t.name}, want ${w}`);
  }
  const byTopic = {};
  let n = 0;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const t = types.get(m.channelId);
    (byTopic[t.topic] = byTopic[t.topic] || []).push({ logTime: m.logTime, v: t.type.decode(m.data) });
    n++;
  }
  await close();
  check(reader.statistics && reader.statistics.messageCount === BigInt(n), `statistics: ${reader.statistics.messageCount} messages = ${n} decoded with protobufjs`);
  const st = streamCount(path);
  check(st.done && st.n === n, `streaming reader (CRCs validated): ${st.n} messages, complete file`);
  const count = (t) => (byTopic[t] || []).length;
  for (const [topic, c] of Object.entries(exp.counts)) check(count(topic) === c, `${topic}: ${count(topic)} messages, the publisher reported ${c}`);
  // Clouds: the same points as the ros2 file's PointCloud2 of the same run.
  const cdr = (await readAll(cdrPath)).msgs;
  const f = (o, k) => o[k] !== undefined ? o[k] : o[k.replace(/_([a-z])/g, (_, c) => c.toUpperCase())];
  for (const topic of ["/pitsense/cloud/assembled", "/pitsense/cloud/conditioned"]) {
    const P = byTopic[topic] || [], C = cdr.filter((m) => m.topic === topic).map((m) => m.decode());
    let ok = 0;
    for (let i = 0; i < Math.min(P.length, C.length); i++) {
      const p = P[i].v, c = C[i], data = f(p, "data"), stride = f(p, "point_stride");
      const np = data.length / stride, nc = c.width * c.height;
      const fx = f(p, "fields").find((e) => e.name === "x"), cx = c.fields.find((e) => e.name === "x");
      const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
      const cv = new DataView(c.data.buffer, c.data.byteOffset, c.data.byteLength);
      const same3 = [0, 4, 8].every((d) => dv.getFloat32(fx.offset + d, true) === cv.getFloat32(cx.offset + d, true)) &&
        [0, 4, 8].every((d) => dv.getFloat32((np - 1) * stride + fx.offset + d, true) === cv.getFloat32((nc - 1) * c.point_step + cx.offset + d, true));
      const ts = f(p, "timestamp");
      if (f(p, "frame_id") === "site" && Number.isInteger(np) && np === nc && same3 &&
          Number(ts.seconds) === c.header.stamp.sec && ts.nanos === c.header.stamp.nanosec) ok++;
    }
    check(P.length === C.length && ok === P.length && P.length > 0,
      `${topic}: ${ok}/${P.length} foxglove.PointCloud = the ros2 file's PointCloud2 (count, stamp, first and last point)`);
  }
  const tfs = byTopic["/tf_static"] || [];
  check(tfs.length === 1, `/tf_static: ${tfs.length} message`);
  if (tfs.length) {
    const got = {};
    for (const t of tfs[0].v.transforms) got[f(t, "child_frame_id")] = t;
    for (const [child, w] of Object.entries(exp.tf_static)) {
      const t = got[child];
      const v = t && [t.translation.x || 0, t.translation.y || 0, t.translation.z || 0, t.rotation.x || 0, t.rotation.y || 0, t.rotation.z || 0, t.rotation.w || 0];
      check(t && f(t, "parent_frame_id") === "base_link" && v.every((x, i) => Math.abs(x - w[i]) < 1e-12),
        `/tf_static FrameTransform base_link -> ${child} = configured mount`);
    }
  }
  const poses = byTopic["/pitsense/pose"] || [];
  check(poses.length > 0 && poses.every((p) => f(p.v, "frame_id") === "site"), `/pitsense/pose: ${poses.length} foxglove.PoseInFrame in frame site`);
}

(async () => {
  const [mode, ...a] = process.argv.slice(2);
  if (mode === "live") await live(a[0], a[1]);
  else if (mode === "protobuf") await protobufFile(a[0], a[1], a[2]);
  else if (mode === "same") await same(a[0], a[1], a[2]);
  else if (mode === "pick") await pick(a[0], a[1], Number(a[2]));
  else if (mode === "prefix") await prefix(a[0], a[1], a[2], Number(a[3]));
  else throw new Error(`unknown mode ${mode}`);
  if (failures) { console.log(`${failures} check(s) failed`); process.exit(1); }
})().catch((e) => { console.log("FAIL " + (e.stack || e)); process.exit(1); });
