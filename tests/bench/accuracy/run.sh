#!/usr/bin/env bash
# Accuracy benchmark (issue 21): the full pipeline (`pitsense demo`, every service its own process
# over DDS) on a family of random scenes (`pitsense sim --random-scene SEED`), then one table
# over all of them (tests/bench/accuracy/summarize.py): raw and conditioned height error per
# object by range bin and LiDAR mode next to the error that sampling alone allows, far-field
# ground retention per range ring, rain droplets removed. Numbers, not pass/fail.
# Usage: tests/bench/accuracy/run.sh [BIN_DIR] [--seeds N] [--first S] [--out DIR]
#          [--duration-cap S] [--jobs J] [--config-dir DIR] [--bounds]
#   --duration-cap S  random scenes short enough for S seconds of simulated time (CI: ~25)
#   --config-dir DIR  service config templates for `pitsense demo` (default deploy/config), e.g.
#                     to compare two chains on the same scenes
#   --bounds          exit 1 when the loose CI bounds (summarize.py --bounds) are not met
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="$root/build/bin"
if [[ $# -gt 0 && "$1" != --* ]]; then bin="$1"; shift; fi
seeds=30 first=1 out="$root/out/accuracy" cap="" bounds="" jobs=1 cfg=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --first) first="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --duration-cap) cap="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --config-dir) cfg=(--config-dir "$2"); shift 2 ;;
    --bounds) bounds="--bounds"; shift ;;
    *) echo "usage: $0 [BIN_DIR] [--seeds N] [--first S] [--out DIR] [--duration-cap S] [--jobs J] [--config-dir DIR] [--bounds]" >&2; exit 2 ;;
  esac
done
[[ -x "$bin/pitsense" ]] || { echo "missing $bin/pitsense (build first)" >&2; exit 2; }
[[ "$seeds" =~ ^[0-9]+$ && "$first" =~ ^[0-9]+$ && "$jobs" =~ ^[1-9][0-9]*$ ]] || {
  echo "--seeds, --first and --jobs take non-negative integers" >&2; exit 2; }
mkdir -p "$out"
run_one() {  # seed -> out/seed-N (scene.yaml, the demo's output, demo.log)
  local seed=$1 d="$out/seed-$1"
  rm -rf "$d"; mkdir -p "$d"
  local gen=("$bin/pitsense" sim --random-scene "$seed" --out "$d/scene.yaml")
  [[ -n "$cap" ]] && gen+=(--duration-cap "$cap")
  if ! "${gen[@]}" >"$d/demo.log" 2>&1; then echo "seed $seed: scene generation failed"; return; fi
  local t0=$SECONDS
  # The demo's own timeouts bound it; the outer timeout only guards against a hang.
  timeout 1800 "$bin/pitsense" demo --scene "$d/scene.yaml" --out "$d/run" --no-night "${cfg[@]}" \
    >>"$d/demo.log" 2>&1
  local rc=$?
  echo "$rc" >"$d/exit_code"
  echo "seed $seed: demo exit $rc in $((SECONDS - t0)) s ($(grep -m1 -o 'conditions: [a-z]*' "$d/scene.yaml" || true))"
}
pids=()
for ((s = first; s < first + seeds; ++s)); do
  run_one "$s" &
  pids+=($!)
  if ((${#pids[@]} >= jobs)); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p"; done
# Debian's python3 (python3-matplotlib from install-deps.sh) for the plot, not a user's pyenv.
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
"$py" "$here/summarize.py" "$out" $bounds
