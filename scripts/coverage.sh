#!/usr/bin/env bash
# Source coverage of src/ by the fuzz corpora: builds the standalone replayers
# with clang-14 -fprofile-instr-generate -fcoverage-mapping (build/coverage),
# replays every fuzz/corpus/<target> and fuzz/regressions/<target>, merges the
# profiles with llvm-profdata-14 and prints line and branch coverage of src/
# per file (llvm-cov-14 report restricted to src/). Also written to
#   build/coverage/coverage.txt    the table
#   build/coverage/coverage.json   llvm-cov export -summary-only (for the report)
# Usage: scripts/coverage.sh [--targets a,b]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
out="$root/build/coverage"
targets=$(sed -n 's/^  "\([a-z_0-9]*\)|.*/\1/p' fuzz/CMakeLists.txt)
if [ "${1:-}" = "--targets" ]; then
  [ -n "${2:-}" ] || { echo "coverage.sh: --targets needs a value" >&2; exit 2; }
  for t in ${2//,/ }; do
    echo "$targets" | grep -qx "$t" || { echo "coverage.sh: unknown target '$t'" >&2; exit 2; }
  done
  targets=${2//,/ }
elif [ $# -gt 0 ]; then
  echo "usage: scripts/coverage.sh [--targets a,b]" >&2
  exit 2
fi

flags="-fprofile-instr-generate -fcoverage-mapping"
cmake -S "$root" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DQC_BUILD_BENCH=OFF >/dev/null
bins=()
for t in $targets; do bins+=("${t}_replay"); done
cmake --build "$out" --target "${bins[@]}"

rm -rf "$out/profraw"
mkdir -p "$out/profraw"
objects=()
for t in $targets; do
  bin="$out/fuzz/${t}_replay"
  # %m: one profile per binary, merged online by every forked child.
  LLVM_PROFILE_FILE="$out/profraw/$t-%m.profraw" QC_FUZZ_FINDINGS=/dev/null \
    "$bin" "fuzz/corpus/$t" "fuzz/regressions/$t" 2>/dev/null | tail -n 1 | sed "s/^/$t: /"
  objects+=(-object "$bin")
done
llvm-profdata-14 merge -sparse "$out"/profraw/*.profraw -o "$out/fuzz.profdata"
first=${objects[1]}
report_args=("$first" "${objects[@]:2}" -instr-profile="$out/fuzz.profdata")
llvm-cov-14 report "${report_args[@]}" -show-region-summary=false -show-instantiation-summary=false \
  "$root/src" | sed "s|$root/||" | tee "$out/coverage.txt"
llvm-cov-14 export "${report_args[@]}" -summary-only "$root/src" >"$out/coverage.json"
echo "coverage: build/coverage/coverage.txt, build/coverage/coverage.json"
