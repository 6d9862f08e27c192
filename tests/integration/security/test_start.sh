#!/usr/bin/env bash
# The start-up checks of a secure service (common/bus check_security, via service::run and
# ServiceBus): a valid identity starts; a group/world-readable key, a permissions document
# re-signed by another CA or edited after signing, a certificate from another CA, an expired
# certificate, a missing identity, Fast DDS with --dds-security and a --dds-security-key without
# --dds-security are each refused with exit 1 (exit 2 for the last: a usage error)
# and a message naming the fault; a certificate expiring in 10 days starts with a WARN on stderr
# and a WARN on /pitsense/diagnostics (recorded by the recorder itself).
#   test_start.sh BIN_DIR SOURCE_DIR WORK_DIR
set -uo pipefail
bin="$1"; src="$2"; work="$3"
command -v openssl >/dev/null || { echo "SKIP: no openssl"; exit 77; }
rm -rf "$work"; mkdir -p "$work"
domain=$(( 150 + $$ % 60 ))
fail=0
pki="$work/pki"
"$src/deploy/security/make-pki.sh" --hosts local "$pki" || { echo "FAIL: make-pki.sh"; exit 1; }
ca="$pki/ca"

# start_for NAME SECONDS DIR [args...]: runs pitsense-assembler secure; prints its exit code
# (0 after SIGTERM if it ran until then); its output in $work/NAME.log.
start_for() {
  local name="$1" secs="$2" dir="$3"; shift 3
  "$bin/pitsense-assembler" --config "$src/deploy/config/assembler.yaml" --domain "$domain" \
    --dds-security "$dir" "$@" > "$work/$name.log" 2>&1 &
  local pid=$! i
  for i in $(seq 1 $(( secs * 10 ))); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
  kill -TERM $pid 2>/dev/null
  for i in $(seq 1 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
  kill -KILL $pid 2>/dev/null
  wait $pid; echo $?
}

expect_refused() {   # NAME DIR GREP [args]: exit 1 and GREP in the output
  local name="$1" dir="$2" pat="$3"; shift 3
  local rc; rc=$(start_for "$name" 10 "$dir" "$@")
  if [[ $rc -eq 1 ]] && grep -q -- "$pat" "$work/$name.log"; then
    echo "PASS $name: refused (exit 1): $(grep -o -- "$pat.\{0,60\}" "$work/$name.log" | head -1)"
  else
    echo "FAIL $name: exit $rc, expected 1 with '$pat':"; sed 's/^/   /' "$work/$name.log" | head -5; fail=1
  fi
}

copy() { rm -rf "$work/$1"; cp -a "$pki/local" "$work/$1"; echo "$work/$1"; }

# 1. valid identity: starts secure, no warning
rc=$(start_for valid 3 "$pki/local")
if [[ $rc -eq 0 ]] && grep -q "DDS Security on (identity 'assembler'" "$work/valid.log" && ! grep -q WARN "$work/valid.log"; then
  echo "PASS valid: ran secure, stopped cleanly"
else
  echo "FAIL valid: exit $rc"; sed 's/^/   /' "$work/valid.log" | head -8; fail=1
fi

# 2. private key readable by group / others
d=$(copy key644); chmod 0644 "$d/assembler/key.pem"
expect_refused key644 "$d" "has mode 0644: readable or writable by group or others"
d=$(copy key640); chmod 0640 "$d/assembler/key.pem"
expect_refused key640 "$d" "has mode 0640"

# 3. permissions re-signed by another CA (same XML, a rogue permissions CA)
rogue="$work/rogue"; mkdir -p "$rogue"
openssl ecparam -name prime256v1 -genkey -noout -out "$rogue/ca.key.pem"
openssl req -new -x509 -sha256 -key "$rogue/ca.key.pem" -out "$rogue/ca.pem" -days 30 -subj "/C=AU/O=pitsense/CN=pitsense permissions CA" 2>/dev/null
d=$(copy resigned)
openssl smime -sign -text -in "$d/assembler/permissions.xml" -out "$d/assembler/permissions.p7s" \
  -signer "$rogue/ca.pem" -inkey "$rogue/ca.key.pem"
expect_refused resigned "$d" "is not signed by the permissions CA of this folder"

# 4. permissions edited after signing (a subscribe turned into a publish)
d=$(copy edited)
sed -i 's|<subscribe><topics><topic>rt/pitsense/lidar/\*/frame</topic>|<publish><topics><topic>rt/pitsense/lidar/*/frame</topic>|' "$d/assembler/permissions.p7s"
if cmp -s "$d/assembler/permissions.p7s" "$pki/local/assembler/permissions.p7s"; then echo "FAIL edited: sed changed nothing"; fail=1; fi
expect_refused edited "$d" "is not signed by the permissions CA of this folder"

# 5. identity certificate from another CA (same subject)
d=$(copy otherca)
openssl req -new -sha256 -key "$d/assembler/key.pem" -subj "/C=AU/O=pitsense/CN=assembler.local" -out "$work/a.csr"
openssl x509 -req -sha256 -in "$work/a.csr" -CA "$rogue/ca.pem" -CAkey "$rogue/ca.key.pem" -set_serial 7 -days 30 -out "$d/assembler/cert.pem" 2>/dev/null
expect_refused otherca "$d" "is not issued by the identity CA"

# 6. expired certificate, and one expiring in 10 days (openssl ca: explicit start and end dates)
mk_cert() {   # DIR START END: a new certificate of the assembler's key from the real identity CA
  local cnf="$work/ca.cnf"
  mkdir -p "$work/newcerts"; : > "$work/index.txt"; echo 1000 > "$work/serial"
  printf '[ca]\ndefault_ca=c\n[c]\ndatabase=%s\nnew_certs_dir=%s\nserial=%s\ndefault_md=sha256\npolicy=p\nunique_subject=no\npreserve=yes\n[p]\ncountryName=supplied\norganizationName=supplied\ncommonName=supplied\n' \
    "$work/index.txt" "$work/newcerts" "$work/serial" > "$cnf"
  openssl req -new -sha256 -key "$1/assembler/key.pem" -subj "/C=AU/O=pitsense/CN=assembler.local" -out "$work/b.csr"
  openssl ca -batch -notext -config "$cnf" -cert "$ca/identity_ca.pem" -keyfile "$ca/identity_ca.key.pem" \
    -in "$work/b.csr" -out "$1/assembler/cert.pem" -startdate "$2" -enddate "$3" 2>/dev/null \
    || { echo "FAIL: openssl ca"; exit 1; }
}
d=$(copy expired); mk_cert "$d" 20250101000000Z 20250201000000Z
expect_refused expired "$d" "expired at 2025-02-01T00:00:00"

d=$(copy soon); mk_cert "$d" "$(date -u -d '-1 day' +%Y%m%d%H%M%SZ)" "$(date -u -d '+10 days' +%Y%m%d%H%M%SZ)"
# the recorder on the same identity folder layout: its own diagnostics record the WARN
cp -a "$d/assembler/cert.pem" "$work/soon-cert.pem"
rd="$work/soon-rec"; cp -a "$pki/local" "$rd"
rm -f "$rd/recorder/cert.pem"
openssl req -new -sha256 -key "$rd/recorder/key.pem" -subj "/C=AU/O=pitsense/CN=recorder.local" -out "$work/c.csr"
openssl ca -batch -notext -config "$work/ca.cnf" -cert "$ca/identity_ca.pem" -keyfile "$ca/identity_ca.key.pem" \
  -in "$work/c.csr" -out "$rd/recorder/cert.pem" -startdate "$(date -u -d '-1 day' +%Y%m%d%H%M%SZ)" \
  -enddate "$(date -u -d '+10 days' +%Y%m%d%H%M%SZ)" 2>/dev/null || { echo "FAIL: openssl ca"; exit 1; }
"$bin/pitsense-recorder" --out "$work/soon-out" --domain "$domain" --dds-security "$rd" > "$work/soon-recorder.log" 2>&1 &
rpid=$!
for i in $(seq 1 80); do grep -qs '"level":1,"name":"pitsense-recorder: dds_security"' "$work/soon-out/diagnostics.jsonl" && break; sleep 0.1; done
kill -TERM $rpid; wait $rpid; rrc=$?
if [[ $rrc -eq 0 ]] && grep -q "WARN dds_security: identity certificate .* in 9\.[0-9] days\|WARN dds_security: identity certificate .* in 10\.0 days" "$work/soon-recorder.log" \
   && grep -q '"level":1,"name":"pitsense-recorder: dds_security"' "$work/soon-out/diagnostics.jsonl"; then
  echo "PASS soon: started, WARN on stderr and level 1 (WARN) on /pitsense/diagnostics: $(grep -o 'expires at [^,]*, in [0-9.]* days' "$work/soon-recorder.log" | head -1)"
else
  echo "FAIL soon: exit $rrc"; sed 's/^/   /' "$work/soon-recorder.log" | head -5; head -3 "$work/soon-out/diagnostics.jsonl" 2>/dev/null; fail=1
fi

# 7. the key from elsewhere (--dds-security-key), as systemd's LoadCredential= hands it to a
#    DynamicUser= service: a folder without <identity>/key.pem, the key owner-only in another
#    directory, starts; the same with the key group-readable is refused; a key alone is refused.
d=$(copy credkey); mkdir -p "$work/credentials"; mv "$d/assembler/key.pem" "$work/credentials/dds-key.pem"
rc=$(start_for credkey 3 "$d" --dds-security-key "$work/credentials/dds-key.pem")
if [[ $rc -eq 0 ]] && grep -q "DDS Security on (identity 'assembler'" "$work/credkey.log"; then
  echo "PASS credkey: ran secure with the key from --dds-security-key"
else
  echo "FAIL credkey: exit $rc"; sed 's/^/   /' "$work/credkey.log" | head -8; fail=1
fi
chmod 0640 "$work/credentials/dds-key.pem"
expect_refused credkey640 "$d" "dds-key.pem has mode 0640" --dds-security-key "$work/credentials/dds-key.pem"
chmod 0600 "$work/credentials/dds-key.pem"
"$bin/pitsense-assembler" --config "$src/deploy/config/assembler.yaml" --dds-security-key "$work/credentials/dds-key.pem" \
  > "$work/keyalone.log" 2>&1; krc=$?
if [[ $krc -ne 0 ]] && grep -q "without --dds-security DIR" "$work/keyalone.log"; then
  echo "PASS keyalone: refused (exit $krc)"
else
  echo "FAIL keyalone: exit $krc"; head -3 "$work/keyalone.log"; fail=1
fi

# 8. an identity that is not in the folder, and Fast DDS asked to run secure
expect_refused missing "$pki/local" "identity 'nobody' is incomplete" --dds-identity nobody
expect_refused fastdds "$pki/local" "supported with Cyclone DDS only" --dds fastdds

[[ $fail -eq 0 ]] || exit 1
echo "PASS"
