// Shared helpers of the gateway test clients: a @foxglove/ws-protocol client on the `ws`
// package, and protobufjs types built from the schema the server advertised (nothing here
// knows the .proto files: the FileDescriptorSet in the advertise is the only source).
import wsProtocol from "@foxglove/ws-protocol";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

export function connect(url) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const info = new Promise((resolve, reject) => {
    client.on("serverInfo", resolve);
    client.on("error", reject);
  });
  const channels = new Promise((resolve) => client.on("advertise", resolve));
  return { ws, client, info, channels };
}

const typeCache = new Map();
export function typeOf(channel) {
  if (channel.encoding !== "protobuf" || channel.schemaEncoding !== "protobuf") {
    throw new Error(`channel ${channel.topic}: encoding ${channel.encoding}/${channel.schemaEncoding}`);
  }
  const key = channel.schemaName + ":" + channel.schema;
  if (!typeCache.has(key)) {
    const set = descriptor.FileDescriptorSet.decode(Buffer.from(channel.schema, "base64"));
    const root = protobuf.Root.fromDescriptor(set);
    typeCache.set(key, root.lookupType(channel.schemaName));
  }
  return typeCache.get(key);
}

export function decode(channel, data) {
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  return typeOf(channel).decode(bytes);
}

export function arg(name, fallback) {
  const i = process.argv.indexOf("--" + name);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

export function deadline(seconds, what) {
  return setTimeout(() => {
    console.log(`FAIL timeout after ${seconds} s: ${what}`);
    process.exit(1);
  }, seconds * 1000);
}

// A field of a decoded message: protobufjs keeps the .proto's snake_case names when the type
// comes from a descriptor (Root.fromDescriptor), camelCase otherwise; accept both.
export function field(m, snake) {
  if (m[snake] !== undefined) return m[snake];
  return m[snake.replace(/_([a-z])/g, (_, c) => c.toUpperCase())];
}

// Points of a decoded foxglove.PointCloud as [x, y, z] (float32 fields, little-endian).
export function points(pc, max) {
  const f = (n) => pc.fields.find((e) => e.name === n);
  const fx = f("x"), fy = f("y"), fz = f("z");
  const stride = field(pc, "point_stride");
  const dv = new DataView(pc.data.buffer, pc.data.byteOffset, pc.data.byteLength);
  const n = Math.floor(pc.data.byteLength / stride);
  const out = [];
  for (let i = 0; i < Math.min(n, max); ++i) {
    out.push([dv.getFloat32(i * stride + fx.offset, true), dv.getFloat32(i * stride + fy.offset, true),
              dv.getFloat32(i * stride + fz.offset, true)]);
  }
  return { count: n, first: out, types: [fx.type, fy.type, fz.type] };
}
