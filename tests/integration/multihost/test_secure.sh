#!/usr/bin/env bash
# Multi-host test: the pipeline on three hosts with DDS Security (deploy/security: governance
# ENCRYPT, per-service permissions), against a plain run of the same seed on the same hosts.
#  A. Plain run (positive control of the wire check): the veth traffic of `compute` shows the
#     topic names and bytes of the point clouds the recorder wrote.
#  B. Secure run, same seed, with an attacker host on the switch:
#     - wire: no topic name outside the authentication handshake (which carries the public,
#       signed permissions document by design), none of the point-cloud byte patterns of run A;
#     - an unauthenticated participant (plain Cyclone, same domain and peers) receives 0
#       samples of the assembled clouds and the pose and injects 0 conditioned clouds into the
#       recorder;
#     - a valid identity without publish permission on /pitsense/cloud/conditioned (gateway):
#       its writer is refused by its own access control; with a permissions document granting
#       it everything, signed by the attacker's own CA, it injects 0 clouds into the recorder and
#       receives 0 (the real participants refuse its permissions);
#     - a valid gateway identity with its real permissions receives the conditioned clouds
#       (positive control: the listener works on the secure domain);
#     - the bounded mutated-RTPS spray (rtps_spray.py) at the RTPS ports of every secure
#       participant: 0 crashes, 0 phantom or corrupt samples at the recorder (every frame row
#       and pose stamp one of the plain run's, lost ones reported; no intruder cloud; every
#       conditioned cloud the twin of an assembled one), clouds
#       byte-identical to run A unless the starved host changed the assembler's input (reported).
#   test_secure.sh BIN_DIR SOURCE_DIR WORK_DIR      (exit 77 = SKIP without root / ip netns)
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
mh_init "$1" "$2" "$3"
for b in pitsense-sim pitsense-timesync pitsense-pose pitsense-assembler pitsense-recorder pitsense-bus-probe; do
  [[ -x "$MH_BIN/$b" ]] || { echo "FAIL: $MH_BIN/$b not built"; exit 1; }
done
command -v ss >/dev/null || mh_skip "no ss (iproute2)"
command -v openssl >/dev/null || mh_skip "no openssl"
mh_configs
mh_topology_up attacker
spray="$MH_HERE/rtps_spray.py"
scan="$MH_HERE/wire_scan.py"
probe="$MH_BIN/pitsense-bus-probe"
fail=0
pki="$MH_WORK/pki"
"$MH_SRC/deploy/security/make-pki.sh" --hosts "sensors compute control" "$pki" || { echo "FAIL: make-pki.sh"; exit 1; }
mh_cyclone_site_xml "$MH_WORK/cyclone-site.xml"
site="--dds cyclone --dds-xml $MH_WORK/cyclone-site.xml"
hosts_src="${MH_IP[sensors]},${MH_IP[compute]},${MH_IP[control]}"

udp_ports() {   # HOST: the RTPS ports of domain 0 (7400..7499) bound in HOST, not loopback-only
  # (the DDS participants; the services' sensor inputs are not the subject here)
  mh_exec "$1" ss -Huln | awk '{n = split($4, a, ":"); p = a[n]; h = substr($4, 1, length($4) - length(p) - 1);
    if (h !~ /^127\./ && p >= 7400 && p <= 7499) print p}' | sort -un | paste -sd, -
}

run() {   # TAG SECURE(0|1): pipeline on the three hosts, wire capture on compute's port
  local tag="$1" secure="$2" h
  for h in sensors compute control; do
    local extra=""; [[ $secure -eq 1 ]] && extra="--dds-security $pki/$h"
    declare -g "MH_DDS_$h=$site $extra"
  done
  # the capture sees everything from the first discovery message on
  mh_spawn "$tag-wire" sw python3 "$scan" capture p-compute 150 "$MH_WORK/$tag-wire.cap" 400 "$hosts_src"
  sleep 0.5
  mh_pipeline_start "$tag" sensors compute control
  sleep $(( 4 + 2 * secure ))   # discovery (and, secure, the authentication handshakes)
}

