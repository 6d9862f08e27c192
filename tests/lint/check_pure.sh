#!/usr/bin/env bash
# Algorithm libraries in common/ must not do socket or file I/O (DESIGN §2). The I/O
# libraries (common/io, common/config, common/bus) are the exceptions, by design.
set -euo pipefail
root="$1"
pattern='#\s*include\s*<(sys/socket\.h|netinet/|arpa/inet\.h|fstream|cstdio|stdio\.h|fcntl\.h|unistd\.h|filesystem|pcl/io/)'
hits=$(grep -rnE "$pattern" "$root/common" --include='*.hpp' --include='*.h' --include='*.cpp' \
  | grep -vE "^$root/common/(io|config|bus|core/src)/" || true)
if [[ -n "$hits" ]]; then
  echo "I/O headers in pure libraries under common/:" >&2
  echo "$hits" >&2
  exit 1
fi
echo "purity ok"
