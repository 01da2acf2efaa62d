#!/usr/bin/env bash
# docs/parameters.md is what `cfsim-params --markdown` prints from the parameter tables: a table
# changed without regenerating the page (./cfsim params --markdown > docs/parameters.md) fails.
set -euo pipefail
params="$1" doc="$2"
expected="$(mktemp)"
trap 'rm -f "$expected"' EXIT
"$params" --markdown >"$expected"
if ! diff -u "$doc" "$expected"; then
  echo "FAIL: $doc is out of date; regenerate it: ./cfsim params --markdown > docs/parameters.md"
  exit 1
fi
echo "docs/parameters.md matches the tables ($(grep -c '^| `' "$doc") parameters)"
