#!/bin/sh
# Runs fastddsgen, retrying up to 3 times: Debian's fastddsgen 2.3 sometimes dies with
# "NullPointerException ... project is null" (seen once in CI while another fastddsgen ran).
# usage: fastddsgen-retry.sh FASTDDSGEN LOGFILE ARGS...
gen="$1"; log="$2"; shift 2
for attempt in 1 2 3; do
  if "$gen" "$@" > "$log" 2>&1; then exit 0; fi
  echo "fastddsgen failed (attempt $attempt): $(tail -n 1 "$log")" >&2
  sleep 1
done
cat "$log" >&2
exit 1
