#!/usr/bin/env bash
# Soak: the full pipeline (pitsense demo: sim -> timesync, pose -> assembler -> conditioner ->
# recorder, every service its own process over DDS) on the paper scene (two LiDARs at 0.1667 deg,
# 25 Hz, 5 echoes) at 2x the sensor rate (simulated time played at --speed 2), plain or secure.
# Samples RSS and CPU of every service each second; prints what was lost (frames in = frames
# assembled; sweeps assembled = conditioned = recorded; conditioner queue drops), RSS growth per
# hour after a warm-up, cloud latency p50/p99 (last frame of a sweep -> its conditioned cloud,
# both at the recorder) per minute, CPU per service.
# Numbers, not pass/fail, unless --check (the short CI version: loose bounds, see below).
# --faults (root, ip, nft): the pipeline runs in a network namespace of its own; from 30 % to
# 40 % of the wall time 10 % of the synchronizer's UDP datagrams (the LiDAR frames) are dropped on
# its loopback, and at 60 % the assembler is killed with SIGKILL (the demo's supervisor restarts
# it). Printed: what was lost where (frames sent, dropped on the link, counted lost by timesync,
# assembled; sweeps cut by the kill), and how long the recovery took (kill -> restart -> the first
# cloud, and the first sweep assembled wholly by the new process).
#   run.sh [BIN_DIR] [--secure] [--duration S] [--speed X] [--out DIR] [--check] [--faults]
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="$root/build/bin"; secure=0; duration=1200; speed=2; out=""; check=0; faults=0
[[ $# -gt 0 && "$1" != --* ]] && { bin="$1"; shift; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --secure) secure=1; shift ;;
    --duration) duration="$2"; shift 2 ;;
    --speed) speed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --check) check=1; shift ;;
    --faults) faults=1; shift ;;
    *) echo "run.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
tag=$([[ $secure -eq 1 ]] && echo secure || echo plain)
[[ $faults -eq 1 ]] && tag="$tag-faults"
out="${out:-$root/out/soak-$tag}"
rm -rf "$out"; mkdir -p "$out"
args=(--scene "$root/deploy/scenes/paper.yaml" --out "$out/run" --duration "$duration" --speed "$speed"
      --no-night --no-report)
[[ $secure -eq 1 ]] && args+=(--secure)
echo "soak ($tag): $duration s simulated at x$speed, output $out"
ns=(); port_base=23400
if [[ $faults -eq 1 ]]; then
  if [[ $(id -u) -ne 0 ]] || ! command -v ip >/dev/null || ! command -v nft >/dev/null; then
    echo "run.sh: --faults needs root, ip and nft" >&2; exit 2
  fi
  netns="pitsense-soak-$$"
  ip netns add "$netns" && ip netns exec "$netns" ip link set lo up || { echo "run.sh: cannot create netns $netns" >&2; exit 2; }
  trap 'ip netns del "$netns" 2>/dev/null' EXIT
  ns=(ip netns exec "$netns")
  args+=(--port-base "$port_base")   # the synchronizer's frames go to 127.0.0.1:$port_base
fi
(cd "$root" && exec "${ns[@]}" "$bin/pitsense-demo" "${args[@]}") > "$out/demo.log" 2>&1 &
demo=$!
now_ns() { date +%s%N; }
wall=$(awk -v d="$duration" -v s="$speed" 'BEGIN { printf "%d", d / s }')
loss_on=$(( wall * 30 / 100 )); loss_off=$(( wall * 40 / 100 )); kill_at=$(( wall * 60 / 100 ))
faults_file="$out/faults.txt"; : > "$faults_file"
t0s=$SECONDS
samples="$out/samples.csv"
limit=$(awk -v d="$duration" -v s="$speed" 'BEGIN { printf "%d", d / s * 2 + 240 }')   # bounded
# RSS and CPU ticks of the demo's children every second, from /proc (one process, no forks:
# the sampling keeps its 1 s period on a loaded machine)
python3 - "$demo" "$samples" "$limit" <<'PY' &
import os, sys, time
demo, path, limit = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
t0 = time.monotonic()
with open(path, "w") as f:
    f.write("t_s,name,pid,rss_kb,cpu_ticks\n")
    while time.monotonic() - t0 < limit and os.path.exists(f"/proc/{demo}"):
        t = time.monotonic() - t0
        for p in os.listdir("/proc"):
            if not p.isdigit(): continue
            try:
                st = open(f"/proc/{p}/stat").read()
                fields = st[st.rindex(")") + 2:].split()
                if int(fields[1]) != demo: continue   # ppid
                name = st[st.index("(") + 1:st.rindex(")")]
                rss = next(l.split()[1] for l in open(f"/proc/{p}/status") if l.startswith("VmRSS:"))
                f.write(f"{t:.2f},{name},{p},{rss},{int(fields[11]) + int(fields[12])}\n")
            except (OSError, ValueError, StopIteration, IndexError):
                continue
        f.flush()
        time.sleep(max(0.0, 1.0 - (time.monotonic() - t0 - t)))
