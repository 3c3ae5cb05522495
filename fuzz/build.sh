#!/bin/bash -eu
# OSS-Fuzz / ClusterFuzzLite build of every fuzz target (called by
# .clusterfuzzlite/build.sh; usable as an OSS-Fuzz projects/<name>/build.sh).
# Uses the standard environment: $CC $CXX $CFLAGS $CXXFLAGS $LIB_FUZZING_ENGINE
# $SRC (holds quatcheck/) $WORK (build tree) $OUT (results). Writes per target:
#   $OUT/<target>                  the fuzzer
#   $OUT/<target>_seed_corpus.zip  fuzz/corpus/<target> + fuzz/regressions/<target>
#   $OUT/<target>.dict             fuzz/dict/<target>.dict
#   $OUT/<target>.options          [libfuzzer] dict, max_len
# The budgets file is embedded into the fuzzers at configure time (runners have
# $OUT but no sources). QC_WERROR=ON makes warnings errors (the local ctest).
src="$SRC/quatcheck"
build="$WORK/quatcheck-fuzz"

cmake -S "$src" -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE= \
  -DCMAKE_CXX_COMPILER="$CXX" \
  -DCMAKE_CXX_FLAGS="$CXXFLAGS" \
  -DQC_BUILD_FUZZERS=ON \
  -DQC_FUZZ_ENGINE="$LIB_FUZZING_ENGINE" \
  -DQC_BUILD_BENCH=OFF \
  -DQC_WERROR="${QC_WERROR:-OFF}"
cmake --build "$build" --target qc_fuzzers

targets=$(sed -n 's/^  "\([a-z_0-9]*\)|.*/\1/p' "$src/fuzz/CMakeLists.txt")
for t in $targets; do
  cp "$build/fuzz/${t}_fuzzer" "$OUT/$t"
  cp "$src/fuzz/dict/$t.dict" "$OUT/$t.dict"
  printf '[libfuzzer]\ndict = %s.dict\nmax_len = 256\n' "$t" >"$OUT/$t.options"
  seeds="$WORK/seeds-$t"
  rm -rf "$seeds"
  mkdir -p "$seeds"
  find "$src/fuzz/corpus/$t" "$src/fuzz/regressions/$t" -type f ! -name '.*' -exec cp {} "$seeds/" \;
  rm -f "$OUT/${t}_seed_corpus.zip"
  (cd "$seeds" && python3 -m zipfile -c "$OUT/${t}_seed_corpus.zip" $(ls))
done
