#!/usr/bin/env bash
# Soak: the full pipeline (pitsense demo: sim -> timesync, pose -> assembler -> conditioner ->
# recorder, every service its own process over DDS) on the paper scene (two LiDARs at 0.1667 deg,
# 25 Hz, 5 echoes) at 2x the sensor rate (simulated time played at --speed 2), plain or secure.
# Samples RSS and CPU of every service each second; prints what was lost (frames in = frames
# assembled; sweeps assembled = conditioned = recorded; conditioner queue drops), RSS growth per
# hour after a warm-up, cloud latency p50/p99 (last frame of a sweep -> its conditioned cloud,
# both at the recorder) per minute, CPU per service.
# Numbers, not pass/fail, unless --check (the short CI version: loose bounds, see below).
#   run.sh [BIN_DIR] [--secure] [--duration S] [--speed X] [--out DIR] [--check]
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="$root/build/bin"; secure=0; duration=600; speed=2; out=""; check=0
[[ $# -gt 0 && "$1" != --* ]] && { bin="$1"; shift; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --secure) secure=1; shift ;;
    --duration) duration="$2"; shift 2 ;;
    --speed) speed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --check) check=1; shift ;;
    *) echo "run.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
tag=$([[ $secure -eq 1 ]] && echo secure || echo plain)
out="${out:-$root/out/soak-$tag}"
rm -rf "$out"; mkdir -p "$out"
args=(--scene "$root/deploy/scenes/paper.yaml" --out "$out/run" --duration "$duration" --speed "$speed"
      --no-night --no-report)
[[ $secure -eq 1 ]] && args+=(--secure)
echo "soak ($tag): $duration s simulated at x$speed, output $out"
(cd "$root" && exec "$bin/pitsense-demo" "${args[@]}") > "$out/demo.log" 2>&1 &
demo=$!
samples="$out/samples.csv"
echo "t_s,name,pid,rss_kb,cpu_ticks" > "$samples"
t0=$(date +%s.%N)
limit=$(awk -v d="$duration" -v s="$speed" 'BEGIN { printf "%d", d / s * 2 + 240 }')   # bounded
for _ in $(seq 1 "$limit"); do
  kill -0 $demo 2>/dev/null || break
  now=$(date +%s.%N)
  for p in $(ps -o pid= --ppid $demo 2>/dev/null); do
    [[ -r /proc/$p/stat ]] || continue
    name=$(cat /proc/$p/comm 2>/dev/null) || continue
    rss=$(awk '/^VmRSS:/ {print $2}' /proc/$p/status 2>/dev/null)
    ticks=$(awk '{print $14 + $15}' /proc/$p/stat 2>/dev/null)
    [[ -n "$rss" && -n "$ticks" ]] && echo "$(awk -v a="$now" -v b="$t0" 'BEGIN {printf "%.2f", a - b}'),$name,$p,$rss,$ticks" >> "$samples"
  done
  sleep 1
done
if kill -0 $demo 2>/dev/null; then echo "soak: the demo did not end in $limit s, stopping it"; kill -TERM $demo; fi
wait $demo; rc=$?
echo "demo exit $rc"
python3 - "$out" "$duration" "$speed" "$check" "$tag" <<'PY'
import csv, os, re, struct, sys, statistics
out, duration, speed, check, tag = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1", sys.argv[5]
run = os.path.join(out, "run")
tck = os.sysconf("SC_CLK_TCK")
S = {}
for r in csv.DictReader(open(os.path.join(out, "samples.csv"))):
    S.setdefault(r["name"], []).append((float(r["t_s"]), int(r["rss_kb"]), int(r["cpu_ticks"])))
def log(name):
    p = os.path.join(run, "logs", name + ".log")
    return open(p, errors="replace").read() if os.path.exists(p) else ""
def num(pat, text):
    m = re.findall(pat, text)
    return int(m[-1]) if m else None
