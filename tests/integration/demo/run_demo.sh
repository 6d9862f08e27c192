#!/usr/bin/env bash
# A short demo (one sweep of the paper scene on simulated time) through every service as its own
# process over DDS, then checks: the demo exits 0 (every process started and stopped cleanly),
# a conditioned cloud arrived, every object's height error is within the paper's 50 mm, the
# compression ratio at 100 mm voxels is of the paper's order (10.7 % there; we accept 3-30 %),
# and no process of the run is left behind.
set -euo pipefail
bin="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
cd "$src"
rc=0
timeout 240 "$bin/pitsense" demo --scene deploy/scenes/paper.yaml --duration 20 --no-night \
  --out "$out" > "$out/demo.log" 2>&1 || rc=$?
tail -n 15 "$out/demo.log"
pattern="pitsense-(sim|timesync|pose|assembler|conditioner|recorder) .*$out"
if pgrep -f -- "$pattern" > /dev/null; then
  echo "FAIL: processes left behind:"; pgrep -af -- "$pattern"; pkill -9 -f -- "$pattern" || true
  exit 1
fi
[[ $rc -eq 0 ]] || { echo "FAIL: pitsense demo exited $rc"; exit 1; }
python3 - "$out/report.json" <<'PY'
import json, sys
rep = json.load(open(sys.argv[1]))
ok = True
def check(cond, msg):
    global ok
    print(("ok   " if cond else "FAIL ") + msg)
    ok &= bool(cond)
check(rep.get("sweeps", 0) >= 1, f"conditioned sweeps: {rep.get('sweeps')}")
for o in rep.get("objects", []):
    e = o.get("error_mm")
    check(e is not None and abs(e) <= 50.0,
          f"{o['name']}: true {o['true_m']} m, measured {o.get('measured_m')} m, error {e} mm (|e| <= 50)")
check(len(rep.get("objects", [])) == 6, "six objects reported")
c100 = [c for c in rep.get("compression", []) if abs(c["voxel_m"] - 0.10) < 1e-9]
check(c100 and 0.03 <= c100[0]["ratio"] <= 0.30, f"compression at 100 mm: {c100[0]['ratio'] if c100 else None}")
for key in ("interpolation", "latency_ms", "pose", "timesync"):
    check(key in rep, f"report has '{key}'")
s = rep.get("objects_summary", {}).get("conditioned", {})
print(f"summary: mean |error| {s.get('mean_abs_error_mm')} mm, max {s.get('max_abs_error_mm')} mm")
sys.exit(0 if ok else 1)
PY
