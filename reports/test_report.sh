#!/usr/bin/env bash
# ctest driver for the report: test_report.sh determinism|merge|bad_input|interrupt|browser
# Environment (set by reports/CMakeLists.txt): QC (quatcheck binary), QC_TMP
# (scratch dir), QC_PYTHON, QC_SRC, QC_CHROMIUM.
set -uo pipefail
: "${QC:?}" "${QC_TMP:?}"
T="$QC_TMP/$1"
rm -rf "$T"
mkdir -p "$T"
fail() { echo "FAIL: $*" >&2; exit 1; }

# A small campaign: a few subjects (one float, one double), ops with and
# without Euler orders and plots, every applicable class.
SMALL=(--subjects 'qc<double>,glm<float>' --ops from_matrix,slerp,to_euler,from_two_vectors --samples 300 --other-samples 60 --seed 7)

# A directory's report files, as checksums (staging leftovers listed too).
snapshot() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha256sum; ls -A); }

case "$1" in
determinism)
  "$QC" report "${SMALL[@]}" --threads 1 --json-only --out "$T/t1" || fail "threads 1 run"
  "$QC" report "${SMALL[@]}" --threads 2 --json-only --out "$T/t2" || fail "threads 2 run"
  "$QC" report "${SMALL[@]}" --threads 3 --json-only --out "$T/t3" || fail "threads 3 run"
  cmp "$T/t1/results.json" "$T/t2/results.json" || fail "results.json differs between --threads 1 and --threads 2"
  cmp "$T/t1/results.json" "$T/t3/results.json" || fail "results.json differs between --threads 1 and --threads 3"
  grep -q '"date"' "$T/t1/results.json" && fail "results.json holds a date"
  grep -q '"date"' "$T/t1/metadata.json" || fail "metadata.json lacks the date"
  echo "determinism: byte-identical results.json for 1, 2 and 3 threads ($(wc -c < "$T/t1/results.json") bytes)"
  ;;

merge)
  "$QC" report "${SMALL[@]}" --threads 2 --json-only --out "$T/single" || fail "single run"
  "$QC" report "${SMALL[@]}" --threads 1 --shard 0/2 --out "$T/shards" || fail "shard 0/2"
  "$QC" report "${SMALL[@]}" --threads 2 --shard 1/2 --out "$T/shards" || fail "shard 1/2"
  "$QC" merge "$T/shards/shard-1-of-2.json" "$T/shards/shard-0-of-2.json" --json-only --out "$T/merged" || fail "merge"
  cmp "$T/single/results.json" "$T/merged/results.json" || fail "merged 0/2 + 1/2 differs from the single run"
  # Three uneven shards too.
  for k in 0 1 2; do "$QC" report "${SMALL[@]}" --threads 2 --shard $k/3 --out "$T/s3" || fail "shard $k/3"; done
  "$QC" merge "$T"/s3/shard-*-of-3.json --json-only --out "$T/merged3" || fail "merge of 3"
  cmp "$T/single/results.json" "$T/merged3/results.json" || fail "merged 3 shards differ from the single run"
  echo "merge: shards 0/2+1/2 and 0/3+1/3+2/3 merge to the single run's results.json byte for byte"
  ;;