PY
sampler=$!
for _ in $(seq 1 "$limit"); do
  kill -0 $demo 2>/dev/null || break
  if [[ $faults -eq 1 ]]; then
    el=$(( SECONDS - t0s ))
    if [[ $el -ge $loss_on && ! -e "$out/.loss_on" ]]; then
      touch "$out/.loss_on"
      "${ns[@]}" nft -f - <<NFT
table inet soak {
  chain in { type filter hook input priority 0; udp dport $port_base numgen random mod 100 < 10 counter drop; }
}
NFT
      echo "loss_on_ns $(now_ns)" >> "$faults_file"
    fi
    if [[ $el -ge $loss_off && -e "$out/.loss_on" && ! -e "$out/.loss_off" ]]; then
      touch "$out/.loss_off"
      echo "loss_off_ns $(now_ns)" >> "$faults_file"
      echo "loss_dropped $("${ns[@]}" nft list table inet soak | awk '/counter packets/ {for (i = 1; i <= NF; ++i) if ($i == "packets") print $(i + 1)}')" >> "$faults_file"
      "${ns[@]}" nft delete table inet soak
    fi
    if [[ $el -ge $kill_at && ! -e "$out/.killed" ]]; then
      touch "$out/.killed"
      victim=$(ps -o pid=,comm= --ppid $demo | awk '$2 ~ /^pitsense-assem/ {print $1}')
      if [[ -n "$victim" ]]; then
        echo "kill_ns $(now_ns)" >> "$faults_file"; kill -9 $victim
      fi
    fi
  fi
  sleep 1
done
if kill -0 $demo 2>/dev/null; then echo "soak: the demo did not end in $limit s, stopping it"; kill -TERM $demo; fi
wait $demo; rc=$?
wait $sampler
echo "demo exit $rc"
[[ $faults -eq 1 && $rc -eq 1 ]] && echo "(expected with --faults: the demo counts the assembler's restart as a process failure)"
python3 - "$out" "$duration" "$speed" "$check" "$tag" "$faults" <<'PY'
import csv, os, re, struct, sys, statistics
out, duration, speed, check, tag = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1", sys.argv[5]
faults = sys.argv[6] == "1"
run = os.path.join(out, "run")
tck = os.sysconf("SC_CLK_TCK")
S = {}
for r in csv.DictReader(open(os.path.join(out, "samples.csv"))):
    S.setdefault((r["name"], int(r["pid"])), []).append((float(r["t_s"]), int(r["rss_kb"]), int(r["cpu_ticks"])))
