#!/bin/sh
# pitsense-recorder has no config file: --validate prints what it would record (exit 0), and
# refuses --config and a missing --out (exit 2).   recorder_validate.sh PITSENSE_RECORDER
r="$1"
out=$("$r" --validate --out /nonexistent/rec --lidars a,b --no-pcd) || { echo "FAIL: --validate exited $?"; exit 1; }
want='pitsense-recorder: valid (LiDARs a,b -> /nonexistent/rec, no PCD)'
[ "$out" = "$want" ] || { echo "FAIL: got '$out', want '$want'"; exit 1; }
"$r" --validate --out /tmp/x --config f.yaml; rc=$?
[ $rc -eq 2 ] || { echo "FAIL: --config gave exit $rc, want 2"; exit 1; }
"$r" --validate; rc=$?
[ $rc -eq 2 ] || { echo "FAIL: no --out gave exit $rc, want 2"; exit 1; }
echo "ok"