bad_input)
  # A previous report that no failing invocation may touch.
  "$QC" report --subjects 'qc<double>' --ops slerp --samples 50 --json-only --out "$T/prev" || fail "setup"
  before=$(snapshot "$T/prev")
  "$QC" report --subjects 'qc<double>' --ops slerp --samples 50 --json-only --shard 0/2 --out "$T/sh" || fail "setup shard 0"
  "$QC" report --subjects 'qc<double>' --ops slerp --samples 50 --json-only --shard 1/2 --out "$T/sh" || fail "setup shard 1"
  "$QC" report --subjects 'qc<double>' --ops slerp --samples 50 --seed 99 --json-only --shard 1/2 --out "$T/other" || fail "setup other"
  head -c 3000 "$T/sh/shard-0-of-2.json" > "$T/truncated.json"
  echo '{"schema_version": 1, "kind": "shard"}' > "$T/incomplete.json"
  echo 'not json at all' > "$T/garbage.json"
  sed 's/"max_ulps":[^,]*,/"max_ulps":"x",/' "$T/sh/shard-0-of-2.json" > "$T/badvalue.json"
  touch "$T/plainfile"
  n=0
  expect2() {  # expect2 'message fragment' args...
    local want="$1"; shift
    n=$((n + 1))
    "$QC" "$@" > "$T/out.$n" 2> "$T/err.$n"
    local rc=$?
    [ $rc -eq 2 ] || fail "exit $rc (want 2) for: $* -- $(cat "$T/err.$n")"
    grep -qi -- "$want" "$T/err.$n" || fail "message for '$*' lacks '$want': $(cat "$T/err.$n")"
    echo "ok (exit 2): $* -> $(head -c 160 "$T/err.$n" | tr '\n' ' ')"
  }
  R=(report --subjects 'qc<double>' --ops slerp --json-only --out "$T/prev")
  expect2 "unknown subject" report --subjects nosuch --out "$T/prev"
  expect2 "unknown op" report --ops nosuch --out "$T/prev"
  expect2 "unknown input class" report --classes nosuch --out "$T/prev"
  expect2 "no cells match" report --ops mul --classes gimbal --out "$T/prev"
  expect2 "bad --shard" "${R[@]}" --samples 10 --shard 3/2
  expect2 "bad --shard" "${R[@]}" --samples 10 --shard x/y
  expect2 "bad --shard" "${R[@]}" --samples 10 --shard 0/0
  expect2 "bad --shard" "${R[@]}" --samples 10 --shard 2
  expect2 "bad --shard" "${R[@]}" --samples 10 --shard=-1/2
  expect2 "--samples must be" "${R[@]}" --samples 0
  expect2 "--samples must be" "${R[@]}" --samples -5
  expect2 "--other-samples must be" "${R[@]}" --other-samples 0
  expect2 "samples" "${R[@]}" --samples lots
  expect2 "cannot be created" report --ops slerp --samples 10 --out "$T/plainfile/sub"
  expect2 "cannot be created" report --ops slerp --samples 10 --out "$T/plainfile"
  expect2 "cannot be created" report --ops slerp --samples 10 --out /proc/qc-report-unwritable
  expect2 "not valid JSON" merge "$T/truncated.json" "$T/sh/shard-1-of-2.json" --out "$T/prev"
  expect2 "not valid JSON" merge "$T/garbage.json" --out "$T/prev"
  expect2 "not a quatcheck shard" merge "$T/incomplete.json" --out "$T/prev"
  expect2 "not a quatcheck shard" merge "$T/prev/results.json" --out "$T/prev"
  expect2 "corrupt" merge "$T/badvalue.json" "$T/sh/shard-1-of-2.json" --out "$T/prev"
  expect2 "different options" merge "$T/sh/shard-0-of-2.json" "$T/other/shard-1-of-2.json" --out "$T/prev"
  expect2 "missing shards" merge "$T/sh/shard-0-of-2.json" --out "$T/prev"
  expect2 "given twice" merge "$T/sh/shard-0-of-2.json" "$T/sh/shard-0-of-2.json" --out "$T/prev"
  expect2 "not a readable file" merge "$T/nonexistent.json" --out "$T/prev"
  expect2 "cannot be created" merge "$T/sh/shard-0-of-2.json" "$T/sh/shard-1-of-2.json" --out "$T/plainfile/x"
  after=$(snapshot "$T/prev")
  [ "$before" = "$after" ] || fail "the previous report changed: $(diff <(echo "$before") <(echo "$after"))"
  echo "bad_input: $n invocations exited 2 with a clear message; the previous report is untouched"
  ;;

interrupt)
  # A previous full report (with summary.md and index.html).
  "$QC" report --subjects 'qc<double>' --ops slerp,from_matrix --samples 100 --other-samples 20 --out "$T/rep" || fail "setup"
  before=$(snapshot "$T/rep")
  for sig in INT TERM KILL; do
    "$QC" report --subjects 'qc<double>,qc<float>' --samples 2000000 --threads 2 --out "$T/rep" 2> "$T/err.$sig" &
    pid=$!
    sleep 2
    kill -0 $pid 2>/dev/null || fail "campaign ended before SIG$sig: $(cat "$T/err.$sig")"
    kill -$sig $pid
    wait $pid
    rc=$?
    case $sig in
      KILL) [ $rc -eq 137 ] || fail "SIGKILL: exit $rc" ;;
      *) [ $rc -eq 130 ] || fail "SIG$sig: exit $rc, want 130: $(cat "$T/err.$sig")"
         grep -q "interrupted" "$T/err.$sig" || fail "SIG$sig: no 'interrupted' message" ;;
    esac
    # SIGKILL cannot be handled: its empty staging directory may remain, the report files may not change.
    # SIGKILL cannot be handled: its staging directory remains until the next run removes it.
    if [ $sig = KILL ]; then
      ls -d "$T"/rep/.staging-* > /dev/null 2>&1 || fail "SIGKILL: expected a leftover staging directory"
      "$QC" report --subjects 'qc<double>' --ops slerp --samples 10 --json-only --out "$T/rep" > /dev/null 2>&1 \
        --shard 0/1 || fail "cleanup run"
      ls -d "$T"/rep/.staging-* > /dev/null 2>&1 && fail "the next run did not remove the dead run's staging directory"
      rm -f "$T"/rep/shard-0-of-1.json "$T"/rep/shard-0-of-1.metadata.json
    fi
    after=$(snapshot "$T/rep")
    [ "$before" = "$after" ] || fail "SIG$sig changed the previous report: $(diff <(echo "$before") <(echo "$after"))"
    echo "interrupt: SIG$sig (exit $rc) left the previous report intact"
  done
  ;;

browser)
  : "${QC_CHROMIUM:=chromium}" "${QC_PYTHON:=/usr/bin/python3}"
  "$QC" report "${SMALL[@]}" --threads 2 --out "$T/rep" || fail "report"
  for f in results.json metadata.json summary.md index.html; do [ -s "$T/rep/$f" ] || fail "missing $f"; done
  "$QC_PYTHON" "$QC_SRC/reports/browser_test.py" "$T/rep" "$T/browser" --chromium "$QC_CHROMIUM" || fail "browser test"
  ;;

*)
  fail "unknown test $1"
  ;;
esac
