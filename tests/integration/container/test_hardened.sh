#!/usr/bin/env bash
# Container test 3 (+ 4: start-up times): every service in a hardened container, as a site's
# security team would ask: read-only root filesystem with no tmpfs added (--read-only
# --read-only-tmpfs=false: the mounted recorder folder is the only writable place), every
# capability dropped, no-new-privileges, the image's non-root user 10001. Each service must
# start ("running"), its PID 1 must really run as uid 10001 with no effective, permitted or
# bounding capability and NoNewPrivs, the root filesystem must refuse a write, and the pipeline
# must deliver its clouds (sim -> ... -> recorder, all hardened). Prints each service's start-up
# time: `podman run` to its ready line (its node is up: "running", "writing to", "frames on udp").
#   test_hardened.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / podman)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/ctlib.sh"
ct_init "$1" "$2" "$3"
ct_images
ct_network_up
ct_configs
fail=0
harden=(--read-only --read-only-tmpfs=false --cap-drop=all --security-opt=no-new-privileges --user 10001:10001)

mkdir -p "$MH_WORK/ct-rec"; chown 10001:10001 "$MH_WORK/ct-rec"
for s in recorder conditioner assembler pose timesync; do
  t0=$(mh_now_ms)
  if [[ $s == recorder ]]; then
    ct_run ct-$s $s "${harden[@]}" -v "$MH_WORK/ct-rec:/var/lib/pitsense/clouds" -- --out /var/lib/pitsense/clouds || exit 1
  else
    # shellcheck disable=SC2046
    ct_run ct-$s $s "${harden[@]}" -- $(ct_config_arg $s) || exit 1
  fi
  if ct_wait_log ct-$s "$(ct_ready_re $s)" 30; then
    echo "FIGURE hardened.startup: pitsense-$s $(( $(mh_now_ms) - t0 )) ms (podman run to its ready line)"
  else
    echo "FAIL: pitsense-$s did not start hardened:"; podman logs ct-$s 2>&1 | tail -5; fail=1
  fi
done
[[ $fail -eq 0 ]] || exit 1

for s in recorder conditioner assembler pose timesync; do
  # one exec per container: PID 1's status, then three writes that must all be refused
  out=$(podman exec ct-$s sh -c 'cat /proc/1/status; for d in /usr/local/bin /tmp /var/lib/pitsense; do
    if echo x > "$d/pitsense-written" 2>/dev/null; then echo "WRITABLE $d"; fi; done')
  st=$out
  uid=$(awk '/^Uid:/ {print $2 "," $3 "," $4 "," $5}' <<<"$st")
  caps=$(awk '/^Cap(Inh|Prm|Eff|Bnd|Amb):/ {printf "%s=%s ", $1, $2}' <<<"$st")
  nnp=$(awk '/^NoNewPrivs:/ {print $2}' <<<"$st")
  ro=$(podman inspect --format '{{.HostConfig.ReadonlyRootfs}}' ct-$s)
  wr=refused; grep -q '^WRITABLE' <<<"$out" && wr="writable ($(grep '^WRITABLE' <<<"$out" | tr '\n' ' '))"
  echo "FIGURE hardened.process: pitsense-$s uid $uid, $caps NoNewPrivs $nnp, read-only root $ro, write to /usr /tmp /var/lib/pitsense $wr"
  [[ "$uid" == 10001,10001,10001,10001 ]] || { echo "FAIL: pitsense-$s runs as uid $uid"; fail=1; }
  [[ $(grep -o '=0000000000000000' <<<"$caps" | wc -l) -eq 5 ]] || { echo "FAIL: pitsense-$s has capabilities: $caps"; fail=1; }
  [[ "$nnp" == 1 && "$ro" == true && "$wr" == refused ]] || { echo "FAIL: pitsense-$s is not locked down"; fail=1; }
done

sleep 3   # discovery
t0=$(mh_now_ms)
ct_run ct-sim sim "${harden[@]}" -- --scene /etc/pitsense/scenes/multihost.yaml --quiet --time sim \
  --speed "$MH_SPEED" --sync-udp "${CT_IP[timesync]}:5600" --nmea-udp "${CT_IP[pose]}:5601" || exit 1
rc=$(ct_exit_code ct-sim 90)
echo "FIGURE hardened.sim: exit $rc after $(( $(mh_now_ms) - t0 )) ms"
[[ "$rc" == 0 ]] || { echo "FAIL: the hardened simulator exited $rc"; podman logs ct-sim 2>&1 | tail -5; fail=1; }
n_cond=$(mh_wait_clouds ct conditioned 3 30)
n_asm=$(ls "$MH_WORK/ct-rec"/assembled-*.pcd 2>/dev/null | wc -l)
ct_pipeline_stop ct
echo "FIGURE hardened.clouds: $n_asm assembled, $n_cond conditioned clouds recorded by the hardened pipeline"
for s in recorder conditioner assembler pose timesync; do
  rc=$(podman inspect --format '{{.State.ExitCode}}' ct-$s)
  [[ "$rc" == 0 ]] || { echo "FAIL: pitsense-$s exited $rc after SIGTERM"; tail -3 "$MH_WORK/ct-$s.log"; fail=1; }
done
(( n_cond >= 3 && n_asm == n_cond )) || { echo "FAIL: want >= 3 conditioned clouds, one per assembled one"; fail=1; }
for s in ct-assembler ct-conditioner ct-recorder; do echo "--- $s"; tail -2 "$MH_WORK/$s.log"; done
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
