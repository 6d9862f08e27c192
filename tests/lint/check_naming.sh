#!/usr/bin/env bash
# The naming rules of .clang-tidy (readability-identifier-naming: types CamelCase, functions and
# variables lower_case, private members with a trailing _, enum constants and constexpr
# variables kCamelCase) on every public header of common/ and services/: one translation unit
# that includes them all, so the check costs one parse (~10 s) instead of one per source file
# (~5 s each, 10+ minutes on 2 cores). Sources are held to the same rules by review.
#   check_naming.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
src="$1"; build="$2"
command -v clang-tidy >/dev/null || { echo "SKIP: clang-tidy not installed (deploy/install-deps.sh)"; exit 77; }
db="$build/compile_commands.json"
[[ -f "$db" ]] || { echo "FAIL: $db missing (CMAKE_EXPORT_COMPILE_COMMANDS)"; exit 1; }
work="$build/lint-naming"; rm -rf "$work"; mkdir -p "$work"
# Every include directory the build uses (the union over the compile database), as -I/-isystem.
python3 - "$db" > "$work/flags" <<'PY'
import json, shlex, sys
seen, out = set(), []
for e in json.load(open(sys.argv[1])):
    a = shlex.split(e["command"]) if "command" in e else e["arguments"]
    for i, x in enumerate(a):
        for p in ("-I", "-isystem"):
            if x == p and i + 1 < len(a): v = (p, a[i + 1])
            elif x.startswith(p) and len(x) > len(p) and p == "-I": v = (p, x[2:])
            else: continue
            if v not in seen: seen.add(v); out += [v[0], v[1]]
print(" ".join(shlex.quote(x) for x in out))
PY
tu="$work/all_headers.cpp"
(cd "$src" && git ls-files 'common/*/include/*.hpp' 'services/*/include/*.hpp' 'common/*/include/**/*.hpp' 'services/*/include/**/*.hpp') \
  | sort -u | sed 's|^|#include "'"$src"'/|; s|$|"|' > "$tu"
n=$(wc -l < "$tu")
(( n > 50 )) || { echo "FAIL: only $n headers found"; exit 1; }
eval "flags=($(cat "$work/flags"))"
out=$(cd "$src" && clang-tidy --quiet --checks='-*,readability-identifier-naming' --warnings-as-errors='*' \
        "$tu" -- -std=c++20 -x c++ "${flags[@]}" 2>&1); rc=$?
hits=$(grep -c "readability-identifier-naming" <<< "$out")
if [[ $rc -ne 0 || $hits -ne 0 ]]; then
  grep -E "warning|error" <<< "$out" | sort -u | head -60
  echo "FAIL: $hits naming violations in the $n public headers (rules: .clang-tidy)"; exit 1
fi
echo "naming ok: $n public headers"
