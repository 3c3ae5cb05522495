#!/usr/bin/env bash
# Runs .clusterfuzzlite/build.sh as OSS-Fuzz would (label fuzz-build): clang-14,
# ASan + libFuzzer coverage, $SRC/$WORK/$OUT set here; checks every expected
# output and that every fuzzer runs its seed corpus (-runs=0). No downloads.
#   cflite_build.sh REPO_ROOT [WORK_DIR]   (WORK_DIR persists: rebuilds are incremental)
set -euo pipefail
root=$(cd "$1" && pwd)
work=${2:-$root/build/cflite-work}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/out" "$work/src"
# $SRC must be the same path on every run: WORK keeps build.sh's CMake cache,
# which refuses a source directory other than the one it was made for.
ln -sfn "$root" "$work/src/quatcheck"
export CC=clang-14 CXX=clang++-14
export CFLAGS="-O1 -gline-tables-only -fsanitize=address -fsanitize=fuzzer-no-link"
export CXXFLAGS="$CFLAGS"
export LIB_FUZZING_ENGINE=-fsanitize=fuzzer
export SRC="$work/src" WORK="$work" OUT="$tmp/out" QC_WERROR=ON
(cd "$root" && bash -eux .clusterfuzzlite/build.sh)

status=0
targets=$(sed -n 's/^  "\([a-z_0-9]*\)|.*/\1/p' "$root/fuzz/CMakeLists.txt")
for t in $targets; do
  for f in "$t" "${t}_seed_corpus.zip" "$t.dict" "$t.options"; do
    [ -s "$OUT/$f" ] || { echo "missing or empty: \$OUT/$f"; status=1; }
  done
  [ -x "$OUT/$t" ] || { echo "not executable: \$OUT/$t"; status=1; continue; }
  grep -q "^dict = $t.dict$" "$OUT/$t.options" || { echo "$t.options lacks its dict"; status=1; }
  mkdir -p "$tmp/seeds/$t"
  python3 -m zipfile -e "$OUT/${t}_seed_corpus.zip" "$tmp/seeds/$t"
  n=$(find "$tmp/seeds/$t" -type f | wc -l)
  if (cd "$tmp" && "$OUT/$t" -runs=0 -dict="$OUT/$t.dict" "$tmp/seeds/$t" >"$tmp/$t.log" 2>&1); then
    echo "ok   $t: $n seeds replayed ($(grep -o 'cov: [0-9]*' "$tmp/$t.log" | tail -n 1))"
  else
    echo "FAIL $t: seed corpus run failed"; tail -n 30 "$tmp/$t.log"; status=1
  fi
done
exit $status