# ---- A. plain ------------------------------------------------------------------------------
run plain 0
mh_pipeline_sim plain sensors || { echo "FAIL: simulator (plain)"; tail -5 "$MH_WORK/plain-sim.log"; exit 1; }
n_plain=$(mh_wait_clouds plain "$MH_KIND" 3 30)
# on a loaded host conditioning a sweep can take longer than the quiet time: every assembled
# cloud must have its conditioned twin before the reference run stops (bounded, 40 s)
for _ in $(seq 1 160); do
  [[ $(grep -c '^assembled' "$MH_WORK/plain-rec/clouds.csv") -le $(grep -c '^conditioned' "$MH_WORK/plain-rec/clouds.csv") ]] && break
  sleep 0.25
done
n_plain=$(mh_wait_clouds plain "$MH_KIND" 2 10)
mh_stop plain-wire; mh_pipeline_stop plain
echo "FIGURE secure.plain_clouds: $n_plain $MH_KIND clouds; wire: $(cat "$MH_WORK/plain-wire.log")"

# the patterns: the topic names, and 24 high-entropy 32-byte chunks of the recorded clouds
python3 - "$MH_WORK/plain-rec" > "$MH_WORK/patterns" <<'PY'
import os, sys
rec = sys.argv[1]
for t in ["rt/pitsense/cloud/assembled", "rt/pitsense/cloud/conditioned", "rt/pitsense/pose",
          "rt/pitsense/lidar/", "rt/pitsense/diagnostics"]:
    print("topic", t)
