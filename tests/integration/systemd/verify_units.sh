#!/usr/bin/env bash
# Checks every unit in deploy/systemd with `systemd-analyze verify` and fails on any message:
# verify exits 0 for settings it ignores (an unknown key, "Restart=sometimes"), so its output
# must be empty, not only its exit code zero. Then checks the properties the deployment relies
# on: Restart= with StartLimitIntervalSec/StartLimitBurst everywhere, the dialout group for the
# serial GNSS reader, a recorder unit. A deliberately broken copy must be caught (the check
# checks itself). ExecStart= is pointed at BIN_DIR, because verify requires the binaries.
#   verify_units.sh SOURCE_DIR BIN_DIR WORK_DIR
set -uo pipefail
src="$1"; bin="$2"; work="$3"
command -v systemd-analyze >/dev/null || { echo "FAIL: systemd-analyze missing (deploy/install-deps.sh installs systemd)"; exit 1; }
rm -rf "$work"; mkdir -p "$work/units" "$work/broken"
fail=0
shopt -s nullglob
units=("$src"/deploy/systemd/*.service)
(( ${#units[@]} >= 5 )) || { echo "FAIL: expected at least 5 units, found ${#units[@]}"; exit 1; }
for u in "${units[@]}"; do
  exe=$(sed -n 's|^ExecStart=/usr/local/bin/\([^ ]*\).*|\1|p' "$u")
  [[ -n $exe ]] || { echo "FAIL: $(basename "$u"): ExecStart is not /usr/local/bin/<program>"; fail=1; continue; }
  [[ -x $bin/$exe ]] || { echo "FAIL: $(basename "$u"): $bin/$exe is not built"; fail=1; continue; }
  sed "s|/usr/local/bin/|$bin/|" "$u" > "$work/units/$(basename "$u")"
done

verify() {  # verify FILE...: prints the messages, returns 1 on any
  local out rc
  out=$(SYSTEMD_LOG_COLOR=0 systemd-analyze verify --man=no "$@" 2>&1); rc=$?
  [[ -n $out ]] && echo "$out"
  [[ $rc -eq 0 && -z $out ]]
}

if verify "$work"/units/*.service; then
  echo "systemd-analyze verify: ${#units[@]} units, no messages"
else
  echo "FAIL: systemd-analyze verify reported the messages above"; fail=1
fi

for u in "$work"/units/*.service; do
  n=$(basename "$u")
  for key in '^Restart=on-failure$' '^StartLimitIntervalSec=[0-9]' '^StartLimitBurst=[0-9]' '^DynamicUser=yes$' \
             '^RestartPreventExitStatus=2$'; do
    grep -q "$key" "$u" || { echo "FAIL: $n lacks $key"; fail=1; }
  done
  # StartLimit* belong to [Unit] (in [Service] systemd 252 ignores them with a warning).
  awk '/^\[/{s=$0} /^StartLimit/{ if (s!="[Unit]") { print FILENAME": "$0" outside [Unit]"; bad=1 } } END{exit bad}' "$u" || fail=1
done
grep -q '^SupplementaryGroups=dialout$' "$work/units/pitsense-pose.service" \
  || { echo "FAIL: pitsense-pose.service lacks SupplementaryGroups=dialout (serial GNSS)"; fail=1; }
[[ -f $work/units/pitsense-recorder.service ]] || { echo "FAIL: no pitsense-recorder.service"; fail=1; }
grep -q '^StateDirectory=' "$work/units/pitsense-recorder.service" 2>/dev/null \
  || { echo "FAIL: the recorder unit has no StateDirectory= (a dynamic user cannot write elsewhere)"; fail=1; }

# The DDS Security drop-in (deploy/systemd/dds-security.conf) on every unit: verify reads it
# with the unit, so an unknown key or a bad specifier in it is reported.
dropin="$src/deploy/systemd/dds-security.conf"
if [[ -f $dropin ]]; then
  rm -rf "$work/secure"; mkdir -p "$work/secure"
  for u in "$work"/units/*.service; do
    cp "$u" "$work/secure/"; mkdir -p "$work/secure/$(basename "$u").d"; cp "$dropin" "$work/secure/$(basename "$u").d/"
  done
  if verify "$work"/secure/*.service; then
    echo "systemd-analyze verify: ${#units[@]} units with the DDS Security drop-in, no messages"
  else
    echo "FAIL: systemd-analyze verify reported the messages above for the DDS Security drop-in"; fail=1
  fi
  grep -q '^LoadCredential=dds-key.pem:/etc/pitsense/dds-security/%j/key.pem$' "$dropin" && \
    grep -q '^Environment=PITSENSE_DDS_SECURITY_KEY=%d/dds-key.pem$' "$dropin" \
    || { echo "FAIL: the drop-in does not hand the key over as a credential"; fail=1; }
  cp -r "$work/secure/pitsense-pose.service" "$work/secure/pitsense-pose.service.d" "$work/broken/"
  sed -i 's/^LoadCredential=/LoadCredentials=/' "$work/broken/pitsense-pose.service.d/dds-security.conf"
  if verify "$work/broken/pitsense-pose.service" >/dev/null; then
    echo "FAIL: the check missed a broken drop-in (LoadCredentials=)"; fail=1
  fi
  rm -rf "$work/broken/pitsense-pose.service" "$work/broken/pitsense-pose.service.d"
else
  echo "FAIL: $dropin missing"; fail=1
fi

# Negative controls: each breakage must be reported.
i=0
for breakage in 's/^Restart=on-failure/Restart=sometimes/' 's/^SupplementaryGroups=/SupplementaryGroup=/' \
                's/^StartLimitBurst=5/StartLimitBurst=five/' 's|^ExecStart=[^ ]*|ExecStart=/nonexistent/pitsense-pose|'; do
  i=$((i + 1))
  sed "$breakage" "$work/units/pitsense-pose.service" > "$work/broken/broken$i.service"
  if verify "$work/broken/broken$i.service" >/dev/null; then
    echo "FAIL: the check missed a broken unit ($breakage)"; fail=1
  fi
done
echo "negative controls: $i broken units, each reported"
exit $fail
