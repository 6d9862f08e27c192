#!/usr/bin/env bash
# pitsense-timesync --validate on the field config and on broken copies of the sim config:
# every error names file, key and reason; the password comes only from the environment or a file.
#   config_errors.sh BIN_DIR SOURCE_DIR WORK_DIR
set -uo pipefail
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
ts="$bin/pitsense-timesync"
fail=0
expect() {  # expect RC PATTERN -- command...
  local rc_want="$1" pattern="$2"; shift 3
  local out rc
  out=$(timeout 10 "$@" 2>&1); rc=$?
  if [[ $rc -ne $rc_want ]] || ! grep -qF -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> rc $rc (want $rc_want), output:"; echo "$out"; echo "  (wanted: $pattern)"; fail=1
  else
    echo "ok: $pattern"
  fi
}
field="$src/deploy/config/field/timesync.yaml"
expect 2 "$field:direct.login.password_env: environment variable PITSENSE_LMS_PASSWORD is not set or empty" -- \
  env -u PITSENSE_LMS_PASSWORD "$ts" --config "$field" --validate
expect 0 ": valid (" -- env PITSENSE_LMS_PASSWORD=not-the-default "$ts" --config "$field" --validate

sed -e "s/^mode: .*/mode: direct/" -e "s/password_from: default/password_from: file/" \
    -e "s|password_file: .*|password_file: $work/missing-password|" "$src/deploy/config/timesync.yaml" > "$work/file.yaml"
expect 2 "$work/file.yaml:direct.login.password_file: cannot read password file '$work/missing-password'" -- \
  "$ts" --config "$work/file.yaml" --validate
echo "s3cret" > "$work/missing-password"
expect 0 ": valid (" -- "$ts" --config "$work/file.yaml" --validate

sed -e "0,/angular_step_deg: 0.3333/s//angular_step_deg: 0.1667/" "$src/deploy/config/timesync.yaml" > "$work/mode.yaml"
expect 2 "$work/mode.yaml:lidars[0].angular_step_deg: 50 Hz with 0.1667 deg is not an LMS5xx mode" -- \
  "$ts" --config "$work/mode.yaml" --validate
sed -e "s/echo_filter: first/echo_filter: loudest/" "$src/deploy/config/timesync.yaml" > "$work/enum.yaml"
expect 2 "$work/enum.yaml:direct.echo_filter" -- "$ts" --config "$work/enum.yaml" --validate
expect 0 ": valid (" -- "$ts" --config "$src/deploy/config/timesync.yaml" --validate
exit $fail
