#!/usr/bin/env bash
# /tf_static reaches a late joiner: pitsense-assembler (shipped config) publishes its mounts once
# at start; 3 s later tf-probe subscribes (transient local) and must get base_link -> lidar_left
# and lidar_right with the configured mount (xyz [0 0 2], rpy [90 0 +-45]; known-answer
# quaternions). Run for both vendor pairs given as arguments.
#   run_tf_static.sh BIN_DIR SOURCE_DIR WORK_DIR PUB_VENDOR SUB_VENDOR
set -uo pipefail
bin="$1"; src="$2"; work="$3"; pubv="$4"; subv="$5"
rm -rf "$work"; mkdir -p "$work"
export PITSENSE_DOMAIN=$(( 100 + ($$ % 100) ))
pid=""
cleanup() { [[ -n "$pid" ]] && { kill -TERM "$pid" 2>/dev/null; timeout 10 tail --pid="$pid" -f /dev/null; kill -KILL "$pid" 2>/dev/null; }; }
trap cleanup EXIT
"$bin/pitsense-assembler" --dds "$pubv" --config "$src/deploy/config/assembler.yaml" > "$work/assembler.log" 2>&1 & pid=$!
for _ in $(seq 1 100); do grep -q running "$work/assembler.log" && break; sleep 0.1; done
grep -q running "$work/assembler.log" || { echo "FAIL: assembler did not start"; cat "$work/assembler.log"; exit 1; }
sleep 3   # the one sample was sent long before the subscriber exists
timeout 30 "$bin/tf-probe" --dds "$subv" --timeout 15 > "$work/tf.txt" 2> "$work/probe.err"
rc=$?
cat "$work/tf.txt" "$work/probe.err"
[[ $rc -eq 0 ]] || { echo "FAIL: tf-probe rc $rc"; exit 1; }
# w = x = cos(22.5 deg) sin(45 deg), y = z = +-sin(22.5 deg) sin(45 deg)
python3 - "$work/tf.txt" <<'PY' || exit 1
import math, sys
rows = [l.split() for l in open(sys.argv[1])]
a = math.cos(math.radians(22.5)) * math.sqrt(0.5); b = math.sin(math.radians(22.5)) * math.sqrt(0.5)
want = {"lidar_left": (0, 0, 2, a, b, b, a), "lidar_right": (0, 0, 2, a, -b, -b, a)}
got = {r[1]: tuple(map(float, r[2:9])) for r in rows if r[0] == "base_link"}
assert len(rows) == 2 and set(got) == set(want), rows
for k, w in want.items():
    assert all(abs(g - x) < 1e-12 for g, x in zip(got[k], w)), (k, got[k], w)
print("transforms match the configured mounts")
PY
echo PASS
