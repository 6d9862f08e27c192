#!/usr/bin/env bash
# An invalid machine name (not a ROS 2 name) is refused at start, before any DDS entity or
# process exists: every service exits 2 naming the source and the reason; `pitsense launch`
# (and --check) exits 2 with FILE:env.PITSENSE_MACHINE: reason; a valid name starts.
#   test_bad_machine.sh BIN_DIR SOURCE_DIR WORK_DIR
set -uo pipefail
bin="$1" src="$2" work="$3"
rm -rf "$work"; mkdir -p "$work"
fail=0
expect() {   # RC PATTERN LABEL cmd...: the command exits RC and its stderr holds PATTERN
  local rc="$1" pat="$2" label="$3"; shift 3
  timeout 20 "$@" > "$work/out.txt" 2> "$work/err.txt"; local got=$?
  if [[ $got -ne $rc ]] || ! grep -qF -- "$pat" "$work/err.txt" "$work/out.txt"; then
    echo "FAIL: $label: exit $got (want $rc), output:"; cat "$work/err.txt" "$work/out.txt" | head -5; fail=1
  else
    echo "ok: $label: $(head -1 "$work/err.txt")"
  fi
}
for s in assembler conditioner pose timesync; do
  expect 2 "PITSENSE_MACHINE: machine name 'shovel 07'" "pitsense-$s, PITSENSE_MACHINE='shovel 07'" \
    env PITSENSE_MACHINE="shovel 07" "$bin/pitsense-$s" --config "$src/deploy/config/$s.yaml"
done
expect 2 "token '7shovel' starts with a digit" "pitsense-recorder --machine 7shovel" \
  "$bin/pitsense-recorder" --machine 7shovel --out "$work/rec"
expect 2 "--machines: machine 'a' is listed twice" "pitsense-recorder --machines a,b,a" \
  "$bin/pitsense-recorder" --machines a,b,a --out "$work/rec"
cat > "$work/launch.yaml" <<YAML
env: {PITSENSE_MACHINE: "shovel__07"}
processes:
  - {name: rec, command: $bin/pitsense-recorder, args: [--out, $work/rec]}
YAML
expect 2 "$work/launch.yaml:env.PITSENSE_MACHINE: machine name 'shovel__07'" "pitsense launch --check" \
  "$bin/pitsense-launch" --check "$work/launch.yaml"
sed -i 's/shovel__07/shovel_07/' "$work/launch.yaml"
expect 0 "ok (1 processes)" "pitsense launch --check, valid name" "$bin/pitsense-launch" --check "$work/launch.yaml"
[[ $fail -eq 0 ]] || exit 1
echo PASS
