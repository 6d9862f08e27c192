#!/usr/bin/env bash
# run_capture.sh BIN_DIR SOURCE_DIR WORK_DIR
# 1. `pitsense demo --capture`: the paper scene for 8 s, timesync and pose record their raw inputs.
# 2. `pitsense demo --replay-raw`: the same services fed by pitsense-replay-raw instead of the sim.
# 3. The assembled and conditioned clouds of both runs are compared byte for byte.
# 4. Bad captures: a file cut inside its last record is played up to the cut (with a warning);
#    a flipped byte is refused with the file and byte offset, exit 2, before anything is sent.
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cd "$src"
dom=$(( 160 + ($$ % 40) )); base=$(( 24000 + ($$ % 200) * 10 ))
common=(--scene deploy/scenes/paper.yaml --duration 8 --port-base "$base" --no-report)
fail() { echo "FAIL: $*"; exit 1; }
timeout 120 "$bin/pitsense" demo "${common[@]}" --out "$work/live" --domain "$dom" --capture "$work/raw" \
  > "$work/live.log" 2>&1 || { tail -20 "$work/live.log"; fail "live run"; }
ls "$work/raw"/sync.pscap "$work/raw"/gnss.pscap >/dev/null || fail "no capture files"
timeout 120 "$bin/pitsense" demo "${common[@]}" --out "$work/replay" --domain "$((dom + 1))" \
  --replay-raw "$work/raw" > "$work/replay.log" 2>&1 || { tail -20 "$work/replay.log"; fail "replay run"; }
grep "sent" "$work/replay/logs/sim.log"
n=0
for f in "$work"/live/assembled-*.pcd "$work"/live/conditioned-*.pcd; do
  g="$work/replay/$(basename "$f")"
  [[ -f "$g" ]] || fail "$(basename "$f"): no such cloud in the replay"
  cmp -s "$f" "$g" || fail "$(basename "$f") differs: $(cmp "$f" "$g" | head -1)"
  n=$((n + 1))
done
(( n >= 2 )) || fail "only $n clouds to compare"
[[ $(ls "$work"/replay/*.pcd | wc -l) -eq $n ]] || fail "the replay has other clouds than the live run"
echo "identical: $n clouds"

# A capture cut inside its last record: played up to the cut, with a warning.
mkdir -p "$work/cut" "$work/bad"
sz=$(stat -c %s "$work/raw/gnss.pscap")
head -c $((sz - 7)) "$work/raw/gnss.pscap" > "$work/cut/gnss.pscap"
timeout 60 "$bin/pitsense" replay-raw "$work/cut" --rate 50 --map gnss=127.0.0.1:$((base + 9)) \
  > "$work/cut.log" 2>&1 || { cat "$work/cut.log"; fail "cut capture: exit $?"; }
grep -q "cut short at byte" "$work/cut.log" || { cat "$work/cut.log"; fail "no warning for the cut"; }
# A flipped payload byte: refused with the byte offset, exit 2.
cp "$work/raw/gnss.pscap" "$work/bad/gnss.pscap"
printf '\xff' | dd of="$work/bad/gnss.pscap" bs=1 seek=200 conv=notrunc status=none
timeout 60 "$bin/pitsense" replay-raw "$work/bad" --map gnss=127.0.0.1:$((base + 9)) > "$work/bad.log" 2>&1
rc=$?
[[ $rc -eq 2 ]] || { cat "$work/bad.log"; fail "corrupt capture: exit $rc, expected 2"; }
grep -qE "gnss.pscap: byte [0-9]+: record CRC mismatch \[bad_crc\]" "$work/bad.log" || { cat "$work/bad.log"; fail "no byte offset"; }
grep -q "sent" "$work/bad.log" && fail "records were sent from a corrupt capture"
cat "$work/bad.log"
echo "PASS"
