// Benchmark side of tests/bench/gateway: K Foxglove clients in one process subscribe to the
// cloud channel and measure, per message, receive time - Message Data timestamp (the feed puts
// the publish time there, via header.stamp). Prints one JSON line with rates and latencies.
//   node bench_clients.mjs --url ws://127.0.0.1:P --clients K --count N --timeout-s S
import { arg, connect } from "./lib.mjs";

const url = arg("url"), k = Number(arg("clients", "1")), count = Number(arg("count", "40"));
const topic = arg("topic", "/pitsense/cloud/conditioned");
const timeout = Number(arg("timeout-s", "120"));
const nowNs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));
const clients = [];
for (let i = 0; i < k; ++i) clients.push(Object.assign(connect(url), { lat: [], bytes: 0, first: null, last: null }));
await Promise.all(clients.map(async (c) => {
  const ch = (await c.channels).find((x) => x.topic === topic);
  const sub = c.client.subscribe(ch.id);
  c.client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (subscriptionId !== sub) return;
    const t = nowNs();
    c.lat.push(Number(t - timestamp) / 1e6);
    c.bytes += data.byteLength;
    if (c.first === null) c.first = t;
    c.last = t;
  });
}));
console.log("READY");
const t0 = Date.now();
while (clients.some((c) => c.lat.length < count) && Date.now() - t0 < timeout * 1000) await new Promise((r) => setTimeout(r, 50));
await new Promise((r) => setTimeout(r, 300));
const all = clients.flatMap((c) => c.lat.slice(1)).sort((a, b) => a - b);  // the first may be latched
const q = (p) => all.length ? all[Math.min(all.length - 1, Math.floor(p * all.length))] : NaN;
const per = clients.map((c) => (c.lat.length > 1 ? (c.lat.length - 1) / (Number(c.last - c.first) / 1e9) : 0));
const mb = clients.reduce((a, c) => a + c.bytes, 0) / 1e6;
const span = Math.max(...clients.map((c) => Number(c.last - c.first) / 1e9));
console.log(JSON.stringify({
  clients: k, received_min: Math.min(...clients.map((c) => c.lat.length)), expected: count,
  rate_hz_min: Math.min(...per), rate_hz_mean: per.reduce((a, b) => a + b, 0) / k,
  aggregate_MBps: mb / span, p50_ms: q(0.5), p99_ms: q(0.99), max_ms: all[all.length - 1] }));
process.exit(0);
