#!/usr/bin/env bash
# The committed seeds and dictionaries are exactly what fuzz/seedgen.cpp writes
# (campaign-merged corpus files may be added beside them; those are not checked).
set -euo pipefail
seedgen=$1 fuzz_dir=$2; shift 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$seedgen" "$tmp" "$@" >/dev/null
status=0
while IFS= read -r -d '' f; do
  rel=${f#"$tmp"/}
  if ! cmp -s "$f" "$fuzz_dir/$rel"; then
    echo "stale or missing: fuzz/$rel (regenerate: cmake --build --preset default --target fuzz_seeds)"
    status=1
  fi
done < <(find "$tmp" -type f -print0)
[ "$status" -eq 0 ] && echo "seeds and dictionaries are current ($(find "$tmp" -type f | wc -l) files)"
exit $status
