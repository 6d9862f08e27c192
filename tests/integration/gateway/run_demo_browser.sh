#!/usr/bin/env bash
# The browser view against a running demo: `pitsense demo --gateway 127.0.0.1:P --linger 90` (the
# whole pipeline, every service its own process, plus the gateway), headless Chromium opens
# http://127.0.0.1:P/ while the pipeline is up, and the screenshot's pixels are checked
# (browser_check.mjs). The page must draw exactly the point count of the last conditioned cloud
# the demo's recorder received (clouds.csv), so the view is the demo's cloud, not any cloud.
# SIGTERM then ends the linger, and the demo must exit 0 (every process stopped cleanly).
#   run_demo_browser.sh BIN_DIR SOURCE_DIR WORK_DIR
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
client="$src/tests/integration/gateway/client"
[[ -d "$client/node_modules" ]] || { echo "SKIP: $client/node_modules missing (npm_ci.sh)"; exit 77; }
chrome=$(command -v chromium || command -v chromium-browser || true)
[[ -n "$chrome" ]] || { echo "SKIP: chromium not installed (deploy/install-deps.sh)"; exit 77; }
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
(cd "$src" && exec "$bin/pitsense-demo" --scene deploy/scenes/paper.yaml --duration 17 --no-night --no-report \
   --domain $(( 150 + ($$ % 80) )) --gateway "127.0.0.1:$port" --linger 300 --out "$work/demo") > "$work/demo.log" 2>&1 &
demo=$!
trap 'kill -TERM $demo 2>/dev/null; timeout 30 tail --pid=$demo -f /dev/null; kill -KILL $demo 2>/dev/null' EXIT
# Bounded: the first pass's clouds are all conditioned when the demo says it stays up.
for _ in $(seq 1 1200); do
  grep -q "the pipeline stays up" "$work/demo.log" && break
  kill -0 $demo 2>/dev/null || break
  sleep 0.1
done
grep -q "the pipeline stays up" "$work/demo.log" || { echo "FAIL the demo never reached its linger"; tail -30 "$work/demo.log"; exit 1; }
points=$(awk -F, '$1 == "conditioned" { n = $4 } END { print n }' "$work/demo/clouds.csv")
[[ -n "$points" && "$points" -gt 0 ]] || { echo "FAIL no conditioned cloud in clouds.csv"; exit 1; }
echo "demo up, gateway on port $port, last conditioned cloud $points points"
rc=0
timeout 200 node "$client/browser_check.mjs" --chrome "$chrome" --url "http://127.0.0.1:$port/" \
  --out "$work/screenshot.png" --profile "$work/chrome-profile" --timeout-s 180 --points "$points" || rc=1
kill -TERM $demo
timeout 60 tail --pid=$demo -f /dev/null
wait $demo; drc=$?
trap - EXIT
echo "demo exit $drc"; tail -5 "$work/demo.log"
[[ $drc -eq 0 ]] || { echo "FAIL the demo did not stop cleanly after SIGTERM in its linger"; rc=1; }
grep -q "gateway stopped: exit code 0" "$work/demo.log" || { echo "FAIL the gateway did not stop cleanly"; rc=1; }
[[ $rc -ne 0 ]] && { echo "FAIL"; exit 1; }
echo "PASS"
