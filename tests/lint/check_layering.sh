#!/usr/bin/env bash
# Fails if any source outside common/bus includes a DDS vendor header or a generated type.
set -euo pipefail
root="$1"
pattern='#\s*include\s*[<"](dds/|fastdds/|fastrtps/|fastcdr/|ddsc/|idl/|pitsense/idl/|[A-Za-z_]+PubSubTypes\.h|[A-Za-z_/]*_gen/)'
hits=$(grep -rnE "$pattern" "$root/common" "$root/services" "$root/tests" \
  --include='*.hpp' --include='*.h' --include='*.cpp' --include='*.cc' \
  | grep -v "^$root/common/bus/" | grep -v "^$root/tests/lint/" || true)
if [[ -n "$hits" ]]; then
  echo "DDS or generated headers included outside common/bus:" >&2
  echo "$hits" >&2
  exit 1
fi
echo "layering ok"