files = sorted(f for f in os.listdir(rec) if f.endswith(".pcd"))
out = 0
for name in files[len(files) // 3:]:
    d = open(os.path.join(rec, name), "rb").read()
    body = d[d.find(b"\nDATA ") + 1:]
    body = body[body.find(b"\n") + 1:]
    for off in range(len(body) // 7, len(body) - 32, max(1, len(body) // 5)):
        c = body[off:off + 32]
        if len(set(c)) >= 20:
            print("point", c.hex()); out += 1
        if out >= 24: break
    if out >= 24: break
PY
npoints=$(grep -c '^point' "$MH_WORK/patterns")
plain_scan=$(python3 "$scan" scan "$MH_WORK/plain-wire.cap" "$MH_WORK/patterns")
echo "FIGURE secure.plain_wire: $plain_scan"
ptf=$(sed -n 's/.* topic_hits=\([0-9]*\).*/\1/p' <<< "$plain_scan")
ppf=$(sed -n 's|.* point_patterns_found=\([0-9]*\)/.*|\1|p' <<< "$plain_scan")
if [[ $npoints -lt 8 || ${ptf:-0} -eq 0 || ${ppf:-0} -lt $(( npoints / 2 )) ]]; then
  echo "FAIL: the plain run's wire does not show its topics ($ptf) or points ($ppf of $npoints): the wire check could not see plaintext"; fail=1
fi

# ---- B. secure, attacked -------------------------------------------------------------------
run sec 1
for s in timesync pose assembler recorder; do
  grep -q "DDS Security on" "$MH_WORK/sec-$s.log" || { echo "FAIL: pitsense-$s not secure:"; tail -3 "$MH_WORK/sec-$s.log"; fail=1; }
done
# the attacker's identities: none (plain), the gateway's real one, the gateway's with forged permissions
att="$MH_WORK/att"; mkdir -p "$att/real" "$att/forged/gateway"
cp -a "$pki/control/." "$att/real/"
cp "$pki/control/identity_ca.pem" "$pki/control/governance.xml" "$att/forged/"
cp "$pki/control/gateway/cert.pem" "$pki/control/gateway/key.pem" "$att/forged/gateway/"
openssl ecparam -name prime256v1 -genkey -noout -out "$att/rogue.key.pem"
openssl req -new -x509 -sha256 -key "$att/rogue.key.pem" -out "$att/forged/permissions_ca.pem" -days 30 \
  -subj "/C=AU/O=pitsense/CN=pitsense permissions CA" 2>/dev/null
# the gateway's own grant, turned into "publish and subscribe everything"
sed -e 's|<subscribe><topics>.*</topics></subscribe>|<publish><topics><topic>*</topic></topics></publish><subscribe><topics><topic>*</topic></topics></subscribe>|' \
  "$pki/control/gateway/permissions.xml" > "$att/forged/gateway/permissions.xml"
grep -q '<publish><topics><topic>\*</topic>' "$att/forged/gateway/permissions.xml" || { echo "FAIL: forging the permissions"; exit 1; }
for f in gateway/permissions governance; do
  openssl smime -sign -text -in "$att/forged/$f.xml" -out "$att/forged/$f.p7s" -signer "$att/forged/permissions_ca.pem" -inkey "$att/rogue.key.pem"
done
chmod 0600 "$att/forged/gateway/key.pem" "$att/real/gateway/key.pem"
dur=30
mh_spawn a-plain-listen-cloud attacker "$probe" listen --topic /pitsense/cloud/assembled --timeout-s $dur $site
mh_spawn a-plain-listen-pose attacker "$probe" listen --topic /pitsense/pose --type pose --timeout-s $dur $site
mh_spawn a-plain-inject attacker "$probe" inject --topic /pitsense/cloud/conditioned --timeout-s $dur $site
mh_spawn a-gw-inject attacker "$probe" inject --topic /pitsense/cloud/conditioned --timeout-s 3 $site --dds-security "$att/real" --dds-identity gateway
mh_spawn a-forged-inject attacker "$probe" inject --topic /pitsense/cloud/conditioned --timeout-s $dur $site --dds-security "$att/forged" --dds-identity gateway
mh_spawn a-forged-listen attacker "$probe" listen --topic /pitsense/cloud/assembled --timeout-s $dur $site --dds-security "$att/forged" --dds-identity gateway
mh_spawn a-gw-listen attacker "$probe" listen --topic /pitsense/cloud/conditioned --timeout-s $dur $site --dds-security "$att/real" --dds-identity gateway
sleep 10   # every attacker's handshake with every service is over before the data flows
targets=""
for h in sensors compute control; do
  for p in $(udp_ports "$h" | tr ',' ' '); do targets+="${MH_IP[$h]}:$p,"; done
done
echo "spray targets: $targets"
mh_spawn capture sw timeout 10 python3 "$spray" capture any 2.5 "$MH_WORK/rtps.cap" 3000
# Real time (x1) here: at the plain run's x4, with 40 000 sprayed datagrams to reject, seven
# attacker participants, two captures and every sample encrypted on two shared cores, the
# assembler fell behind (278 of 594 frames came after their sweep was published). The
# simulator gives the same bytes at every speed.
mh_spawn sim sensors timeout 60 "$MH_BIN/pitsense-sim" --scene "$MH_HERE/multihost.yaml" --quiet --time sim --speed 1
mh_wait capture 10; cat "$MH_WORK/capture.log"
mh_spawn spray attacker python3 "$spray" spray "$MH_WORK/rtps.cap" "$targets" 40000 11 8
mh_wait sim 60 || { echo "FAIL: simulator (secure)"; fail=1; }
mh_wait spray 20; echo "FIGURE secure.spray: $(cat "$MH_WORK/spray.log")"
n_sec=$(mh_wait_match sec plain "$MH_KIND" 3 40)
for _ in $(seq 1 160); do
  [[ $(grep -c '^assembled' "$MH_WORK/sec-rec/clouds.csv") -le $(grep -c '^conditioned' "$MH_WORK/sec-rec/clouds.csv") ]] && break
  sleep 0.25
done
mh_stop sec-wire
crashes=0
for s in timesync pose assembler conditioner recorder; do
  [[ $s == conditioner && $MH_HAVE_CONDITIONER -eq 0 ]] && continue
  if ! mh_alive "sec-$s"; then echo "CRASH: pitsense-$s"; tail -5 "$MH_WORK/sec-$s.log"; crashes=$((crashes + 1)); fi
done
for a in a-plain-listen-cloud a-plain-listen-pose a-plain-inject a-forged-inject a-forged-listen a-gw-listen; do mh_wait "$a" $(( dur + 15 )); done
mh_wait a-gw-inject 10; gw_rc=$?
mh_pipeline_stop sec
echo "FIGURE secure.crashes: $crashes of $(( 4 + MH_HAVE_CONDITIONER )) services under the spray"
echo "FIGURE secure.clouds: $n_sec $MH_KIND clouds at control (plain run: $n_plain)"
[[ $crashes -eq 0 ]] || fail=1

field() { sed -n "s/.*$2=\([0-9]*\).*/\1/p" "$MH_WORK/$1.log" | tail -1; }
check_zero() {   # LOG FIELD LABEL
  local v; v=$(field "$1" "$2")
  if [[ -n "$v" && "$v" -eq 0 ]]; then echo "PASS $3: $2=0 ($(tail -1 "$MH_WORK/$1.log"))"
  else echo "FAIL $3: $(tail -2 "$MH_WORK/$1.log" | tr '\n' ' ')"; fail=1; fi
}
check_zero a-plain-listen-cloud received "unauthenticated listener, assembled clouds"
check_zero a-plain-listen-cloud max_matched "unauthenticated listener, assembled clouds (matched writers)"
check_zero a-plain-listen-pose received "unauthenticated listener, pose"
check_zero a-plain-inject max_matched "unauthenticated injector (matched readers)"
check_zero a-forged-inject max_matched "gateway with forged permissions, injector (matched readers)"
check_zero a-forged-listen received "gateway with forged permissions, assembled clouds"
if [[ $gw_rc -eq 3 ]] && grep -q "FAIL advertise /pitsense/cloud/conditioned" "$MH_WORK/a-gw-inject.log"; then
  echo "PASS gateway without publish permission: its writer is refused ($(tail -1 "$MH_WORK/a-gw-inject.log" | cut -c1-160))"
else
  echo "FAIL gateway without publish permission could create a writer (exit $gw_rc): $(tail -2 "$MH_WORK/a-gw-inject.log")"; fail=1
fi
gw_rx=$(field a-gw-listen received)
if [[ -n "$gw_rx" && "$gw_rx" -gt 0 ]]; then echo "PASS gateway listener with real permissions received $gw_rx conditioned clouds"
else echo "FAIL gateway listener with real permissions received ${gw_rx:-?}: $(tail -2 "$MH_WORK/a-gw-listen.log")"; fail=1; fi
intruded=$(awk -F, 'NR > 1 && $3 >= 4242000000000 && $3 < 4243000000000' "$MH_WORK/sec-rec/clouds.csv" | wc -l)
echo "FIGURE secure.injected_at_recorder: $intruded intruder clouds in clouds.csv"
[[ $intruded -eq 0 ]] || fail=1
# Phantom, corrupt or lost samples at the recorder, against the plain run of the same seed.
# Phantom or corrupt = a row the plain run does not have (fails); lost = a plain row missing
# (reported: on a starved host a reader can fall more than the writer's keep-last depth behind,
# and reliable keep-last then replaces samples; that is load, not an attack getting through).
# Frames: every column but the receive times. Poses: the stamps; their values are the pose
# filter's output, which depends on when its NMEA input (loopback UDP from the simulator)
# arrived, so on a starved host an epoch can legitimately differ: counted. (A sample altered in
# transit cannot pass: every message is AES-GCM authenticated.)
rows() { tail -n +2 "$MH_WORK/$1-rec/$2.csv" | cut -d, -f"$3" | sort; }
extra() { comm -13 <(rows plain "$1" "$2") <(rows sec "$1" "$2") | wc -l; }
lost() { comm -23 <(rows plain "$1" "$2") <(rows sec "$1" "$2") | wc -l; }
for f in frames:1-4 pose:1; do
  name=${f%%:*} cols=${f##*:}
  x=$(extra "$name" "$cols"); l=$(lost "$name" "$cols")
  echo "FIGURE secure.recorded_$name: plain $(rows plain "$name" "$cols" | wc -l), secure $(rows sec "$name" "$cols" | wc -l), $x phantom or corrupt, $l lost"
  [[ $x -eq 0 ]] || { echo "FAIL: $x $name rows at the recorder that the plain run does not have"; fail=1; }
done
# Clouds: no intruder marker (above); every conditioned cloud the twin of an assembled one (a
# phantom conditioned writer would add others). Their stamps follow the frames the assembler got.
orphans=$(comm -13 <(awk -F, '$1 == "assembled" {print $3}' "$MH_WORK/sec-rec/clouds.csv" | sort) \
                   <(awk -F, '$1 == "conditioned" {print $3}' "$MH_WORK/sec-rec/clouds.csv" | sort) | wc -l)
echo "FIGURE secure.recorded_clouds: $(grep -c '^assembled' "$MH_WORK/sec-rec/clouds.csv") assembled, $(grep -c '^conditioned' "$MH_WORK/sec-rec/clouds.csv") conditioned, $orphans conditioned without an assembled twin"
[[ $orphans -eq 0 ]] || { echo "FAIL: conditioned clouds that no assembled cloud explains"; fail=1; }
pv=$(comm -13 <(rows plain pose 1-13) <(rows sec pose 1-13) | wc -l)
echo "FIGURE secure.pose_values: $pv epochs with other values than in the plain run"
# The clouds byte-identical to the plain run when the assembler got every frame in time and the
# same poses; otherwise (frames late or lost, another pose epoch: load) not comparable.
late=$(sed -n 's/.*late \([0-9]*\)$/\1/p' "$MH_WORK/sec-assembler.log" | tail -1)
echo "FIGURE secure.assembler: $(grep -h 'stopped;' "$MH_WORK/sec-assembler.log")"
if [[ "${late:-0}" -eq 0 && $pv -eq 0 && $(lost frames 1-4) -eq 0 ]]; then
  mh_compare_pipeline plain sec secure || fail=1
else
  echo "NOTE: the starved host changed the assembler's input (late ${late:-?}, lost frames $(lost frames 1-4), pose epochs $pv): clouds not compared"
fi

sec_scan=$(python3 "$scan" scan "$MH_WORK/sec-wire.cap" "$MH_WORK/patterns")
echo "FIGURE secure.wire: $sec_scan; capture: $(cat "$MH_WORK/sec-wire.log")"
stf=$(sed -n 's/.* topic_hits=\([0-9]*\).*/\1/p' <<< "$sec_scan")
sph=$(sed -n 's/.* point_hits=\([0-9]*\).*/\1/p' <<< "$sec_scan")
sprot=$(sed -n 's/.* protected=\([0-9]*\).*/\1/p' <<< "$sec_scan")
if [[ "${stf:-x}" != 0 || "${sph:-x}" != 0 || ${sprot:-0} -eq 0 ]]; then
  echo "FAIL: plaintext on the secure wire (topic hits ${stf:-?}, point hits ${sph:-?}, protected messages ${sprot:-?})"; fail=1
fi
# The site profile builds messages small enough that the security overhead keeps every user-data
# datagram (the clouds' fragments: Cyclone's user unicast ports, odd offsets from the domain base)
# within one Ethernet frame (deploy/dds/cyclonedds-site.xml): no IP fragment there on either run.
# Discovery messages pack several submessages, each protected on its own, and can still exceed
# it (counted and printed: they are few and not repaired fragment by fragment anyway).
for t in plain sec; do
  read -r user meta < <(python3 - "$MH_WORK/$t-wire.cap" <<'PY'
import struct, sys
d = open(sys.argv[1], "rb").read(); i = 0; user = meta = 0
while i + 10 <= len(d):
    _, port, n = struct.unpack("<4sHI", d[i:i + 10]); rec = d[i + 10:i + 10 + n]; i += 10 + n
    if port != 0 or len(rec) < 28: continue
    ihl = (rec[0] & 15) * 4
    if struct.unpack("!H", rec[6:8])[0] & 0x1FFF: continue   # not the first fragment of its datagram
    dport = struct.unpack("!H", rec[ihl + 2:ihl + 4])[0]
    if (dport - 7400) % 250 % 2: user += 1
    else: meta += 1
print(user, meta)
PY
)
  echo "FIGURE secure.ip_fragmented_datagrams.$t: user data $user, discovery $meta"
  if [[ "${user:-x}" != 0 ]]; then
    echo "FAIL: $t run: $user user-data datagrams above the 1500-byte MTU on compute's link"; fail=1
  fi
done
[[ $fail -eq 0 ]] || exit 1
echo "PASS"
