#!/usr/bin/env bash
# `quatcheck sweep`: usage errors exit 2 with a message; a small real sweep,
# shards and --merge work and agree with the unsharded run.
#   test_sweep_cli.sh QUATCHECK WORKDIR
set -u
Q=$1
W=$2
rm -rf "$W" && mkdir -p "$W"
fail=0

expect2() {  # expect exit 2 and a message on stderr
  local what=$1; shift
  "$Q" sweep "$@" >"$W/out" 2>"$W/err"
  local rc=$?
  if [[ $rc -ne 2 || ! -s "$W/err" ]]; then
    echo "FAIL ($what): rc=$rc, expected 2 with a message: sweep $*"; cat "$W/err"; fail=1
  else
    echo "ok   ($what): $(head -c 160 "$W/err" | tr '\n' ' ')"
  fi
}

expect2 "unknown op"        --op frobnicate
expect2 "non-sweep op"      --op mul
expect2 "no op"             --threads 1
expect2 "inverted range"    --op slerp --from 0x1p-1 --to 0x1p-2
expect2 "empty range"       --op slerp --from 0x1.0000001p+0 --to 0x1.0000002p+0
expect2 "nan bound"         --op slerp --from nan --to 1
expect2 "malformed bound"   --op slerp --from 0x1zz --to 1
expect2 "bad shard k>=N"    --op slerp --shard 4/4
expect2 "bad shard format"  --op slerp --shard 1-4
expect2 "bad shard N=0"     --op slerp --shard 0/0
expect2 "bad shard text"    --op slerp --shard a/b
expect2 "unknown axis"      --op from_axis_angle --axis w
expect2 "unknown pair"      --op slerp --pair sideways
expect2 "axis for slerp"    --op slerp --axis x
expect2 "pair for axis op"  --op from_axis_angle --pair generic
expect2 "double subject"    --op slerp --subject 'qc<double>'
expect2 "unknown subject"   --op slerp --subject 'nope<float>'
expect2 "merge missing"     --merge "$W/does-not-exist.json"

run() { "$Q" sweep "$@" 2>>"$W/log" || { echo "FAIL: sweep $* exited $?"; cat "$W/log"; fail=1; }; }
R=(--op slerp --pair near_antipodal --from 0x1p-1 --to 0x1.02p-1)
run "${R[@]}" --threads 2 --out "$W/all.json"

run "${R[@]}" --shard 0/3 --threads 1 --out "$W/s0.json"
run "${R[@]}" --shard 1/3 --out "$W/s1.json"
run "${R[@]}" --shard 2/3 --out "$W/s2.json"
run --merge "$W/s0.json" "$W/s1.json" "$W/s2.json" --out "$W/merged.json" --into "$W/array.json"
run --op from_axis_angle --axis diag --from 3 --to 0x1.8004p+1 --into "$W/array.json"
expect2 "overlapping shards" --merge "$W/s0.json" "$W/s0.json"
expect2 "different sweeps"   --merge "$W/s0.json" "$W/array.json"

python3 - "$W" <<'PY' || fail=1
import json, sys
w = sys.argv[1]
a, m = json.load(open(f"{w}/all.json")), json.load(open(f"{w}/merged.json"))
arr = json.load(open(f"{w}/array.json"))
assert a["count"] == 0x10001, a["count"]
assert m["count"] == a["count"], (m["count"], a["count"])
assert m["max_ulp"] == a["max_ulp"] and m["argmax"] == a["argmax"], (m["max_ulp"], a["max_ulp"])
assert m["histogram"]["counts"] == a["histogram"]["counts"]
assert m["complete"] is True and a["complete"] is True
assert sum(a["histogram"]["counts"]) == a["count"]
assert a["upper_bound_ulp"] > a["max_ulp"]
assert a["eval"].startswith("quatcheck eval 'qc<float>' slerp ")
assert isinstance(arr, list) and len(arr) == 2, len(arr)
print("ok   (sweep, shards, merge, --into):", a["count"], "values, max", a["max_ulp"], "ulp")
PY
exit $fail
