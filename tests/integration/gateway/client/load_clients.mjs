// Fault and load: N Foxglove clients at once on the cloud channel, one of which stops reading
// its socket after subscribing (its TCP window fills). The others must keep receiving at the
// publish rate, and the gateway's resident memory must stay bounded; both are printed.
//   node load_clients.mjs --url ws://127.0.0.1:P --clients 20 --seconds 8 --gateway-pid PID --rate-hz 4
import fs from "node:fs";
import { arg, connect, decode, deadline } from "./lib.mjs";

const url = arg("url"), n = Number(arg("clients", "20")), seconds = Number(arg("seconds", "8"));
const gwPid = arg("gateway-pid"), rate = Number(arg("rate-hz", "4")), queueMiB = Number(arg("queue-mib", "32"));
const topic = "/pitsense/cloud/conditioned";
deadline(seconds + 60, "load test");

const rssMiB = () => {
  const m = fs.readFileSync(`/proc/${gwPid}/status`, "utf8").match(/VmRSS:\s+(\d+) kB/);
  return m ? Number(m[1]) / 1024 : NaN;
};
const rssStart = rssMiB();
const clients = [];
for (let i = 0; i < n; ++i) {
  const c = connect(url);
  c.count = 0; c.bytes = 0; c.firstAt = null; c.stalled = i === 0;
  clients.push(c);
}
let diagChannel = null, lastDiag = null;
await Promise.all(clients.map(async (c, i) => {
  const list = await c.channels;
  const ch = list.find((x) => x.topic === topic);
  if (!ch) throw new Error("no channel " + topic);
  const sub = c.client.subscribe(ch.id);
  if (i === 1) {  // one reader also watches the gateway's own counters
    diagChannel = list.find((x) => x.topic === "/pitsense/diagnostics");
    const ds = c.client.subscribe(diagChannel.id);
    c.client.on("message", ({ subscriptionId, data }) => {
      if (subscriptionId !== ds) return;
      const s = decode(diagChannel, data);
      if (s.name === "pitsense-gateway") lastDiag = Object.fromEntries(s.values.map((v) => [v.key, v.value]));
    });
  }
  c.client.on("message", ({ subscriptionId, data }) => {
    if (subscriptionId !== sub) return;
    c.count += 1; c.bytes += data.byteLength;
    if (c.firstAt === null) c.firstAt = Date.now();
    if (c.stalled && c.count === 1) c.ws._socket.pause();  // never reads again
  });
}));
// Wait (bounded) until every reader has its first cloud, then measure a fixed window.
for (let i = 0; i < 300 && clients.some((c) => !c.stalled && c.firstAt === null); ++i) await new Promise((r) => setTimeout(r, 100));
const base = clients.map((c) => c.count);
const t0 = Date.now();
let rssMax = rssMiB(), rssMid = NaN;
const samples = [];
while (Date.now() - t0 < seconds * 1000) {
  await new Promise((r) => setTimeout(r, 200));
  const r = rssMiB();
  samples.push(r);
  rssMax = Math.max(rssMax, r);
  if (Number.isNaN(rssMid) && Date.now() - t0 >= seconds * 500) rssMid = r;
}
const elapsed = (Date.now() - t0) / 1000;
const rssEnd = rssMiB();
const rates = clients.map((c, i) => (c.count - base[i]) / elapsed);
const readers = rates.filter((_, i) => !clients[i].stalled);
const minRate = Math.min(...readers), meanRate = readers.reduce((a, b) => a + b, 0) / readers.length;
console.log(`clients ${n} (1 never reading), window ${elapsed.toFixed(1)} s, published ${rate} Hz of ~1 MB clouds`);
console.log(`reader rates [Hz]: min ${minRate.toFixed(2)} mean ${meanRate.toFixed(2)} max ${Math.max(...readers).toFixed(2)}; stalled client got ${clients[0].count} message(s) before it stopped reading`);
console.log(`gateway RSS [MiB]: start ${rssStart.toFixed(1)}, mid ${rssMid.toFixed(1)}, end ${rssEnd.toFixed(1)}, max ${rssMax.toFixed(1)}`);
const shown = lastDiag ? Object.fromEntries(Object.entries(lastDiag).filter(([k]) => /^(clients_connected|clients_accepted|messages_|bytes_dropped|broadcasts_dropped)/.test(k))) : null;
console.log(`gateway counters: ${JSON.stringify(shown)}`);
const errors = [];
if (minRate < 0.75 * rate) errors.push(`a reader got ${minRate.toFixed(2)} Hz < 75 % of ${rate} Hz`);
// Budget: the stalled client's queue (queue_max_bytes + one cloud), a cloud per reader in
// flight, and 48 MiB for allocator slack and the DDS reader's buffers.
const bound = rssStart + queueMiB + 1 + n * 1 + 48;
if (rssMax > bound) errors.push(`RSS max ${rssMax.toFixed(1)} MiB > bound ${bound.toFixed(1)} MiB`);
if (rssEnd - rssMid > 16) errors.push(`RSS still growing: ${rssMid.toFixed(1)} -> ${rssEnd.toFixed(1)} MiB in the second half`);
if (!lastDiag || Number(lastDiag.messages_dropped_slow_client) <= 0) errors.push("no message dropped for the stalled client (counter messages_dropped_slow_client)");
if (errors.length) { console.log("FAIL " + errors.join("; ")); process.exit(1); }
console.log(`OK readers at full rate, RSS bounded (max ${rssMax.toFixed(1)} MiB <= ${bound.toFixed(1)} MiB)`);
process.exit(0);