S = {(f"{n} (pid {p})" if sum(1 for m, _ in S if m == n) > 1 else n): v for (n, p), v in S.items()}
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
swp = len(re.findall(r"^pitsense-assembler: sweep \d+ \(", asm, re.M))   # every lifetime of the assembler
crec, cpub, cdrop = num(r"clouds received (\d+)", cond), num(r"published (\d+), rejected", cond), num(r"dropped (\d+)", cond)
rows = list(csv.DictReader(open(os.path.join(run, "clouds.csv")))) if os.path.exists(os.path.join(run, "clouds.csv")) else []
rec_a = sum(1 for r in rows if r["kind"] == "assembled"); rec_c = sum(1 for r in rows if r["kind"] == "conditioned")
frames_rec = max(0, sum(1 for _ in open(os.path.join(run, "frames.csv"))) - 1) if os.path.exists(os.path.join(run, "frames.csv")) else 0
print(f"SOAK {tag}: {duration:.0f} s simulated at x{speed:g}")
print(f"  frames: received by the assembler {fr}, assembled {fa}" + (" (its last lifetime)" if faults else "") + f", recorded {frames_rec}")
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
if faults:
    F = {}
    for line in open(os.path.join(out, "faults.txt")):
        k, _, v = line.partition(" ")
        F[k] = v.strip()
    sim = log("sim")
    sent = num(r"done: (\d+) LiDAR frames", sim)
    ts_lost = sum(int(x) for x in re.findall(r"lost (\d+)", ts.strip().splitlines()[-1])) if ts.strip() else None
    print("  faults:")
    if "loss_on_ns" in F:
        lo, hi = int(F["loss_on_ns"]), int(F.get("loss_off_ns", "0")) or (1 << 62)
        in_win = sum(1 for f in frames if lo <= f[1] <= hi)
        print(f"    10 % loss window {(hi - lo) / 1e9:.1f} s: datagrams dropped on the link {F.get('loss_dropped', '?')}; "
              f"frames sent by the simulator {sent}, counted lost by timesync {ts_lost}, published {frames_rec} "
              f"(published inside the window {in_win})")
    # Frames inside no recorded sweep: a sweep's time span is [stamp, stamp + largest time_offset].
    iv = sorted((int(k), int(k) + int(v * 1e9)) for k, v in spans.items())
    starts = [a for a, _ in iv]
    def covered(t):
        i = bisect.bisect_right(starts, t) - 1
        return i >= 0 and t <= iv[i][1] + 50_000_000   # a frame's stamp is its first beam: 50 ms slack
    orphan = [f for f in frames if not covered(f[0])]
    print(f"    frames in no recorded assembled cloud: {len(orphan)} of {len(frames)}")
    if "kill_ns" in F:
        k = int(F["kill_ns"])
        near = [f for f in orphan if abs(f[1] - k) < 60e9]
        demo_log = open(os.path.join(out, "demo.log"), errors="replace").read()
        restart = re.findall(r"assembler exited: ([^;]*); restart", demo_log)
        after = sorted((int(r["recv_utc_ns"]), r) for r in rows if r["kind"] == "assembled" and int(r["recv_utc_ns"]) > k)
        partial = re.findall(r"\(partial: begins at the first frame after start-up", asm)
        print(f"    assembler SIGKILL: supervisor saw {restart[0] if restart else 'no exit'}; frames of the cut sweep lost "
              f"(published within 60 s of the kill, in no cloud): {len(near)}; partial sweeps in the log {len(partial)}")
        if after:
            print(f"    recovery: kill -> first assembled cloud at the recorder {(after[0][0] - k) / 1e9:.2f} s"
                  + (f", -> first sweep assembled wholly by the new process {(after[1][0] - k) / 1e9:.2f} s" if len(after) > 1 else ""))
print("  per process: RSS start/end after warm-up [MB], growth [MB/h] (least squares after the warm-up; over the"
      " second half of the run, where a heap that only reached its high-water mark has stopped), CPU [% of one core]")
for name, v in sorted(S.items()):
    if len(v) < 3 or not name.startswith("pitsense"): continue
    t_end = v[-1][0]
    warm = [x for x in v if x[0] >= min(60.0, 0.3 * t_end)] or v
    ts_, rs = [x[0] for x in warm], [x[1] / 1024 for x in warm]
    def growth(ts_, rs):   # [MB/h] least-squares slope
        if len(ts_) < 3 or ts_[-1] <= ts_[0]: return 0.0
        mt, mr = statistics.fmean(ts_), statistics.fmean(rs)
        return sum((a - mt) * (b - mr) for a, b in zip(ts_, rs)) / sum((a - mt) ** 2 for a in ts_) * 3600
    slope = growth(ts_, rs)
    half = [x for x in v if x[0] >= 0.5 * t_end]
    slope2 = growth([x[0] for x in half], [x[1] / 1024 for x in half])
    cpu = (v[-1][2] - v[0][2]) / tck / max(1e-9, v[-1][0] - v[0][0]) * 100
    print(f"    {name:22s} {rs[0]:8.1f} {rs[-1]:8.1f} {slope:10.1f} {slope2:10.1f} {cpu:8.1f}")
if check:
    # the short CI version: nothing lost, and a loose latency bound (a loaded 2-core machine)
    if lat and pct(lat, .99) > 20000: problems.append(f"latency p99 {pct(lat, .99):.0f} ms > 20 s")
    if problems:
        print("FAIL: " + "; ".join(problems)); sys.exit(1)
    print("PASS")
elif problems:
    print("  LOST: " + "; ".join(problems))
PY
