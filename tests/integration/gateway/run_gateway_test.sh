#!/usr/bin/env bash
# Gateway integration tests: pitsense-gateway + pitsense-gateway-feed (DDS publisher) as
# separate processes on an isolated DDS domain, clients on loopback; every wait is bounded and
# every process started here is ended here, by its PID.
#   run_gateway_test.sh MODE BIN_DIR SOURCE_DIR WORK_DIR
# MODE: client  — @foxglove/ws-protocol client decodes the cloud with the advertised schema
#       browser — headless Chromium renders the page; the screenshot's pixels are checked
#       load    — 20 clients, one never reading; rates and gateway RSS printed and bounded
#       bad     — garbage, oversize, half-open clients: disconnected, counted, gateway survives
set -uo pipefail
mode="$1"; bin="$2"; src="$3"; work="$4"
rm -rf "$work"; mkdir -p "$work"
client="$src/tests/integration/gateway/client"
[[ -d "$client/node_modules" ]] || { echo "SKIP: $client/node_modules missing (npm_ci.sh)"; exit 77; }
export PITSENSE_DOMAIN=$(( 150 + ($$ % 80) ))
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; for p in "${pids[@]}"; do timeout 10 tail --pid="$p" -f /dev/null 2>/dev/null; kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT

# The load test gives each client an 8 MiB budget, so the stalled client reaches it within
# seconds (the shipped 32 MiB would take the whole window at 4 MB/s).
queue_bytes=33554432; [[ "$mode" == load ]] && queue_bytes=8388608
sed -e "s/^bind: .*/bind: 127.0.0.1:0/" \
    -e "s/^diagnostics_period_s: .*/diagnostics_period_s: 0.2/" \
    -e "s/^  handshake_timeout_s: .*/  handshake_timeout_s: 1/" \
    -e "s/^  idle_timeout_s: .*/  idle_timeout_s: 30/" \
    -e "s/^  queue_max_bytes: .*/  queue_max_bytes: $queue_bytes/" \
    "$src/deploy/config/gateway.yaml" > "$work/gateway.yaml"
"$bin/pitsense-gateway" --config "$work/gateway.yaml" > "$work/gateway.log" 2>&1 & gw=$!; pids+=($gw)
port=""
for _ in $(seq 1 100); do
  port=$(sed -n 's#.*serving http://127.0.0.1:\([0-9]*\)/.*#\1#p' "$work/gateway.log" | head -1)
  [[ -n "$port" ]] && break
  kill -0 "$gw" 2>/dev/null || break
  sleep 0.1
done
[[ -n "$port" ]] || { echo "FAIL gateway did not start"; cat "$work/gateway.log"; exit 1; }
echo "gateway pid $gw on port $port (domain $PITSENSE_DOMAIN)"
url="ws://127.0.0.1:$port"
rc=0
case "$mode" in
  client)
    # One cloud of 5000 points; the client subscribes, then the feed publishes.
    "$bin/pitsense-gateway-feed" --points 5000 --count 3 --rate-hz 2 --wait-readers 1 --timeout-s 20 \
      > "$work/feed.log" 2>&1 & feed=$!; pids+=($feed)
    for _ in $(seq 1 200); do grep -q '^SAMPLE 0 ' "$work/feed.log" && break; sleep 0.1; done
    first=$(sed -n 's/^SAMPLE 0 points [0-9]* first \(.*\) stamp_ns .*/\1/p' "$work/feed.log")
    [[ -n "$first" ]] || { echo "FAIL feed published nothing"; cat "$work/feed.log"; exit 1; }
    timeout 60 node "$client/foxglove_client.mjs" --url "$url" --topic /pitsense/cloud/conditioned \
      --points 5000 --first "$first" --timeout-s 30 || rc=1
    ;;
  browser)
    chrome=$(command -v chromium || command -v chromium-browser || true)
    [[ -n "$chrome" ]] || { echo "SKIP: chromium not installed (deploy/install-deps.sh)"; exit 77; }
    "$bin/pitsense-gateway-feed" --points 40000 --count 60 --rate-hz 2 --pose --wait-readers 1 \
      --timeout-s 20 > "$work/feed.log" 2>&1 & pids+=($!)
    timeout 90 node "$client/browser_check.mjs" --chrome "$chrome" --url "http://127.0.0.1:$port/" \
      --out "$work/screenshot.png" --profile "$work/chrome-profile" --timeout-s 60 || rc=1
    ;;
  load)
    "$bin/pitsense-gateway-feed" --points 62500 --count 40 --rate-hz 4 --pose --wait-readers 1 \
      --timeout-s 20 > "$work/feed.log" 2>&1 & pids+=($!)
    timeout 90 node "$client/load_clients.mjs" --url "$url" --port "$port" --clients 20 \
      --seconds 8 --gateway-pid "$gw" --rate-hz 4 --queue-mib 8 || rc=1
    ;;
  bad)
    timeout 90 node "$client/bad_clients.mjs" --url "$url" --port "$port" --timeout-s 60 || rc=1
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac
kill -0 "$gw" 2>/dev/null || { echo "FAIL gateway died"; rc=1; }
cleanup; pids=()
echo "--- gateway log (tail)"; tail -15 "$work/gateway.log"
[[ $rc -ne 0 ]] && { echo "FAIL"; exit 1; }
echo "PASS"