problems = []
asm = log("assembler"); cond = log("conditioner"); ts = log("timesync")
m = re.findall(r"frames (\d+)/(\d+) assembled", asm)
fa, fr = (int(m[-1][0]), int(m[-1][1])) if m else (None, None)
swp = num(r"sweeps published (\d+)", asm)
crec, cpub, cdrop = num(r"clouds received (\d+)", cond), num(r"published (\d+), rejected", cond), num(r"dropped (\d+)", cond)
rows = list(csv.DictReader(open(os.path.join(run, "clouds.csv")))) if os.path.exists(os.path.join(run, "clouds.csv")) else []
rec_a = sum(1 for r in rows if r["kind"] == "assembled"); rec_c = sum(1 for r in rows if r["kind"] == "conditioned")
frames_rec = max(0, sum(1 for _ in open(os.path.join(run, "frames.csv"))) - 1) if os.path.exists(os.path.join(run, "frames.csv")) else 0
print(f"SOAK {tag}: {duration:.0f} s simulated at x{speed:g}")
print(f"  frames: received by the assembler {fr}, assembled {fa}, recorded {frames_rec}")
print(f"  sweeps: assembled {swp}, conditioner received {crec}, conditioned {cpub}, dropped {cdrop}; recorded {rec_a} assembled, {rec_c} conditioned")
if fa is None or fa != fr: problems.append(f"frames assembled {fa} != received {fr}")
if not swp or not (swp == crec == cpub == rec_a == rec_c): problems.append("sweep counts differ along the chain")
if cdrop: problems.append(f"{cdrop} clouds dropped by the conditioner queue")
# Latency of a sweep: from the arrival (at the recorder, same clock) of the last frame inside the
# sweep to the arrival of its conditioned cloud: assembler + conditioner + bus, independent of
# whether the simulator kept its pace on a loaded machine (its effective speed is printed).
# A sweep's end is its stamp (first point) + the largest time_offset of its points (recorded PCD).
def span_s(path):
    try:
        b = open(path, "rb").read()
        pos = b.find(b"\nDATA ")
        end = b.find(b"\n", pos + 1)
        hdr = b[:end].decode("ascii", "replace").splitlines()
        get = lambda k: next(l.split()[1:] for l in hdr if l.startswith(k + " "))
        fields, size, count = get("FIELDS"), [int(x) for x in get("SIZE")], [int(x) for x in get("COUNT")]
        k = fields.index("time_offset")
        off = sum(sz * c for sz, c in zip(size[:k], count[:k]))
        step = sum(sz * c for sz, c in zip(size, count))
        n = (len(b) - end - 1) // step
        return max((struct.unpack_from("<f", b, end + 1 + i * step + off)[0] for i in range(n)), default=0.0)
    except (OSError, ValueError, StopIteration, struct.error):
        return 0.0
spans = {r["stamp_ns"]: span_s(os.path.join(run, f"assembled-{int(r['index']):04d}.pcd")) for r in rows if r["kind"] == "assembled"}
import bisect
frames = []
if os.path.exists(os.path.join(run, "frames.csv")):
    frames = sorted((int(r["stamp_ns"]), int(r["recv_utc_ns"])) for r in csv.DictReader(open(os.path.join(run, "frames.csv"))))
fst = [f[0] for f in frames]
last_rx = []   # running max of frame arrival, by stamp
for f in frames: last_rx.append(max(f[1], last_rx[-1] if last_rx else 0))
if len(frames) > 1:
    print(f"  source: frames arrived at x{(frames[-1][0] - frames[0][0]) / max(1, frames[-1][1] - frames[0][1]):.2f} of simulated time (asked x{speed:g})")
cond = [r for r in rows if r["kind"] == "conditioned"]
lat, cond_l = [], []
for r in cond:
    end = int(r["stamp_ns"]) + int(spans.get(r["stamp_ns"], 0.0) * 1e9)
    i = bisect.bisect_right(fst, end) - 1
    if i >= 0:
        lat.append((int(r["recv_utc_ns"]) - last_rx[i]) / 1e6)
        cond_l.append(r)
def pct(v, q): v = sorted(v); return v[min(len(v) - 1, int(len(v) * q))] if v else float("nan")
print(f"  latency last frame of a sweep -> its conditioned cloud (at the recorder): p50 {pct(lat, .5):.0f} ms, p99 {pct(lat, .99):.0f} ms, max {max(lat, default=0):.0f} ms over {len(lat)} sweeps")
per_min = {}
t_first = min((int(r["recv_steady_ns"]) for r in rows), default=0)
for r, l in zip(cond_l, lat):
    per_min.setdefault(int((int(r["recv_steady_ns"]) - t_first) / 60e9), []).append(l)
for k in sorted(per_min):
    print(f"    minute {k}: p50 {pct(per_min[k], .5):.0f} ms, p99 {pct(per_min[k], .99):.0f} ms ({len(per_min[k])} sweeps)")
print("  per process: RSS start/end after warm-up [MB], growth [MB/h] (least squares), CPU [% of one core]")
for name, v in sorted(S.items()):
    if len(v) < 3 or not name.startswith("pitsense"): continue
    t_end = v[-1][0]
    warm = [x for x in v if x[0] >= min(60.0, 0.3 * t_end)] or v
    ts_, rs = [x[0] for x in warm], [x[1] / 1024 for x in warm]
    slope = 0.0
    if len(warm) >= 3 and ts_[-1] > ts_[0]:
        mt, mr = statistics.fmean(ts_), statistics.fmean(rs)
        slope = sum((a - mt) * (b - mr) for a, b in zip(ts_, rs)) / sum((a - mt) ** 2 for a in ts_) * 3600
    cpu = (v[-1][2] - v[0][2]) / tck / max(1e-9, v[-1][0] - v[0][0]) * 100
    print(f"    {name:22s} {rs[0]:8.1f} {rs[-1]:8.1f} {slope:10.1f} {cpu:8.1f}")
if check:
    # the short CI version: nothing lost, and a loose latency bound (a loaded 2-core machine)
    if lat and pct(lat, .99) > 20000: problems.append(f"latency p99 {pct(lat, .99):.0f} ms > 20 s")
    if problems:
        print("FAIL: " + "; ".join(problems)); sys.exit(1)
    print("PASS")
elif problems:
    print("  LOST: " + "; ".join(problems))
PY
