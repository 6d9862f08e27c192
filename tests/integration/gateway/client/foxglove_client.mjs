// A Foxglove WebSocket client (@foxglove/ws-protocol) that subscribes to a cloud channel and
// decodes the foxglove.PointCloud with protobufjs from the advertised schema, then compares the
// point count and the first points with the DDS sample the test published.
//   node foxglove_client.mjs --url ws://127.0.0.1:P --topic T --points N --first "x y z ..."
import { arg, connect, decode, deadline, field, points } from "./lib.mjs";

const url = arg("url"), topic = arg("topic"), want = Number(arg("points"));
const first = arg("first").trim().split(/\s+/).map(Number);
deadline(Number(arg("timeout-s", "30")), "no cloud on " + topic);
const { client, info, channels } = connect(url);
const si = await info;
console.log(`serverInfo name=${si.name} capabilities=${JSON.stringify(si.capabilities)}`);
const list = await channels;
for (const c of list) console.log(`advertise ${c.id} ${c.topic} ${c.schemaName} schema ${c.schema.length} chars`);
const ch = list.find((c) => c.topic === topic);
if (!ch || ch.schemaName !== "foxglove.PointCloud") {
  console.log(`FAIL no foxglove.PointCloud channel ${topic}`);
  process.exit(1);
}
const sub = client.subscribe(ch.id);
client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (subscriptionId !== sub) return;
  const pc = decode(ch, data);
  const p = points(pc, first.length / 3);
  console.log(`cloud frame=${field(pc, "frame_id")} stamp=${pc.timestamp.seconds}.${pc.timestamp.nanos} log_time=${timestamp} ` +
              `stride=${field(pc, "point_stride")} fields=${pc.fields.map((f) => `${f.name}:${f.offset}:${f.type}`).join(",")} ` +
              `points=${p.count}`);
  const errors = [];
  if (field(pc, "frame_id") !== "site") errors.push(`frame_id ${field(pc, "frame_id")}, published site`);
  if (field(pc, "point_stride") !== 16) errors.push(`point_stride ${field(pc, "point_stride")}, published 16`);
  if (p.count !== want) errors.push(`point count ${p.count}, published ${want}`);
  if (p.types.some((t) => t !== 7)) errors.push(`x y z types ${p.types}, want FLOAT32 = 7`);
  for (let i = 0; i < first.length; ++i) {
    const got = p.first[Math.floor(i / 3)][i % 3];
    if (Math.fround(first[i]) !== got) errors.push(`point ${Math.floor(i / 3)} coord ${i % 3}: ${got}, published ${first[i]}`);
  }
  console.log(`first points ${JSON.stringify(p.first)}`);
  if (errors.length) {
    console.log("FAIL " + errors.join("; "));
    process.exit(1);
  }
  console.log(`OK ${p.count} points, first ${p.first.length} match the DDS sample`);
  process.exit(0);
});
