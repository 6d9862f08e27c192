#!/usr/bin/env bash
# Container bad input: each of these must end the container within seconds with a non-zero
# exit code and an error in its log that names the cause, never a silent hang:
#   - the config folder not mounted (every service with a --config: exit 2, "FILE: cannot open file")
#   - the recorder's output folder not writable (read-only root, no volume: exit 1, names the folder)
#   - CYCLONEDDS_URI naming an XML that is not there (exit 2, bad_dds_xml, names the path)
#   - a Cyclone peer that does not resolve (exit 1, bad_dds_xml, names the peer), and the
#     restart policy acts on it: --restart on-failure:2 runs it three times, then leaves it exited.
#   test_bad_input.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / podman)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/ctlib.sh"
ct_init "$1" "$2" "$3"
ct_images
ct_network_up
ct_configs
fail=0

# expect NAME RC REGEX SECONDS podman-run-args...: runs detached, waits, checks code and log
expect() {
  local name="$1" want="$2" re="$3" secs="$4"; shift 4
  local t0 rc; t0=$(mh_now_ms)
  podman run -d --name "$name" --network "$CT_NET" "$@" > /dev/null 2> "$MH_WORK/$name.run.err" \
    || { echo "FAIL: podman run $name: $(cat "$MH_WORK/$name.run.err")"; fail=1; return; }
  CT_MADE+=("$name")
  rc=$(ct_exit_code "$name" "$secs")
  podman logs "$name" > "$MH_WORK/$name.log" 2>&1
  local msg; msg=$(grep -m1 -E "$re" "$MH_WORK/$name.log")
  echo "FIGURE bad_input.$name: exit $rc after $(( $(mh_now_ms) - t0 )) ms: ${msg:-<no matching line>}"
  if [[ "$rc" == 124 ]]; then echo "FAIL: $name still running after $secs s (silent hang)"; fail=1; fi
  [[ "$rc" == "$want" ]] || { echo "FAIL: $name exited $rc, want $want"; tail -3 "$MH_WORK/$name.log"; fail=1; }
  [[ -n "$msg" ]] || { echo "FAIL: $name's log lacks /$re/:"; tail -3 "$MH_WORK/$name.log"; fail=1; }
}

site=(-e CYCLONEDDS_URI=file:///etc/pitsense/dds/cyclonedds-site.xml)
for s in timesync pose assembler conditioner; do
  expect "$CT_PREFIX-noconfig-$s" 2 "/etc/pitsense/config/$s.yaml: cannot open file" 15 \
    "${site[@]}" -v "$MH_WORK/dds:/etc/pitsense/dds:ro" "$PITSENSE_IMAGE" "$s" --config "/etc/pitsense/config/$s.yaml"
done
expect "$CT_PREFIX-noclouds-recorder" 1 "/var/lib/pitsense/clouds" 15 --read-only --read-only-tmpfs=false \
  "${site[@]}" -v "$MH_WORK/dds:/etc/pitsense/dds:ro" "$PITSENSE_PCD_IMAGE" recorder --out /var/lib/pitsense/clouds
expect "$CT_PREFIX-wrongxml" 2 "bad_dds_xml.*|/etc/pitsense/dds/cyclonedds-sight.xml" 15 \
  -e CYCLONEDDS_URI=file:///etc/pitsense/dds/cyclonedds-sight.xml $(ct_mounts | sed 's/-e CYCLONEDDS_URI=[^ ]*//') \
  "$PITSENSE_IMAGE" assembler --config /etc/pitsense/config/assembler.yaml

# a peer by a name that does not resolve (a container or host that is not there)
sed "s|<Peer address=\"${CT_IP[recorder]}\"/>|<Peer address=\"recorder.pitsense.invalid\"/>|" \
  "$MH_WORK/dds/cyclonedds-site.xml" > "$MH_WORK/dds/cyclonedds-badpeer.xml"
grep -q recorder.pitsense.invalid "$MH_WORK/dds/cyclonedds-badpeer.xml" || { echo "FAIL: test setup: no peer replaced"; exit 1; }
chmod a+r "$MH_WORK/dds/cyclonedds-badpeer.xml"
badpeer=(-e CYCLONEDDS_URI=file:///etc/pitsense/dds/cyclonedds-badpeer.xml -v "$MH_WORK/cfg:/etc/pitsense/config:ro"
  -v "$MH_WORK/dds:/etc/pitsense/dds:ro")
expect "$CT_PREFIX-badpeer" 1 "address 'recorder.pitsense.invalid' does not resolve" 20 \
  "${badpeer[@]}" "$PITSENSE_IMAGE" conditioner --config /etc/pitsense/config/conditioner.yaml
expect "$CT_PREFIX-badpeer-restarts" 1 "address 'recorder.pitsense.invalid' does not resolve" 60 \
  --restart on-failure:2 "${badpeer[@]}" "$PITSENSE_IMAGE" conditioner --config /etc/pitsense/config/conditioner.yaml
# podman wait returns at the first exit; the restarts follow (bounded)
for _ in $(seq 1 150); do
  [[ "$(podman inspect --format '{{.State.Status}} {{.RestartCount}}' "$CT_PREFIX-badpeer-restarts")" == "exited 2" ]] && break
  sleep 0.2
done
sleep 0.5
podman logs "$CT_PREFIX-badpeer-restarts" > "$MH_WORK/$CT_PREFIX-badpeer-restarts.log" 2>&1
restarts=$(podman inspect --format '{{.RestartCount}}' "$CT_PREFIX-badpeer-restarts")
runs=$(grep -c "does not resolve" "$MH_WORK/$CT_PREFIX-badpeer-restarts.log")
echo "FIGURE bad_input.restart_policy: on-failure:2 restarted $restarts times, the error logged $runs times"
[[ "$restarts" == 2 && "$runs" == 3 ]] || { echo "FAIL: the restart policy did not act on the exit (want 2 restarts, 3 errors)"; fail=1; }
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
