#!/usr/bin/env bash
# A clone is the whole product: no tracked file may refer to a path outside the checkout (the
# developers' reference bench beside it, ../shared, is not there for a user). Fails naming every
# file:line that does, so such a reference cannot come back unnoticed.
set -euo pipefail
SRC="${CFSIM_SRC:?CFSIM_SRC must point at the source tree}"
cd "$SRC"

# what a path outside the tree looks like here: the bench's folder and its files, a CMake or
# shell variable for it, or a climb out of the source directory
pattern='\.\./shared|CFSIM_SHARED|shared/(model|reference|paper|hooks)/|(CMAKE_SOURCE_DIR|CMAKE_CURRENT_SOURCE_DIR|ROOT|SRC)\}?/\.\./'
self=tests/tree/test_self_contained.sh

if git -C "$SRC" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git -C "$SRC" ls-files)
else
  files=$(find . -path ./build -prune -o -path ./.git -prune -o -type f -print | sed 's|^\./||')
fi
[ -n "$files" ] || { echo "FAIL: no files found under $SRC"; exit 1; }

hits=$(printf '%s\n' "$files" | grep -v -x "$self" | while IFS= read -r f; do
  [ -f "$f" ] && printf '%s\0' "$f"
done | xargs -0 -r grep -I -n -E "$pattern" /dev/null || true)
if [ -n "$hits" ]; then
  echo "FAIL: tracked files refer to paths outside the checkout:"
  printf '%s\n' "$hits"
  exit 1
fi

# the data the tests and the validation read is in the tree
for f in paper-tables.csv reference-line-paper2022.csv seed-log-lemniscate-f82ce74.csv \
  seed-log-line-head-51f614d.csv; do
  [ -s "data/reference/$f" ] || { echo "FAIL: data/reference/$f is missing or empty"; exit 1; }
done
echo "PASS: $(printf '%s\n' "$files" | wc -l) files, none refers outside the checkout"
