// Headless Chromium (Debian's package) opens the gateway's page, waits (bounded) until the page
// has decoded a cloud and drawn frames, takes a screenshot over the DevTools protocol and
// checks its pixels: the cloud's height colours must cover the view, not only the axes.
//   node browser_check.mjs --chrome PATH --url http://127.0.0.1:P/ --out shot.png --profile DIR
import { spawn } from "node:child_process";
import fs from "node:fs";
import { PNG } from "pngjs";
import WebSocket from "ws";
import { arg, deadline } from "./lib.mjs";

const chrome = arg("chrome"), url = arg("url"), out = arg("out"), profile = arg("profile");
deadline(Number(arg("timeout-s", "60")), "browser check");
const proc = spawn(chrome, [
  "--headless=new", "--no-sandbox", "--no-first-run", "--no-default-browser-check",
  "--disable-extensions", "--disable-background-networking", "--disable-dev-shm-usage",
  "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
  "--window-size=960,720", `--user-data-dir=${profile}`, "--remote-debugging-port=0",
  "about:blank"], { stdio: ["ignore", "ignore", "pipe"] });
process.on("exit", () => { try { proc.kill("SIGKILL"); } catch {} });
const devtools = await new Promise((resolve, reject) => {
  let err = "";
  proc.stderr.on("data", (d) => {
    err += d;
    const m = err.match(/DevTools listening on (ws:\/\/\S+)/);
    if (m) resolve(m[1]);
  });
  proc.on("exit", (c) => reject(new Error(`chromium exited ${c}: ${err.slice(-2000)}`)));
});
const ws = new WebSocket(devtools, { perMessageDeflate: false, maxPayload: 256 * 1024 * 1024 });
await new Promise((r, j) => { ws.on("open", r); ws.on("error", j); });
let nextId = 1;
const pending = new Map();
ws.on("message", (raw) => {
  const m = JSON.parse(raw);
  if (m.id && pending.has(m.id)) { pending.get(m.id)(m); pending.delete(m.id); }
  if (m.method === "Runtime.consoleAPICalled") console.log("page console:", m.params.args.map((a) => a.value).join(" "));
  if (m.method === "Runtime.exceptionThrown") console.log("page exception:", JSON.stringify(m.params.exceptionDetails).slice(0, 500));
});
function cdp(method, params = {}, sessionId) {
  const id = nextId++;
  ws.send(JSON.stringify({ id, method, params, sessionId }));
  return new Promise((resolve, reject) => pending.set(id, (m) => m.error ? reject(new Error(`${method}: ${m.error.message}`)) : resolve(m.result)));
}
const { targetId } = await cdp("Target.createTarget", { url: "about:blank" });
const { sessionId } = await cdp("Target.attachToTarget", { targetId, flatten: true });
await cdp("Runtime.enable", {}, sessionId);
await cdp("Page.enable", {}, sessionId);
await cdp("Page.navigate", { url }, sessionId);
const evaluate = async (expr) => (await cdp("Runtime.evaluate", { expression: expr, returnByValue: true }, sessionId)).result.value;
let state = null;
for (let i = 0; i < 400; ++i) {  // bounded: 400 x 100 ms
  state = await evaluate("({clouds: window.pitsenseClouds || 0, points: window.pitsensePoints || 0, frames: window.pitsenseFrames || 0, hud: (document.getElementById('hud') || {}).textContent})");
  if (state && state.clouds >= 1 && state.frames >= 10) break;
  await new Promise((r) => setTimeout(r, 100));
}
console.log("page state", JSON.stringify(state));
if (!state || state.clouds < 1) { console.log("FAIL the page decoded no cloud"); process.exit(1); }
await new Promise((r) => setTimeout(r, 500));
const shot = await cdp("Page.captureScreenshot", { format: "png" }, sessionId);
fs.writeFileSync(out, Buffer.from(shot.data, "base64"));
const png = PNG.sync.read(Buffer.from(shot.data, "base64"));
// Pixels: background is #101418; "coloured" = saturated (max - min channel > 60) and bright.
const bins = new Array(6).fill(0);
let coloured = 0;
for (let i = 0; i < png.width * png.height; ++i) {
  const r = png.data[4 * i], g = png.data[4 * i + 1], b = png.data[4 * i + 2];
  const mx = Math.max(r, g, b), mn = Math.min(r, g, b);
  if (mx - mn <= 60 || mx < 90) continue;
  ++coloured;
  let h;  // hue sector 0..5
  if (mx === r) h = ((g - b) / (mx - mn) + 6) % 6; else if (mx === g) h = (b - r) / (mx - mn) + 2; else h = (r - g) / (mx - mn) + 4;
  ++bins[Math.floor(h) % 6];
}
const total = png.width * png.height;
const hues = bins.filter((n) => n > 200).length;
console.log(`screenshot ${png.width}x${png.height}: ${coloured} coloured pixels (${(100 * coloured / total).toFixed(1)} %), hue sectors ${JSON.stringify(bins)}, ${hues} with > 200 px; page points ${state.points}`);
const errors = [];
if (state.points !== Number(arg("points", state.points))) errors.push(`page drew ${state.points} points`);
if (coloured < 0.05 * total) errors.push("fewer than 5 % of the pixels carry cloud colours");
if (hues < 3) errors.push("fewer than 3 hue sectors: no colour-by-height ramp visible");
if (errors.length) { console.log("FAIL " + errors.join("; ") + ` (screenshot ${out})`); process.exit(1); }
console.log(`OK the page shows the cloud (screenshot ${out})`);
process.exit(0);
