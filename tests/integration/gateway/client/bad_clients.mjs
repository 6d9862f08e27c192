// Bad input: clients that send garbage (not HTTP; not JSON; unknown op; a binary frame),
// an oversize frame, or never finish the handshake (half-open: silent TCP, a partial HTTP
// request). Each must be disconnected by the gateway, and counted in its diagnostics (read from
// its own /pitsense/diagnostics channel); afterwards a normal client still works.
//   node bad_clients.mjs --url ws://127.0.0.1:P --port P
import net from "node:net";
import WebSocket from "ws";
import { arg, connect, decode, deadline } from "./lib.mjs";

const url = arg("url"), port = Number(arg("port"));
deadline(Number(arg("timeout-s", "60")), "bad clients");

// Resolves with how long the server took to close the connection (bounded by `limitMs`).
function tcpCase(name, payload, limitMs) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    const s = net.connect(port, "127.0.0.1", () => { if (payload) s.write(payload); });
    s.on("data", () => {});
    const timer = setTimeout(() => { s.destroy(); resolve({ name, closed: false }); }, limitMs);
    s.on("close", () => { clearTimeout(timer); resolve({ name, closed: true, ms: Date.now() - t0 }); });
    s.on("error", () => {});
  });
}
function wsCase(name, send, limitMs) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    const ws = new WebSocket(url, ["foxglove.websocket.v1"], { maxPayload: 64 << 20 });
    const timer = setTimeout(() => { ws.terminate(); resolve({ name, closed: false }); }, limitMs);
    ws.on("open", () => send(ws));
    ws.on("close", () => { clearTimeout(timer); resolve({ name, closed: true, ms: Date.now() - t0 }); });
    ws.on("error", () => {});
  });
}
const random = Buffer.alloc(4096);
for (let i = 0; i < random.length; ++i) random[i] = (i * 7919 + 13) & 0xff;
const cases = await Promise.all([
  tcpCase("garbage bytes instead of HTTP", random, 5000),
  tcpCase("half-open: TCP connect, nothing sent", null, 5000),
  tcpCase("half-open: partial HTTP upgrade request", "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n", 5000),
  wsCase("text frame that is not JSON", (ws) => ws.send("hello, gateway"), 5000),
  wsCase("unknown op", (ws) => ws.send(JSON.stringify({ op: "selfDestruct" })), 5000),
  wsCase("binary frame", (ws) => ws.send(Buffer.from([1, 0, 0, 0, 0])), 5000),
  wsCase("oversize text frame (1 MiB)", (ws) => ws.send("x".repeat(1 << 20)), 5000),
]);
for (const c of cases) console.log(`${c.closed ? "disconnected" : "STILL OPEN  "} after ${c.ms ?? "-"} ms: ${c.name}`);
const errors = cases.filter((c) => !c.closed).map((c) => `not disconnected: ${c.name}`);

// The gateway survives: a normal client gets serverInfo, the channels, and its counters.
const { client, info, channels } = connect(url);
await info;
const list = await channels;
const diag = list.find((c) => c.topic === "/pitsense/diagnostics");
const sub = client.subscribe(diag.id);
const counters = await new Promise((resolve) => {
  client.on("message", ({ subscriptionId, data }) => {
    if (subscriptionId !== sub) return;
    const s = decode(diag, data);
    if (s.name !== "pitsense-gateway") return;
    const v = Object.fromEntries(s.values.map((e) => [e.key, Number(e.value)]));
    if (v.clients_rejected_garbage >= 4 && v.clients_rejected_oversize >= 1 && v.clients_rejected_handshake_timeout >= 2) resolve({ v, level: s.level, message: s.message });
  });
  setTimeout(() => resolve(null), 8000);
});
if (!counters) errors.push("gateway diagnostics never counted 4 garbage, 1 oversize and 2 handshake timeouts");
else {
  const v = counters.v;
  console.log(`gateway diagnostics: level ${counters.level} "${counters.message}"; garbage ${v.clients_rejected_garbage}, oversize ${v.clients_rejected_oversize}, handshake timeouts ${v.clients_rejected_handshake_timeout}`);
  if (counters.level !== 1) errors.push(`diagnostics level ${counters.level}, want WARN (1)`);
}
if (errors.length) { console.log("FAIL " + errors.join("; ")); process.exit(1); }
console.log("OK every bad client was disconnected and counted; the gateway still serves");
process.exit(0);
