#!/usr/bin/env bash
# Gateway benchmark (deploy/bench.sh gateway): 1 MB clouds (62500 points x 16 B) published over
# DDS at a fixed rate, received by 1, 5 and 20 Foxglove WebSocket clients through
# pitsense-gateway and, in the same run, by a plain DDS subscriber (pitsense-bus-probe). Prints
# throughput and latency (receive time - publish time) for both paths; the gateway's added
# latency is the difference. Numbers, not pass/fail.
#   run.sh BIN_DIR SOURCE_DIR [RATE_HZ] [COUNT]
set -uo pipefail
bin="$1"; src="$2"; rate="${3:-10}"; count="${4:-60}"
client="$src/tests/integration/gateway/client"
"$src/tests/integration/gateway/npm_ci.sh" "$src" >/dev/null || { echo "npm packages missing"; exit 1; }
work=$(mktemp -d); pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; rm -rf "$work"; }
trap cleanup EXIT
export PITSENSE_DOMAIN=$(( 150 + ($$ % 80) ))
sed -e "s/^bind: .*/bind: 127.0.0.1:0/" "$src/deploy/config/gateway.yaml" > "$work/gateway.yaml"
"$bin/pitsense-gateway" --config "$work/gateway.yaml" > "$work/gateway.log" 2>&1 & gw=$!; pids+=($gw)
for _ in $(seq 1 100); do
  port=$(sed -n 's#.*serving http://127.0.0.1:\([0-9]*\)/.*#\1#p' "$work/gateway.log" | head -1)
  [[ -n "$port" ]] && break; sleep 0.1
done
echo "gateway bench: 1 MB clouds at $rate Hz, $count per run, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
printf '%-8s %-28s %-34s %s\n' clients "DDS (bus probe) MB/s p50/p99" "gateway per client Hz min/mean, MB/s" "gateway p50/p99/max ms (added p50)"
for k in 1 5 20; do
  "$bin/pitsense-bus-probe" sub --kind bench --bytes 1000000 --count "$count" \
    --topic /pitsense/cloud/conditioned --timeout-s 120 > "$work/probe.log" 2>&1 & probe=$!
  node "$client/bench_clients.mjs" --url "ws://127.0.0.1:$port" --clients "$k" --count "$count" \
    --timeout-s 120 > "$work/clients.log" 2>&1 & nodec=$!
  for _ in $(seq 1 100); do grep -q READY "$work/clients.log" && break; sleep 0.1; done
  "$bin/pitsense-gateway-feed" --points 62500 --count "$count" --rate-hz "$rate" --wait-readers 2 \
    --timeout-s 30 > "$work/feed.log" 2>&1
  wait "$probe"; wait "$nodec"
  dds=$(grep -o 'throughput_MBps=[0-9.]* p50_ms=[0-9.]* p99_ms=[0-9.]*' "$work/probe.log" || echo "FAILED: $(tail -1 "$work/probe.log")")
  js=$(grep '^{' "$work/clients.log" || echo '{}')
  python3 - "$k" "$dds" "$js" <<'PY'
import json, re, sys
k, dds, js = sys.argv[1], sys.argv[2], json.loads(sys.argv[3] or "{}")
m = re.findall(r"=([0-9.]+)", dds)
d = f"{float(m[0]):7.1f} {float(m[1]):7.2f}/{float(m[2]):7.2f}" if len(m) == 3 else dds
if js:
  g = f"{js['rate_hz_min']:5.2f}/{js['rate_hz_mean']:5.2f}, {js['aggregate_MBps']:6.1f} (got >= {js['received_min']}/{js['expected']})"
  added = f"({js['p50_ms'] - float(m[1]):+.2f})" if len(m) == 3 else ""
  l = f"{js['p50_ms']:.2f}/{js['p99_ms']:.2f}/{js['max_ms']:.2f} {added}"
else:
  g, l = "FAILED", ""
print(f"{k:<8} {d:<28} {g:<34} {l}")
PY
done
kill -TERM "$gw"; timeout 10 tail --pid="$gw" -f /dev/null; echo "gateway: $(grep -o "stopped;.*" "$work/gateway.log")"
