#!/usr/bin/env bash
# Installs the test clients' npm packages (client/package-lock.json) when node_modules is
# missing or older than the lock. The CTest fixture every gateway test requires.
#   npm_ci.sh SOURCE_DIR
set -uo pipefail
dir="$1/tests/integration/gateway/client"
command -v node >/dev/null && command -v npm >/dev/null || { echo "SKIP: node/npm not installed"; exit 77; }
if [[ -d "$dir/node_modules" && "$dir/node_modules/.package-lock.json" -nt "$dir/package-lock.json" ]]; then
  echo "node_modules up to date"; exit 0
fi
cd "$dir" && timeout 240 npm ci --no-audit --no-fund --loglevel=error || {
  echo "SKIP: npm ci failed (is the npm registry reachable?)"; exit 77; }
echo "npm ci done"
