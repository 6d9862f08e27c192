#!/usr/bin/env bash
# Layout habits as a test: every gtest source under tests/ is named test_<what>.cpp, and every
# library and service folder has the README.md that the top README promises.
set -euo pipefail
root="$1"
fail=0
bad=$(grep -rlE '^\s*TEST(_F|_P)?\(' "$root/tests/unit" "$root/tests/integration" "$root/tests/conformance" \
        --include='*.cpp' | grep -vE '/test_[^/]*\.cpp$' || true)
if [[ -n "$bad" ]]; then
  echo "gtest sources not named test_<what>.cpp:" >&2; echo "$bad" >&2; fail=1
fi
for d in "$root"/common/*/ "$root"/services/*/; do
  [[ -f "$d/CMakeLists.txt" && ! -f "$d/README.md" ]] && { echo "no README.md in ${d#$root/}" >&2; fail=1; }
done
[[ $fail -eq 0 ]] && echo "layout ok"
exit $fail
